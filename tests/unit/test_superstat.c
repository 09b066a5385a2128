/* The HCS as a mixture of Maxwellians (core/superstat.h).  The solver
 * assembles its balances from a polynomial form of the pair integrals; here
 * the state it returns is checked two ways: against the exact pair
 * integrals themselves (gm_cumulants_pair's Maxwellian column at every pair
 * of components, no polynomial form), and against a Monte-Carlo
 * average of the collision rule (gm_dsmc_collide) over particles drawn from
 * the continuous family (log-normal, and coupled where the log-normal has no
 * root); its cumulants against the families' closed forms; then what it
 * refuses, and why. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <gsl/gsl_integration.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/clock.h"
#include "core/cumulants.h"
#include "core/dsmc.h"
#include "core/hcs.h"
#include "core/rng.h"
#include "core/superstat.h"
#include "core_fixtures.h"
#include "mc_pair.h"

#define NODES GM_SUPERSTAT_NODES

/* The paper's HCS of mix (T_tr[0] = 1). */
static void paper_hcs(const gm_mixture *mix, double *T_tr, double *T_rot, double *zeta)
{
    gm_hcs_workspace *w = gm_hcs_alloc(mix);
    gm_hcs_result res;
    assert_int_equal(gm_hcs_solve(w, 1.0, NULL, NULL, 0, T_tr, T_rot, &res, NULL), GM_OK);
    gm_hcs_free(w);
    *zeta = res.cooling_rate;
}

/* Standard normal nodes and weights from GSL's Hermite rule for the
 * weight exp(-t^2) (z = sqrt 2 t, w / sqrt pi); the solver builds the same
 * nodes from the weight exp(-x^2/2). */
static void normal_rule(double *z, double *w)
{
    gsl_integration_fixed_workspace *fw =
        gsl_integration_fixed_alloc(gsl_integration_fixed_hermite, NODES, 0.0, 1.0, 0.0, 0.0);
    const double *t = gsl_integration_fixed_nodes(fw), *wt = gsl_integration_fixed_weights(fw);
    for (int i = 0; i < NODES; i++) {
        z[i] = M_SQRT2 * t[i];
        w[i] = wt[i] / sqrt(M_PI);
    }
    gsl_integration_fixed_free(fw);
}

/* A rotating species' component at the standard normal values (za, zb) in
 * the family of res (superstat.h's definition, written out again). */
static void component(const gm_superstat_result *res, size_t k, double za, double zb, double *tv,
                      double *tw)
{
    const double *p = res->param[k];
    if (res->family == GM_SUPERSTAT_COUPLED) {
        *tw = exp(p[2] + p[3] * zb);
        *tv = exp(p[0] + p[1] * za) * (1 - p[4] + p[4] * exp(p[3] * zb - p[3] * p[3] / 2));
    } else {
        *tv = exp(p[0] + p[1] * za);
        *tw = exp(p[2] + p[3] * (p[4] * za + sqrt(1 - p[4] * p[4]) * zb));
    }
}

/* Every balance of the state res (for mix) from the exact pair integrals:
 * the largest |production + decay zeta moment| / (zeta moment). */
static double worst_balance(const gm_mixture *mix, const gm_superstat_result *res)
{
    size_t n = mix->n, per = NODES * NODES, M = n * per;
    double z[NODES], w[NODES];
    normal_rule(z, w);
    double *cw = malloc(3 * M * sizeof *cw);
    double *ct = cw + M, *cr = cw + 2 * M;
    for (size_t a = 0; a < M; a++) {
        size_t k = a / per, ia = (a % per) / NODES, ib = a % NODES;
        const double *p = res->param[k];
        int rot = mix->rotates[k];
        /* without rotation the spin direction of the rule is not used:
         * weight on its first node only, the whole of it */
        cw[a] = rot ? w[ia] * w[ib] : (ib == 0 ? w[ia] : 0.0);
        ct[a] = exp(p[0] + p[1] * z[ia]);
        cr[a] = 1.0;
        if (rot)
            component(res, k, z[ia], z[ib], &ct[a], &cr[a]);
    }
    /* the Maxwellian column of gm_cumulants_pair, bit for bit
     * (test_maxwell_column), at each pair of components' temperatures */
    gm_cumulants_maxwell_ws *ws = gm_cumulants_maxwell_ws_alloc();
    double worst = 0;
    const int decay[GM_CUM_N_PSI] = {1, 1, 2, 2, 2};
    for (size_t k = 0; k < n; k++) {
        double G[GM_CUM_N_PSI] = {0}, Mo[GM_CUM_N_PSI] = {0};
        for (size_t a = k * per; a < (k + 1) * per; a++) {
            if (cw[a] == 0.0)
                continue;
            double t = ct[a], r = cr[a];
            double scale[GM_CUM_N_PSI] = {t, r, t * t, r * r, t * r};
            Mo[0] += cw[a] * 1.5 * t, Mo[1] += cw[a] * 1.5 * r, Mo[2] += cw[a] * 3.75 * t * t;
            Mo[3] += cw[a] * 3.75 * r * r, Mo[4] += cw[a] * 2.25 * t * r;
            for (size_t b = 0; b < M; b++) {
                if (cw[b] == 0.0)
                    continue;
                double P[GM_CUM_N_PSI];
                gm_cumulants_pair_maxwell(ws, mix, k, b / per, ct[a], cr[a], ct[b], cr[b], P);
                for (int psi = 0; psi < GM_CUM_N_PSI; psi++)
                    G[psi] += cw[a] * cw[b] * scale[psi] * P[psi];
            }
        }
        for (int psi = 0; psi < GM_CUM_N_PSI; psi++) {
            if (!mix->rotates[k] && psi != GM_CUM_X && psi != GM_CUM_XX)
                continue;
            double zeta = res->cooling_rate;
            worst = fmax(worst, fabs(G[psi] + decay[psi] * zeta * Mo[psi]) / (zeta * Mo[psi]));
        }
    }
    gm_cumulants_maxwell_ws_free(ws);
    free(cw);
    return worst;
}

/* Solves mix, checks the state's balances from the exact integrals and
 * its cumulants against the family's closed forms (to rel_moments: the
 * rule's truncation), and that it is of the family expected. */
static void solve_and_check(gm_mixture *mix, double tolerance, int family, double rel_moments)
{
    size_t n = mix->n;
    double T_tr[GM_SUPERSTAT_MAX_SPECIES], T_rot[GM_SUPERSTAT_MAX_SPECIES], zeta;
    double a20[GM_SUPERSTAT_MAX_SPECIES], a02[GM_SUPERSTAT_MAX_SPECIES],
        a11[GM_SUPERSTAT_MAX_SPECIES];
    paper_hcs(mix, T_tr, T_rot, &zeta);
    gm_superstat_result res;
    gm_error err;
    assert_int_equal(gm_superstat_hcs(mix, 0, zeta, T_tr, T_rot, a20, a02, a11, &res, &err), GM_OK);
    assert_true(res.residual < GM_SUPERSTAT_TOLERANCE);
    assert_rel(T_tr[0], 1.0, 0.0); /* the requested scale, exactly */
    assert_int_equal(res.family, family);
    double worst = worst_balance(mix, &res);
    printf("  %zu species, family %d: balances from the exact integrals hold to %.2g\n", n,
           res.family, worst);
    assert_true(worst < tolerance);
    if (family == GM_SUPERSTAT_COUPLED) {
        /* a02 = e^{s2^2} - 1, a11 = lam a02, 1 + a20 = e^{s1^2} (1 + lam^2
         * a02), T_w = e^{m2 + s2^2/2}, T_v = e^{m1 + s1^2/2} */
        for (size_t k = 0; k < n; k++) {
            const double *p = res.param[k];
            assert_true(p[4] > 0 && p[4] < GM_SUPERSTAT_LAM_MAX);
            double A02 = exp(p[3] * p[3]) - 1;
            assert_rel(1 + a02[k], 1 + A02, rel_moments);
            assert_rel(1 + a11[k], 1 + p[4] * A02, rel_moments);
            assert_rel(1 + a20[k], exp(p[1] * p[1]) * (1 + p[4] * p[4] * A02), rel_moments);
            assert_rel(T_tr[k], exp(p[0] + p[1] * p[1] / 2), rel_moments);
            assert_rel(T_rot[k], exp(p[2] + p[3] * p[3] / 2), rel_moments);
        }
        return;
    }
    /* the log-normal's moments: <theta^2>/<theta>^2 = exp(s^2) and
     * <theta_v theta_w>/(<theta_v><theta_w>) = exp(r s1 s2); the 5-point
     * rule integrates them to 1e-5 and 2e-4 at Fig. 1's largest spreads
     * (s1 = 0.47, s2 = 0.76): its own truncation, not the solver's */
    for (size_t k = 0; k < n; k++) {
        const double *p = res.param[k];
        assert_rel(1 + a20[k], exp(p[1] * p[1]), rel_moments);
        assert_rel(T_tr[k], exp(p[0] + p[1] * p[1] / 2), rel_moments);
        if (!mix->rotates[k])
            continue;
        assert_rel(1 + a02[k], exp(p[3] * p[3]), rel_moments);
        assert_rel(1 + a11[k], exp(p[4] * p[1] * p[3]), rel_moments);
        assert_rel(T_rot[k], exp(p[2] + p[3] * p[3] / 2), rel_moments);
    }
}

static void test_one_species_state(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_one(0.5, 0.5, 0.4);
    solve_and_check(mix, 1e-7, GM_SUPERSTAT_LOGNORMAL, 5e-4);
    gm_mixture_free(mix);
}

static void test_fig1_state(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_fig1();
    solve_and_check(mix, 1e-7, GM_SUPERSTAT_LOGNORMAL, 5e-4);
    gm_mixture_free(mix);
}

/* One species at eps = beta = 0.5: every balance of the returned state by
 * a seeded average of the collision rule.  Both particles are drawn from
 * the log-normal itself (not the solver's nodes: their difference, 1e-5
 * in the moments, is far below the sampling error); the production of psi
 * per particle is n sigma^2 g2 * 4 pi * E[max(g.e, 0) (psi' - psi)], e
 * uniform on the sphere. */
static void balances_against_collision_rule(double eps, double beta, int family)
{
    gm_mixture *mix = fixture_one(eps, beta, 0.4);
    double T_tr[1], T_rot[1], zeta, a20[1], a02[1], a11[1];
    paper_hcs(mix, T_tr, T_rot, &zeta);
    gm_superstat_result res;
    assert_int_equal(gm_superstat_hcs(mix, 0, zeta, T_tr, T_rot, a20, a02, a11, &res, NULL), GM_OK);
    assert_int_equal(res.family, family);
    double m = mix->mass[0], sigma = mix->diameter[0];
    double I = mix->inertia[0] * m * sigma * sigma / 4.0;
    gm_dsmc_pair pair;
    gm_dsmc_pair_init(mix, 0, 0, &pair);
    gm_rng r;
    gm_rng_seed(&r, 20261212, 3);
    const long samples = 4000000;
    double sum[GM_CUM_N_PSI] = {0}, sum2[GM_CUM_N_PSI] = {0};
    for (long n = 0; n < samples; n++) {
        double th[2], tw[2];
        for (int j = 0; j < 2; j++) {
            double za = gm_rng_normal(&r), zb = gm_rng_normal(&r);
            component(&res, 0, za, zb, &th[j], &tw[j]);
        }
        double v1[3], v2[3], w1[3], w2[3], e[3];
        double un = mc_pair_state(&r, th[0] / m, th[1] / m, sqrt(tw[0] / I), sqrt(tw[1] / I), v1,
                                  v2, w1, w2, e);
        if (!(un > 0.0))
            continue;
        double x0 = 0.5 * m * (v1[0] * v1[0] + v1[1] * v1[1] + v1[2] * v1[2]);
        double y0 = 0.5 * I * (w1[0] * w1[0] + w1[1] * w1[1] + w1[2] * w1[2]);
        gm_dsmc_collide(&pair, e, v1, w1, v2, w2, 0);
        double x1 = 0.5 * m * (v1[0] * v1[0] + v1[1] * v1[1] + v1[2] * v1[2]);
        double y1 = 0.5 * I * (w1[0] * w1[0] + w1[1] * w1[1] + w1[2] * w1[2]);
        double d[GM_CUM_N_PSI] = {x1 - x0, y1 - y0, x1 * x1 - x0 * x0, y1 * y1 - y0 * y0,
                                  x1 * y1 - x0 * y0};
        for (int q = 0; q < GM_CUM_N_PSI; q++) {
            sum[q] += un * d[q];
            sum2[q] += un * un * d[q] * d[q];
        }
    }
    double pref = mix->density[0] * sigma * sigma * mix->g2[0] * 4.0 * M_PI;
    /* the state's own moments: each balance is J = -decay zeta <psi> */
    double Tt = T_tr[0], Tr = T_rot[0];
    double mom[GM_CUM_N_PSI] = {1.5 * Tt, 1.5 * Tr, 3.75 * Tt * Tt * (1 + a20[0]),
                                3.75 * Tr * Tr * (1 + a02[0]), 2.25 * Tt * Tr * (1 + a11[0])};
    const double decay[GM_CUM_N_PSI] = {1, 1, 2, 2, 2};
    double worst = 0.0;
    for (int q = 0; q < GM_CUM_N_PSI; q++) {
        double mean = sum[q] / (double)samples;
        double err = sqrt((sum2[q] / (double)samples - mean * mean) / (double)samples);
        double want = -decay[q] * res.cooling_rate * mom[q];
        double z = (pref * mean - want) / (pref * err);
        print_message(
            "psi %d: collision rule %.6g +- %.2g, the state's balance %.6g (%.1f sigma)\n", q,
            pref * mean, pref * err, want, z);
        worst = fmax(worst, fabs(z));
    }
    gm_mixture_free(mix);
    assert_true(worst < 4.5);
}

static void test_balances_against_collision_rule(void **state)
{
    (void)state;
    balances_against_collision_rule(0.5, 0.5, GM_SUPERSTAT_LOGNORMAL);
}

/* eps = 0.7, beta = -0.5: the log-normal has no root (its spin spread
 * would need a correlation beyond 1); the coupled family's, drawn from its
 * own continuous form */
static void test_coupled_against_collision_rule(void **state)
{
    (void)state;
    balances_against_collision_rule(0.7, -0.5, GM_SUPERSTAT_COUPLED);
}

/* The polynomial form's input: the Maxwellian column, bit for bit. */
static void test_maxwell_column(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_fig1();
    double T_tr[3] = {1.0, 17.0, 23.0}, T_rot[3] = {1.3, 25.0, 40.0};
    gm_cumulants_maxwell_ws *ws = gm_cumulants_maxwell_ws_alloc();
    for (size_t k = 0; k < 3; k++)
        for (size_t i = 0; i < 3; i++) {
            double P[GM_CUM_N_PSI][GM_CUM_N_W], Q[GM_CUM_N_PSI];
            gm_cumulants_pair(mix, k, i, T_tr, T_rot, P);
            gm_cumulants_pair_maxwell(ws, mix, k, i, T_tr[k], T_rot[k], T_tr[i], T_rot[i], Q);
            for (int psi = 0; psi < GM_CUM_N_PSI; psi++)
                assert_true(Q[psi] == P[psi][GM_CUM_W_MAXWELL]);
        }
    gm_cumulants_maxwell_ws_free(ws);
    gm_mixture_free(mix);
}

/* Fig. 2 at beta = -0.5: the light species would need its two
 * temperatures more correlated than the log-normal allows (simulated a20
 * 0.05, a02 2.3, a11 0.30: r = 1.09); the coupled family holds such a
 * state (lam = 0.13), and its root balances like the others. */
static void test_fig2_coupled(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_fig1();
    gm_mixture_set_restitution(mix, 0.5, -0.5, NULL);
    gm_mixture_prepare(mix, NULL);
    /* 1e-2: the 5-point rule's truncation of e^{2 s2 z} at the light
     * species' spread s2 = 0.93 (its 1 + a02 is 0.67 % below the
     * continuous family's; the balances themselves hold to 1e-11) */
    solve_and_check(mix, 1e-7, GM_SUPERSTAT_COUPLED, 1e-2);
    gm_mixture_free(mix);
}

/* Nearly smooth spheres (eps = 0.9, beta = -0.9): a negative a20 (flatter
 * than a Gaussian), which no mixture of Maxwellians holds; no root in
 * either family, said so, and the arrays left as they were. */
static void test_no_root_is_refused(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_one(0.9, -0.9, 0.4);
    double T_tr[1], T_rot[1], zeta, a[3] = {0};
    paper_hcs(mix, T_tr, T_rot, &zeta);
    double keep[2] = {T_tr[0], T_rot[0]};
    gm_superstat_result res;
    gm_error err;
    assert_int_equal(gm_superstat_hcs(mix, 0, zeta, T_tr, T_rot, a, a + 1, a + 2, &res, &err),
                     GM_ENOCONV);
    assert_non_null(strstr(err.message, "log-normal, no root"));
    assert_non_null(strstr(err.message, "coupled, no root"));
    assert_true(keep[0] == T_tr[0] && keep[1] == T_rot[0]);
    gm_mixture_free(mix);
}

static void test_limits(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_fig1();
    double T_tr[3], T_rot[3], zeta, a[9];
    paper_hcs(mix, T_tr, T_rot, &zeta);
    gm_superstat_result res;
    gm_error err;
    /* a deadline already past */
    assert_int_equal(gm_superstat_hcs(mix, gm_clock_seconds() - 1.0, zeta, T_tr, T_rot, a, a + 3,
                                      a + 6, &res, &err),
                     GM_EBUDGET);
    gm_mixture_free(mix);
    /* more species than it is solved for */
    gm_mixture *big = gm_mixture_alloc(GM_SUPERSTAT_MAX_SPECIES + 1);
    for (size_t k = 0; k <= GM_SUPERSTAT_MAX_SPECIES; k++)
        gm_mixture_set_species(big, k, 1.0 + k, 1.0, 0.01, 0.4, NULL);
    gm_mixture_set_restitution(big, 0.5, 0.5, NULL);
    gm_mixture_prepare(big, NULL);
    double Tb[GM_SUPERSTAT_MAX_SPECIES + 1], Rb[GM_SUPERSTAT_MAX_SPECIES + 1],
        ab[3 * (GM_SUPERSTAT_MAX_SPECIES + 1)];
    paper_hcs(big, Tb, Rb, &zeta);
    assert_int_equal(gm_superstat_hcs(big, 0, zeta, Tb, Rb, ab, ab + 5, ab + 10, &res, &err),
                     GM_ENOCONV);
    assert_non_null(strstr(err.message, "at most"));
    gm_mixture_free(big);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_one_species_state),
        cmocka_unit_test(test_fig1_state),
        cmocka_unit_test(test_balances_against_collision_rule),
        cmocka_unit_test(test_coupled_against_collision_rule),
        cmocka_unit_test(test_maxwell_column),
        cmocka_unit_test(test_fig2_coupled),
        cmocka_unit_test(test_no_root_is_refused),
        cmocka_unit_test(test_limits),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    size_t total = sizeof tests / sizeof tests[0];
    printf("%zu passed, %d failed\n", total - (size_t)failed, failed);
    return failed ? 1 : 0;
}
