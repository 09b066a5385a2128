/* The quadruple-precision cooling rates (core/cooling_quad.c): the same
 * rates as the paper's form in cooling.c where that form is well
 * conditioned, its Jacobian, and the cases the rearrangement exists for
 * (q -> 0, eps = 1), against closed forms evaluated in __float128. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/cooling.h"
#include "core/cooling_quad.h"
#include "core/mixture.h"
#include "core_fixtures.h"

#define N 3

static gm_mixture *mixture3(double eps, double beta, const double q[N])
{
    gm_mixture *m = gm_mixture_alloc(N);
    const double mass[N] = {1, 2, 30}, diam[N] = {1, 1.3, 3}, dens[N] = {0.01, 0.02, 0.001};
    for (size_t k = 0; k < N; k++)
        gm_mixture_set_species(m, k, mass[k], diam[k], dens[k], q[k], NULL);
    gm_mixture_set_restitution(m, eps, beta, NULL);
    gm_mixture_prepare(m, NULL);
    return m;
}

/* At generic temperatures both forms are well conditioned: they must
 * agree to rounding of the double form (its terms times a few eps). */
static void test_agrees_with_paper_form(void **state)
{
    (void)state;
    const double qs[][N] = {{0.4, 0.4, 0.4}, {0, 2.0 / 3, 0.4}, {0.1, 0, 0}};
    const double rest[][2] = {{0.7, 0.3}, {0.9, -0.9}, {0.2, 1}, {1, 0.5}};
    const double Tt[N] = {1, 1.3, 0.8}, Tr[N] = {0.5, 2.1, 1.7};
    for (size_t a = 0; a < 3; a++) {
        for (size_t b = 0; b < 4; b++) {
            gm_mixture *m = mixture3(rest[b][0], rest[b][1], qs[a]);
            double xt[N], xr[N], mt[N], mr[N], qmt[N], qmr[N];
            gm_quad qt[N], qr[N], qxt[N], qxr[N];
            for (size_t k = 0; k < N; k++) {
                qt[k] = Tt[k];
                qr[k] = Tr[k];
            }
            gm_cooling_rates(m, Tt, Tr, xt, xr, mt, mr);
            gm_quad_pairs *qp = gm_quad_pairs_alloc(m, 1);
            assert_non_null(qp);
            gm_cooling_rates_quad(qp, qt, qr, qxt, qxr, qmt, qmr, NULL, NULL, NULL);
            for (size_t k = 0; k < N; k++) {
                assert_true(fabs((double)qxt[k] - xt[k]) <= 32 * DBL_EPSILON * mt[k]);
                assert_true(fabs((double)qxr[k] - xr[k]) <= 32 * DBL_EPSILON * mr[k] + 0.0);
                assert_rel(qmt[k], mt[k], 1e-14);
                assert_rel(qmr[k], mr[k], 1e-14);
            }
            gm_quad_pairs_free(qp);
            gm_mixture_free(m);
        }
    }
}

/* The Jacobian from the quadruple-precision rates equals the double one
 * where the double rates are accurate. */
static void test_jacobian_matches(void **state)
{
    (void)state;
    const double q[N] = {0.4, 0.3, 0.5};
    gm_mixture *m = mixture3(0.8, 0.4, q);
    const double Tt[N] = {1, 1.3, 0.8}, Tr[N] = {0.5, 2.1, 1.7};
    double xt[N], xr[N], jd[4 * N * N], jq[4 * N * N];
    gm_quad qt[N], qr[N], qxt[N], qxr[N];
    for (size_t k = 0; k < N; k++) {
        qt[k] = Tt[k];
        qr[k] = Tr[k];
    }
    gm_cooling_jacobian(m, Tt, Tr, xt, xr, NULL, NULL, jd);
    gm_quad_pairs *qp = gm_quad_pairs_alloc(m, 1);
    gm_cooling_rates_quad(qp, qt, qr, qxt, qxr, NULL, NULL, NULL, NULL, jq);
    double big = 0;
    for (size_t p = 0; p < 4 * N * N; p++)
        big = fmax(big, fabs(jd[p]));
    for (size_t p = 0; p < 4 * N * N; p++)
        assert_true(fabs(jq[p] - jd[p]) <= 1e-14 * big);
    gm_quad_pairs_free(qp);
    gm_mixture_free(m);
}

/* One species, q -> 0, eps = 1: with theta = T_rot/T_tr and
 * b = q(1+beta)/(1+q) the one-component rates are (tests/ref/README.md)
 *   xi^rot / nu = b/q - b^2/(2 q theta) - b^2/(2 q^2)
 * which for beta = 1 (b = 2q/(1+q)) is 2q (1 - 1/theta) / (1+q)^2: of
 * order q.  The paper's form loses it
 * entirely at q = 1e-20 (2 - 2/(1+q) = 0 in double and 1e-4 relative in
 * __float128); the rearranged form keeps full precision. */
static void test_tiny_inertia_rate(void **state)
{
    (void)state;
    const double qs[] = {1e-8, 1e-20, 1e-30};
    for (size_t c = 0; c < 3; c++) {
        double q = qs[c];
        gm_mixture *m = fixture_one(1.0, 1.0, q);
        gm_quad T = 1, R = 0.25Q, xt, xr;
        gm_quad_pairs *qp = gm_quad_pairs_alloc(m, 1);
        gm_cooling_rates_quad(qp, &T, &R, &xt, &xr, NULL, NULL, NULL, NULL, NULL);
        /* nu = (4 sqrt(2 pi)/3) n sigma^2 g2 sqrt(2 T/m) */
        gm_quad phi = 3.141592653589793238462643383279502884197Q / 6 * 0.01Q;
        gm_quad g2 = 1 / (1 - phi) + 3.141592653589793238462643383279502884197Q * 0.01Q /
                                         (4 * (1 - phi) * (1 - phi));
        gm_quad nu = 3.342171032841334003221020379748060337343Q * 0.01Q * g2 * sqrtq(2.0Q);
        gm_quad qq = q, want = 2 * nu * qq * (1 - 1 / R) / ((1 + qq) * (1 + qq));
        assert_rel((double)xr, (double)want, 1e-15);
        /* xi^tr / nu = b - b^2/2 - b^2 theta/(2q) = -2q (theta - 1) / (1+q)^2 */
        gm_quad want_tr = -2 * nu * qq * (R - 1) / ((1 + qq) * (1 + qq));
        assert_rel((double)xt, (double)want_tr, 1e-15);
        gm_quad_pairs_free(qp);
        gm_mixture_free(m);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_agrees_with_paper_form),
        cmocka_unit_test(test_jacobian_matches),
        cmocka_unit_test(test_tiny_inertia_rate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
