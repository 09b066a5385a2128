/* The tracer's orientation integrals (core/orientation.h), checked two
 * ways: the entries they share with the cumulant integrals equal those
 * (another factorisation, another rule), and every entry, phi's included,
 * agrees with a seeded Monte-Carlo average of the collision rule itself
 * (gm_dsmc_collide) within its statistical error. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "core/cumulants.h"
#include "core/dsmc.h"
#include "core/extended.h"
#include "core/orientation.h"
#include "core/rng.h"
#include "core_fixtures.h"
#include "mc_pair.h"

static double sq3(const double a[3]) { return a[0] * a[0] + a[1] * a[1] + a[2] * a[2]; }
static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* x, y and (c.w)^2 of particle 1 -> psi and weight (orientation.h) */
static double psi_of(int q, double x, double y, double cw2)
{
    switch (q) {
    case 0:
        return x;
    case 1:
        return y;
    case 2:
        return x * x;
    case 3:
        return y * y;
    case 4:
        return x * y;
    default:
        return cw2 - x * y / 3.0;
    }
}

static double weight_of(int w, double x, double y, double cw2)
{
    switch (w) {
    case 0:
        return 1.0;
    case 1:
        return 15.0 / 8.0 - 2.5 * x + 0.5 * x * x;
    case 2:
        return 15.0 / 8.0 - 2.5 * y + 0.5 * y * y;
    case 3:
        return (1.5 - x) * (1.5 - y);
    default:
        return cw2 - x * y / 3.0;
    }
}

static const double T_tr[2] = {1.0, 1.3}, T_rot[2] = {0.8, 1.6};

static void test_shared_entries(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(0.7, 0.3, 4.0, 0.005);
    for (size_t k = 0; k < 2; k++) {
        double P[GM_CUM_N_PSI][GM_CUM_N_W], O[GM_ORI_N_PSI][GM_ORI_N_W];
        gm_cumulants_pair(mix, k, 1 - k, T_tr, T_rot, P);
        gm_orientation_pair(mix, k, 1 - k, T_tr, T_rot, O);
        for (int q = 0; q < GM_CUM_N_PSI; q++)
            for (int w = 0; w < 4; w++)
                assert_true(fabs(O[q][w] - P[q][w]) <= 1e-11 * fabs(P[q][0]));
    }
    gm_mixture_free(mix);
}

static void test_against_collision_rule(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(0.7, 0.3, 4.0, 0.005);
    const long samples = 4000000L;
    for (size_t k = 0; k < 2; k++) {
        size_t i = 1 - k, p = k * 2 + i;
        double O[GM_ORI_N_PSI][GM_ORI_N_W];
        gm_orientation_pair(mix, k, i, T_tr, T_rot, O);
        gm_dsmc_pair pair;
        gm_dsmc_pair_init(mix, k, i, &pair);
        gm_rng r;
        gm_rng_seed(&r, 23, k);
        double thk = T_tr[k] / mix->mass[k], thi = T_tr[i] / mix->mass[i];
        double Ik = 0.25 * mix->inertia[k] * mix->mass[k] * mix->diameter[k] * mix->diameter[k];
        double Ii = 0.25 * mix->inertia[i] * mix->mass[i] * mix->diameter[i] * mix->diameter[i];
        double swk = sqrt(T_rot[k] / Ik), swi = sqrt(T_rot[i] / Ii);
        /* c.w in the scaled variables: (v.w1) sqrt(m Ik / (4 T_tr T_rot)) */
        double cwk = sqrt(mix->mass[k] * Ik / (4.0 * T_tr[k] * T_rot[k]));
        double s[GM_ORI_N_PSI][GM_ORI_N_W] = {{0}}, ss[GM_ORI_N_PSI][GM_ORI_N_W] = {{0}};
        for (long j = 0; j < samples; j++) {
            double v[3], c[3], w1[3], w2[3], e[3];
            double un = mc_pair_state(&r, thk, thi, swk, swi, v, c, w1, w2, e);
            double x = sq3(v) / (2 * thk), y = Ik * sq3(w1) / (2 * T_rot[k]);
            double cw = dot3(v, w1) * cwk, cw2 = cw * cw;
            double xp = x, yp = y, cw2p = cw2;
            if (un > 0) {
                gm_dsmc_collide(&pair, e, v, w1, c, w2, 0);
                xp = sq3(v) / (2 * thk);
                yp = Ik * sq3(w1) / (2 * T_rot[k]);
                double cwp = dot3(v, w1) * cwk;
                cw2p = cwp * cwp;
            }
            double kern = un > 0 ? 4 * M_PI * un : 0.0;
            for (int q = 0; q < GM_ORI_N_PSI; q++) {
                double d = kern * (psi_of(q, xp, yp, cw2p) - psi_of(q, x, y, cw2));
                for (int w = 0; w < GM_ORI_N_W; w++) {
                    double z = d * weight_of(w, x, y, cw2);
                    s[q][w] += z;
                    ss[q][w] += z * z;
                }
            }
        }
        double pre = mix->nu_coef[p] * 3.0 / (4.0 * sqrt(2.0 * M_PI));
        double worst = 0;
        for (int q = 0; q < GM_ORI_N_PSI; q++)
            for (int w = 0; w < GM_ORI_N_W; w++) {
                double m = s[q][w] / (double)samples;
                double err = sqrt((ss[q][w] / (double)samples - m * m) / (double)samples);
                double z = (O[q][w] / pre - m) / err;
                print_message("k=%zu psi %d weight %d: quadrature %.6g, Monte-Carlo %.6g +- "
                              "%.2g (%.1f sigma)\n",
                              k, q, w, O[q][w] / pre, m, err, z);
                worst = fmax(worst, fabs(z));
            }
        assert_true(worst < 4.5);
    }
    gm_mixture_free(mix);
}

/* The solver's reduced evaluation gives the same phi row and column. */
static void test_reduced_equals_full(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(0.7, 0.3, 4.0, 0.005);
    double O[GM_ORI_N_PSI][GM_ORI_N_W], R[GM_ORI_N_PSI][GM_ORI_N_W];
    gm_orientation_pair(mix, 1, 0, T_tr, T_rot, O);
    gm_orientation_pair_new(mix, 1, 0, T_tr, T_rot, R);
    for (int q = 0; q < GM_ORI_N_PSI; q++)
        for (int w = 0; w < GM_ORI_N_W; w++)
            if (q == GM_ORI_PHI || w == GM_ORI_W_PHI)
                assert_true(fabs(R[q][w] - O[q][w]) <= 1e-14 * fabs(O[GM_ORI_PHI][GM_ORI_W_PHI]));
            else
                assert_true(isnan(R[q][w]));
    gm_mixture_free(mix);
}

/* Equilibrium (eps = 1, beta = 1, one temperature): collisions keep the
 * Maxwellian, so no orientation is produced and no energy moves. */
static void test_equilibrium_produces_nothing(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(1.0, 1.0, 4.0, 0.005);
    const double T[2] = {1.0, 1.0};
    double O[GM_ORI_N_PSI][GM_ORI_N_W];
    gm_orientation_pair(mix, 1, 0, T, T, O);
    double scale = fabs(O[GM_ORI_PHI][GM_ORI_W_PHI]);
    assert_true(scale > 0.1);
    for (int q = 0; q < GM_ORI_N_PSI; q++)
        assert_true(fabs(O[q][0]) <= 1e-13 * scale);
    gm_mixture_free(mix);
}

/* The memory with an orientation: b = 0 is the isotropic memory bit for
 * bit, and the two parts keep their weights' sum (f tau_par + (1 - f)
 * tau_perp = 1) for b != 0, with less along the spin for b < 0. */
static void test_memory_orientation(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(0.9, 0.5, 10.0, 0.0);
    const double Tt[2] = {1.0, 1.39}, Tr[2] = {0.86, 2.55};
    gm_precession a, b, c;
    gm_precession_eval(mix, 1, Tt, Tr, 0.011, 80.0, &a);
    gm_precession_eval_oriented(mix, 1, Tt, Tr, 0.011, 80.0, 0.0, &b);
    assert_memory_equal(&a, &b, sizeof a);
    assert_true(a.f_par == 1.0 / 3.0 && a.p > 0.01);
    gm_precession_eval_oriented(mix, 1, Tt, Tr, 0.011, 80.0, -0.3, &c);
    assert_rel(c.f_par, (1.0 - 0.36) / 3.0, 1e-15);
    assert_rel(c.f_par * c.tau_par + (1.0 - c.f_par) * c.tau_perp, 1.0, 1e-14);
    assert_true(c.ratio < a.ratio);
    gm_mixture_free(mix);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shared_entries),
        cmocka_unit_test(test_against_collision_rule),
        cmocka_unit_test(test_equilibrium_produces_nothing),
        cmocka_unit_test(test_reduced_equals_full),
        cmocka_unit_test(test_memory_orientation),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    size_t total = sizeof tests / sizeof tests[0];
    printf("%zu passed, %d failed\n", total - (size_t)failed, failed);
    return failed ? 1 : 0;
}
