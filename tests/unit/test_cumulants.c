/* The non-Maxwellian HCS (core/cumulants.h), checked two ways: its
 * collision integrals against a Monte-Carlo average of the collision rule
 * itself (gm_dsmc_collide) under non-Maxwellian weights, and against closed
 * forms in limits: the Maxwellian parts are the paper's cooling rates, and
 * one component of smooth inelastic spheres has the first-Sonine
 * a2 = 16(1-eps)(1-2eps^2)/(81-17eps+30eps^2(1-eps)). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "core/cooling.h"
#include "core/cumulants.h"
#include "core/dsmc.h"
#include "core/rng.h"
#include "core_fixtures.h"
#include "mc_pair.h"

/* x = v^2/(2 theta), y = I w^2/(2 T_rot) of particle 1 before and after,
 * and the weight of each cumulant (cumulants.h). */
static double s2(double x) { return 15.0 / 8.0 - 2.5 * x + 0.5 * x * x; }
static double s1(double x) { return 1.5 - x; }

static double psi_of(int psi, double x, double y)
{
    switch (psi) {
    case GM_CUM_X:
        return x;
    case GM_CUM_Y:
        return y;
    case GM_CUM_XX:
        return x * x;
    case GM_CUM_YY:
        return y * y;
    default:
        return x * y;
    }
}

static double weight_of(int w, double x1, double y1, double x2, double y2)
{
    switch (w) {
    case GM_CUM_W_MAXWELL:
        return 1;
    case GM_CUM_W_A20_1:
        return s2(x1);
    case GM_CUM_W_A02_1:
        return s2(y1);
    case GM_CUM_W_A11_1:
        return s1(x1) * s1(y1);
    case GM_CUM_W_A20_2:
        return s2(x2);
    case GM_CUM_W_A02_2:
        return s2(y2);
    default:
        return s1(x2) * s1(y2);
    }
}

/* The weight of one cumulant q = 0, 1, 2 (a20, a02, a11) of one particle. */
static double one_weight(int q, double x, double y)
{
    return q == 0 ? s2(x) : (q == 1 ? s2(y) : s1(x) * s1(y));
}

static double sq3(const double a[3]) { return a[0] * a[0] + a[1] * a[1] + a[2] * a[2]; }

/* The quadrature against 4 pi <Theta(u.e)(u.e) W (psi' - psi)> sampled with
 * Maxwellian velocities and spins and e uniform, per unit n sigma^2 g2. */
static void test_against_collision_rule(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(0.7, 0.3, 4.0, 0.005);
    const double T_tr[2] = {1.0, 1.3}, T_rot[2] = {0.8, 1.6};
    const long samples = 4000000L;
    for (size_t k = 0; k < 2; k++) {
        size_t i = 1 - k, p = k * 2 + i;
        double P[GM_CUM_N_PSI][GM_CUM_N_W], PB[GM_CUM_N_PSI][3][3];
        gm_cumulants_pair(mix, k, i, T_tr, T_rot, P);
        gm_cumulants_pair_products(mix, k, i, T_tr, T_rot, PB);
        gm_dsmc_pair pair;
        gm_dsmc_pair_init(mix, k, i, &pair);
        gm_rng r;
        gm_rng_seed(&r, 11, k);
        double thk = T_tr[k] / mix->mass[k], thi = T_tr[i] / mix->mass[i];
        double Ik = 0.25 * mix->inertia[k] * mix->mass[k] * mix->diameter[k] * mix->diameter[k];
        double Ii = 0.25 * mix->inertia[i] * mix->mass[i] * mix->diameter[i] * mix->diameter[i];
        double swk = sqrt(T_rot[k] / Ik), swi = sqrt(T_rot[i] / Ii);
        double s[GM_CUM_N_PSI][GM_CUM_N_W] = {{0}}, ss[GM_CUM_N_PSI][GM_CUM_N_W] = {{0}};
        double sb[GM_CUM_N_PSI][9] = {{0}}, ssb[GM_CUM_N_PSI][9] = {{0}};
        for (long j = 0; j < samples; j++) {
            double v[3], c[3], w1[3], w2[3], e[3];
            double un = mc_pair_state(&r, thk, thi, swk, swi, v, c, w1, w2, e);
            double x1 = sq3(v) / (2 * thk), y1 = Ik * sq3(w1) / (2 * T_rot[k]);
            double x2 = sq3(c) / (2 * thi), y2 = Ii * sq3(w2) / (2 * T_rot[i]);
            double x1p = x1, y1p = y1;
            if (un > 0) {
                double v1[3], u1[3], v2[3], u2[3];
                memcpy(v1, v, sizeof v1);
                memcpy(u1, w1, sizeof u1);
                memcpy(v2, c, sizeof v2);
                memcpy(u2, w2, sizeof u2);
                gm_dsmc_collide(&pair, e, v1, u1, v2, u2, 0);
                x1p = sq3(v1) / (2 * thk);
                y1p = Ik * sq3(u1) / (2 * T_rot[k]);
            }
            double kern = un > 0 ? 4 * M_PI * un : 0.0;
            for (int q = 0; q < GM_CUM_N_PSI; q++) {
                double d = kern * (psi_of(q, x1p, y1p) - psi_of(q, x1, y1));
                for (int w = 0; w < GM_CUM_N_W; w++) {
                    double z = d * weight_of(w, x1, y1, x2, y2);
                    s[q][w] += z;
                    ss[q][w] += z * z;
                }
                for (int w = 0; w < 9; w++) {
                    double z = d * one_weight(w / 3, x1, y1) * one_weight(w % 3, x2, y2);
                    sb[q][w] += z;
                    ssb[q][w] += z * z;
                }
            }
        }
        double pre = mix->nu_coef[p] * 3.0 / (4.0 * sqrt(2.0 * M_PI));
        double worst = 0;
        for (int q = 0; q < GM_CUM_N_PSI; q++)
            for (int w = 0; w < GM_CUM_N_W; w++) {
                double m = s[q][w] / (double)samples;
                double err = sqrt((ss[q][w] / (double)samples - m * m) / (double)samples);
                double z = (P[q][w] / pre - m) / err;
                print_message("k=%zu psi %d weight %d: quadrature %.6g, Monte-Carlo %.6g +- "
                              "%.2g (%.1f sigma)\n",
                              k, q, w, P[q][w] / pre, m, err, z);
                worst = fmax(worst, fabs(z));
            }
        /* the products of a cumulant of each particle */
        for (int q = 0; q < GM_CUM_N_PSI; q++)
            for (int w = 0; w < 9; w++) {
                double m = sb[q][w] / (double)samples;
                double err = sqrt((ssb[q][w] / (double)samples - m * m) / (double)samples);
                double z = (PB[q][w / 3][w % 3] / pre - m) / err;
                print_message("k=%zu psi %d product %d x %d: quadrature %.6g, Monte-Carlo %.6g +- "
                              "%.2g (%.1f sigma)\n",
                              k, q, w / 3, w % 3, PB[q][w / 3][w % 3] / pre, m, err, z);
                worst = fmax(worst, fabs(z));
            }
        assert_true(worst < 4.5);
    }
    gm_mixture_free(mix);
}

/* The Maxwellian parts are the paper's cooling rates, pair by pair:
 * xi_ki^tr = -(2/3) P[x][1], xi_ki^rot = -(2/3) P[y][1]. */
static void test_maxwell_limit(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(0.7, 0.3, 4.0, 0.005);
    const double T_tr[2] = {1.0, 1.3}, T_rot[2] = {0.8, 1.6};
    for (size_t k = 0; k < 2; k++)
        for (size_t i = 0; i < 2; i++) {
            double P[GM_CUM_N_PSI][GM_CUM_N_W];
            gm_cumulants_pair(mix, k, i, T_tr, T_rot, P);
            assert_rel(-2.0 / 3.0 * P[GM_CUM_X][0], gm_cooling_rate_tr_pair(mix, k, i, T_tr, T_rot),
                       1e-12);
            assert_rel(-2.0 / 3.0 * P[GM_CUM_Y][0],
                       gm_cooling_rate_rot_pair(mix, k, i, T_tr, T_rot), 1e-12);
        }
    gm_mixture_free(mix);
}

/* One component of smooth inelastic spheres: the first-Sonine a2. */
static void test_smooth_a2(void **state)
{
    (void)state;
    const double eps[5] = {0.2, 0.5, 0.7, 0.9, 0.99};
    for (int j = 0; j < 5; j++) {
        gm_mixture *mix = fixture_one(eps[j], -1.0, 0.4);
        double T_tr[1] = {1.0}, T_rot[1] = {NAN}, a20[1], a02[1], a11[1];
        gm_cumulants_result res;
        gm_error err;
        assert_int_equal(gm_cumulants_hcs(mix, 0.0, T_tr, T_rot, a20, a02, a11, &res, &err), GM_OK);
        print_message("eps = %.2f: a2 = %.12g, closed form %.12g\n", eps[j], a20[0],
                      gm_cumulants_a2_smooth(eps[j]));
        assert_rel(a20[0], gm_cumulants_a2_smooth(eps[j]), 1e-10);
        assert_true(isnan(a02[0]) && isnan(a11[0]));
        gm_mixture_free(mix);
    }
}

/* One component of smooth spheres: the cooling rate of the ansatz is
 * xi = xi_M (1 + 3/16 a2 + 9/1024 a2^2) (both particles weighted, the
 * product term exact), a closed form of one product integral. */
static void test_smooth_cooling_products(void **state)
{
    (void)state;
    const double eps[3] = {0.2, 0.5, 0.8};
    for (int j = 0; j < 3; j++) {
        gm_mixture *mix = fixture_one(eps[j], -1.0, 0.4);
        const double T_tr[1] = {1.3}, T_rot[1] = {NAN};
        double P[GM_CUM_N_PSI][GM_CUM_N_W], PB[GM_CUM_N_PSI][3][3];
        gm_cumulants_pair(mix, 0, 0, T_tr, T_rot, P);
        gm_cumulants_pair_products(mix, 0, 0, T_tr, T_rot, PB);
        assert_rel((P[GM_CUM_X][GM_CUM_W_A20_1] + P[GM_CUM_X][GM_CUM_W_A20_2]) /
                       P[GM_CUM_X][GM_CUM_W_MAXWELL],
                   3.0 / 16.0, 1e-10);
        assert_rel(PB[GM_CUM_X][0][0] / P[GM_CUM_X][GM_CUM_W_MAXWELL], 9.0 / 1024.0, 1e-10);
        gm_mixture_free(mix);
    }
}

/* The non-linear HCS solves its own balances, and where the cumulants are
 * small it is the linear one up to their squares: a rough one-component
 * gas at eps = 0.99 (|a| ~ 1e-2), and the smooth gas at eps = 0.5. */
static void test_nonlinear_solution(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(0.7, 0.3, 4.0, 0.005);
    double T_tr[2] = {1.0, 1.0}, T_rot[2] = {1.0, 1.0}, a20[2], a02[2], a11[2];
    gm_cumulants_result res;
    gm_error err;
    assert_int_equal(gm_cumulants_hcs_nonlinear(mix, 0.0, T_tr, T_rot, a20, a02, a11, &res, &err),
                     GM_OK);
    assert_true(res.lambda_reached == 1.0 && res.residual <= 1e-9);
    /* the balances, from the pair integrals */
    double a[2][3] = {{a20[0], a02[0], a11[0]}, {a20[1], a02[1], a11[1]}};
    for (size_t k = 0; k < 2; k++) {
        double J[GM_CUM_N_PSI] = {0};
        for (size_t i = 0; i < 2; i++) {
            double P[GM_CUM_N_PSI][GM_CUM_N_W], PB[GM_CUM_N_PSI][3][3];
            gm_cumulants_pair(mix, k, i, T_tr, T_rot, P);
            gm_cumulants_pair_products(mix, k, i, T_tr, T_rot, PB);
            for (int psi = 0; psi < GM_CUM_N_PSI; psi++) {
                J[psi] += P[psi][0];
                for (int q = 0; q < 3; q++) {
                    J[psi] += a[k][q] * P[psi][1 + q] + a[i][q] * P[psi][4 + q];
                    for (int r = 0; r < 3; r++)
                        J[psi] += a[k][q] * a[i][r] * PB[psi][q][r];
                }
            }
        }
        double xi = res.cooling_rate;
        assert_rel(-2.0 / 3.0 * J[GM_CUM_X], xi, 1e-9);
        assert_rel(-2.0 / 3.0 * J[GM_CUM_Y], xi, 1e-9);
        assert_true(fabs(J[GM_CUM_XX] + 7.5 * xi * (1 + a[k][0])) <= 1e-9 * xi);
        assert_true(fabs(J[GM_CUM_YY] + 7.5 * xi * (1 + a[k][1])) <= 1e-9 * xi);
        assert_true(fabs(J[GM_CUM_XY] + 4.5 * xi * (1 + a[k][2])) <= 1e-9 * xi);
    }
    gm_mixture_free(mix);

    mix = fixture_one(0.99, 0.5, 0.4);
    double t1[1] = {1.0}, r1[1] = {1.0}, l20[1], l02[1], l11[1], n20[1], n02[1], n11[1];
    assert_int_equal(gm_cumulants_hcs(mix, 0.0, t1, r1, l20, l02, l11, &res, &err), GM_OK);
    double lin_ratio = r1[0] / t1[0];
    t1[0] = r1[0] = 1.0;
    assert_int_equal(gm_cumulants_hcs_nonlinear(mix, 0.0, t1, r1, n20, n02, n11, &res, &err),
                     GM_OK);
    double big = fmax(fabs(l20[0]), fmax(fabs(l02[0]), fabs(l11[0])));
    print_message("eps 0.99: linear a = %.6g %.6g %.6g, non-linear %.6g %.6g %.6g\n", l20[0],
                  l02[0], l11[0], n20[0], n02[0], n11[0]);
    assert_true(big > 1e-3 && big < 0.05);
    assert_true(fabs(n20[0] - l20[0]) <= 4 * big * big && fabs(n02[0] - l02[0]) <= 4 * big * big &&
                fabs(n11[0] - l11[0]) <= 4 * big * big);
    assert_true(fabs(r1[0] / t1[0] / lin_ratio - 1) <= 4 * big * big);
    gm_mixture_free(mix);
}

/* The negative part of the ansatz against a direct midpoint sum over the
 * Maxwellian density of x and y (2/sqrt(pi) sqrt(t) e^-t each): zero while
 * 1 + a02 S2(y) >= 0 (a02 <= 0.8, S2 >= -5/4), positive beyond. */
static double negative_direct(double a20, double a02, double a11, int rot)
{
    const int n = 4000;
    const double h = 40.0 / n, c = 2.0 / sqrt(M_PI);
    double nu = 0;
    for (int p = 0; p < n; p++) {
        double x = (p + 0.5) * h, wx = c * sqrt(x) * exp(-x) * h;
        if (!rot) {
            nu += wx * fmax(0.0, -(1 + a20 * s2(x)));
            continue;
        }
        for (int q = 0; q < n; q += 4) { /* y on a 4x coarser grid */
            double y = (q + 2.0) * h, wy = c * sqrt(y) * exp(-y) * 4 * h;
            nu += wx * wy * fmax(0.0, -(1 + a20 * s2(x) + a02 * s2(y) + a11 * s1(x) * s1(y)));
        }
    }
    return nu;
}

static void test_negative_part(void **state)
{
    (void)state;
    assert_true(gm_cumulants_negative_part(0.0, 0.8, 0.0) == 0.0);
    assert_true(gm_cumulants_negative_part(0.2, NAN, NAN) == 0.0);
    const double cases[4][3] = {
        {0.36, 1.18, 0.34}, {-0.08, -0.25, 0.007}, {0.0, 1.5, 0.0}, {-0.5, 0.0, 0.0}};
    for (int j = 0; j < 4; j++) {
        int rot = j < 3;
        double a02 = rot ? cases[j][1] : NAN, a11 = rot ? cases[j][2] : NAN;
        double got = gm_cumulants_negative_part(cases[j][0], a02, a11);
        double want = negative_direct(cases[j][0], cases[j][1], cases[j][2], rot);
        print_message("a = %g %g %g: nu = %.6g, direct %.6g\n", cases[j][0], cases[j][1],
                      cases[j][2], got, want);
        assert_true(got > 0 && fabs(got - want) <= 0.002 * want + 1e-6);
    }
}

/* A deadline already past: the solve stops with GM_EBUDGET and says why,
 * leaving the outputs untouched. */
static void test_deadline(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(0.7, 0.3, 4.0, 0.005);
    double T_tr[2] = {1.0, 1.3}, T_rot[2] = {0.8, 1.6}, a20[2] = {7, 7}, a02[2], a11[2];
    gm_cumulants_result res;
    gm_error err;
    assert_int_equal(gm_cumulants_hcs(mix, 1e-300, T_tr, T_rot, a20, a02, a11, &res, &err),
                     GM_EBUDGET);
    assert_non_null(strstr(err.message, "deadline"));
    assert_true(T_tr[1] == 1.3 && a20[0] == 7);
    gm_mixture_free(mix);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_maxwell_limit),
        cmocka_unit_test(test_smooth_a2),
        cmocka_unit_test(test_against_collision_rule),
        cmocka_unit_test(test_smooth_cooling_products),
        cmocka_unit_test(test_nonlinear_solution),
        cmocka_unit_test(test_negative_part),
        cmocka_unit_test(test_deadline),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    size_t total = sizeof tests / sizeof tests[0];
    printf("%zu passed, %d failed\n", total - (size_t)failed, failed);
    return failed ? 1 : 0;
}
