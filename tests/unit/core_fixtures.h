/* Shared helpers for the core unit tests: mixtures used across suites and
 * a relative-error assertion that prints both numbers. */
#ifndef GM_TEST_CORE_FIXTURES_H
#define GM_TEST_CORE_FIXTURES_H

#include <math.h>
#include <quadmath.h>
#include <stdio.h>

#include "core/mixture.h"

/* |got - want| <= rtol |want| (or both zero), with a readable failure. */
#define assert_rel(got, want, rtol)                                                                \
    do {                                                                                           \
        double g_ = (got), w_ = (want), r_ = (rtol);                                               \
        double e_ = (w_ == 0) ? fabs(g_) : fabs(g_ - w_) / fabs(w_);                               \
        if (!(e_ <= r_)) {                                                                         \
            print_error("%s = %.17g, expected %.17g (rel err %.3g > %.3g)\n", #got, g_, w_, e_,    \
                        r_);                                                                       \
            fail();                                                                                \
        }                                                                                          \
    } while (0)

/* The paper's Fig. 1 ternary mixture: eps = beta = 0.5, m = 1, 100, 500,
 * sigma = m^(1/3), n = 0.001 each, q = 2/5. */
static inline gm_mixture *fixture_fig1(void)
{
    gm_mixture *m = gm_mixture_alloc(3);
    const double mass[3] = {1, 100, 500};
    for (size_t k = 0; k < 3; k++)
        gm_mixture_set_species(m, k, mass[k], cbrt(mass[k]), 0.001, 0.4, NULL);
    gm_mixture_set_restitution(m, 0.5, 0.5, NULL);
    gm_mixture_prepare(m, NULL);
    return m;
}

/* One species. */
static inline gm_mixture *fixture_one(double eps, double beta, double q)
{
    gm_mixture *m = gm_mixture_alloc(1);
    gm_mixture_set_species(m, 0, 1.0, 1.0, 0.01, q, NULL);
    gm_mixture_set_restitution(m, eps, beta, NULL);
    gm_mixture_prepare(m, NULL);
    return m;
}

/* Two species of unequal mass and size. */
static inline gm_mixture *fixture_two(double eps, double beta, double mass2, double density2)
{
    gm_mixture *m = gm_mixture_alloc(2);
    gm_mixture_set_species(m, 0, 1.0, 1.0, 0.01, 0.4, NULL);
    gm_mixture_set_species(m, 1, mass2, cbrt(mass2), density2, 0.4, NULL);
    gm_mixture_set_restitution(m, eps, beta, NULL);
    gm_mixture_prepare(m, NULL);
    return m;
}

/* One-component HCS ratio theta = T_rot/T_tr, derived by hand from
 * xi^tr = xi^rot.  With a = (1+eps)/2, b = q(1+beta)/(2(1+q)) the rates of
 * one component at T_tr = T are
 *   xi^tr  = nu [2(a+b) - 2(a^2+b^2) - 2 b^2 theta / q]
 *   xi^rot = nu [2b/q - 2b^2/(q theta) - 2b^2/q^2]
 * and equating them gives theta^2 - K theta - 1 = 0 with
 *   K = q (a - a^2 + b - b^2 - b/q + b^2/q^2) / b^2,
 * whose positive root is evaluated without cancellation. */
static inline double one_component_theta(double eps, double beta, double q)
{
    /* quadruple precision: the bracket of K cancels for q -> 0 (long
     * double left 1.4e-14 at q = 1e-6) */
    __float128 a = (__float128)0.5 * (1 + (__float128)eps), qq = q;
    __float128 b = qq * (1 + (__float128)beta) / (2 * (1 + qq));
    __float128 K = qq * (a - a * a + b - b * b - b / qq + b * b / (qq * qq)) / (b * b);
    __float128 r = sqrtq(K * K + 4);
    return (double)(K >= 0 ? (__float128)0.5 * (K + r) : (__float128)2 / (r - K));
}

#endif
