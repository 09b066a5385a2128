/* The second-Sonine diffusion factor (core/sonine2.h), checked two ways:
 * its collision integrals against a Monte-Carlo average of the collision
 * rule itself (gm_dsmc_collide), and its result against the classical
 * closed form for elastic smooth spheres, 59/58: Chapman and Cowling's
 * second approximation of self-diffusion, [D]_2 = [D]_1 / (1 - Delta),
 * Delta = (6C* - 5)^2 / (55 - 12 B* + 16 A*), with A* = B* = C* = 1 for hard
 * spheres (Kihara's simpler form 1 + (6C* - 5)^2 / (16 A* + 40) = 57/56 is
 * a further approximation of it); plus the exact first-Sonine element and
 * the anti-drag terms of the HCS against numerical differentiation. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "core/cooling.h"
#include "core/transport.h"
#include "core/dsmc.h"
#include "core/rng.h"
#include "core/sonine2.h"
#include "core_fixtures.h"
#include "mc_pair.h"

/* psi_1 = v, psi_2 = v (v^2 / (2 theta) - 5/2) */
static void psis(const double v[3], double th, double p[6])
{
    double f = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / (2 * th) - 2.5;
    for (int a = 0; a < 3; a++) {
        p[a] = v[a];
        p[3 + a] = v[a] * f;
    }
}

/* 4 pi <Theta(u.e)(u.e) psi_a . (psi_b' - psi_b)> over Maxwellian
 * velocities and spins of species k and i, e uniform: M_ab per unit
 * n sigma^2 g2, with standard errors. */
static void mc_matrix(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                      const double *T_rot, long samples, double M[4], double err[4])
{
    gm_dsmc_pair pair;
    gm_dsmc_pair_init(mix, k, i, &pair);
    gm_rng r;
    gm_rng_seed(&r, 7, 0);
    double thk = T_tr[k] / mix->mass[k], thi = T_tr[i] / mix->mass[i];
    double swk = sqrt(
        T_rot[k] / (0.25 * mix->inertia[k] * mix->mass[k] * mix->diameter[k] * mix->diameter[k]));
    double swi = sqrt(
        T_rot[i] / (0.25 * mix->inertia[i] * mix->mass[i] * mix->diameter[i] * mix->diameter[i]));
    double s1[4] = {0}, s2[4] = {0};
    for (long j = 0; j < samples; j++) {
        double v[3], c[3], w1[3], w2[3], e[3];
        double un = mc_pair_state(&r, thk, thi, swk, swi, v, c, w1, w2, e);
        double x[4] = {0};
        if (un > 0) {
            double v1[3];
            memcpy(v1, v, sizeof v1);
            gm_dsmc_collide(&pair, e, v1, w1, c, w2, 0);
            double p[6], q[6];
            psis(v, thk, p);
            psis(v1, thk, q);
            for (int a = 0; a < 2; a++)
                for (int b = 0; b < 2; b++)
                    for (int d = 0; d < 3; d++)
                        x[2 * a + b] +=
                            4 * M_PI * un * p[3 * a + d] * (q[3 * b + d] - p[3 * b + d]);
        }
        for (int a = 0; a < 4; a++) {
            s1[a] += x[a];
            s2[a] += x[a] * x[a];
        }
    }
    for (int a = 0; a < 4; a++) {
        M[a] = s1[a] / (double)samples;
        err[a] = sqrt((s2[a] / (double)samples - M[a] * M[a]) / (double)samples);
    }
}

/* The quadrature against the Monte-Carlo of the collision rule, on a rough
 * inelastic pair of unequal masses, sizes and temperatures (both orders). */
static void test_against_collision_rule(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(0.7, 0.3, 4.0, 0.005);
    const double T_tr[2] = {1.0, 1.3}, T_rot[2] = {0.8, 1.6};
    for (size_t k = 0; k < 2; k++) {
        size_t i = 1 - k, p = k * 2 + i;
        double Mq[4], Mmc[4], err[4];
        gm_sonine2_pair(mix, k, i, T_tr, T_rot, Mq);
        mc_matrix(mix, k, i, T_tr, T_rot, 1000000L, Mmc, err);
        double pre = mix->nu_coef[p] * 3.0 / (4.0 * sqrt(2.0 * M_PI));
        for (int a = 0; a < 4; a++) {
            double z = (Mq[a] / pre - Mmc[a]) / err[a];
            print_message("k=%zu M[%d]: quadrature %.6g, Monte-Carlo %.6g +- %.2g (%.1f sigma)\n",
                          k, a, Mq[a] / pre, Mmc[a], err[a], z);
            assert_true(fabs(z) < 4.5);
        }
        /* the first-Sonine element in closed form: -3 theta nu (alpha + eta) / m_k */
        double th = T_tr[k] / mix->mass[k];
        double m11 = -3 * th * gm_collision_frequency(mix, k, i, T_tr) *
                     (mix->alpha[p] + mix->eta[p]) / mix->mass[k];
        assert_rel(Mq[0], m11, 1e-11);
    }
    gm_mixture_free(mix);
}

/* Elastic smooth spheres, one species: 59/58, and a self-adjoint matrix. */
static void test_elastic_smooth(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_one(1.0, -1.0, 0.4);
    const double T[1] = {1.7}, Tr[1] = {0.9};
    double gamma = 1.0 / gm_tau_v(mix, 0, T, Tr);
    gm_sonine2 s;
    gm_sonine2_eval(mix, 0, T, Tr, gamma, &s);
    assert_true(s.usable);
    assert_rel(s.factor, 59.0 / 58.0, 1e-11);
    assert_rel(s.m[1], s.m[2], 1e-11);
    gm_mixture_free(mix);
}

/* The anti-drag (xi/2) v.grad of the reduced frame: <psi_a . v.grad psi_b>
 * = d/dl <psi_a(v) . psi_b((1 + l) v)> at l = 0, by 4-point Gauss-Hermite
 * (exact for these degree-6 polynomials) and a central difference, against
 * what gm_sonine2_eval adds to the collision integrals. */
static void test_anti_drag(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(0.7, 0.3, 4.0, 0.005);
    const double T_tr[2] = {1.0, 1.3}, T_rot[2] = {0.8, 1.6};
    const double gx[4] = {-2.3344142183389773, -0.7419637843027259, 0.7419637843027259,
                          2.3344142183389773};
    const double gw[4] = {0.04587585476806849, 0.4541241452319315, 0.4541241452319315,
                          0.04587585476806849};
    for (size_t k = 0; k < 2; k++) {
        double th = T_tr[k] / mix->mass[k], A[4] = {0}, h = 1e-4;
        for (int sgn = -1; sgn <= 1; sgn += 2)
            for (int a = 0; a < 4; a++)
                for (int b = 0; b < 4; b++)
                    for (int c = 0; c < 4; c++) {
                        double v[3] = {sqrt(th) * gx[a], sqrt(th) * gx[b], sqrt(th) * gx[c]};
                        double vl[3] = {(1 + sgn * h) * v[0], (1 + sgn * h) * v[1],
                                        (1 + sgn * h) * v[2]};
                        double p[6], q[6], w = gw[a] * gw[b] * gw[c] * sgn / (2 * h);
                        psis(v, th, p);
                        psis(vl, th, q);
                        for (int x = 0; x < 2; x++)
                            for (int y = 0; y < 2; y++)
                                for (int d = 0; d < 3; d++)
                                    A[2 * x + y] += w * p[3 * x + d] * q[3 * y + d];
                    }
        double gamma = 0.8 / gm_tau_v(mix, k, T_tr, T_rot), tad = 0;
        gm_sonine2 s;
        gm_sonine2_eval(mix, k, T_tr, T_rot, gamma, &s);
        double Msum[4] = {0};
        for (size_t i = 0; i < 2; i++) {
            double Mi[4];
            gm_sonine2_pair(mix, k, i, T_tr, T_rot, Mi);
            for (int c = 0; c < 4; c++)
                Msum[c] += Mi[c];
            tad += gm_collision_frequency(mix, k, i, T_tr) *
                   (mix->alpha[k * 2 + i] + mix->eta[k * 2 + i]) / mix->mass[k];
        }
        double xh = tad - gamma;
        for (int c = 0; c < 4; c++) {
            double want = xh * A[c], got = s.m[c] - Msum[c];
            print_message("k=%zu anti-drag[%d]: %.10g, by differentiation %.10g\n", k, c, got,
                          want);
            assert_true(fabs(got - want) <= 1e-6 * (fabs(xh * A[0]) + fabs(xh * A[3])));
        }
    }
    gm_mixture_free(mix);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_elastic_smooth),
        cmocka_unit_test(test_against_collision_rule),
        cmocka_unit_test(test_anti_drag),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    size_t total = sizeof tests / sizeof tests[0];
    printf("%zu passed, %d failed\n", total - (size_t)failed, failed);
    return failed ? 1 : 0;
}
