/* The hard cases (near-smooth, near-elastic, heavy rough tracers, q = 0,
 * dense packing) and a scan of parameter space: every point
 * gives a checked number or a specific error. */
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
#include "core/hcs.h"
#include "core/msd.h"
#include "core/scene.h"
#include "core_fixtures.h"

/* max_k |xi_k - xi| / (terms of xi_k), over every rate of the mixture */
static double rate_spread(const gm_mixture *m, const double *T_tr, const double *T_rot, double xi)
{
    size_t n = m->n;
    double *xt = calloc(4 * n, sizeof *xt), *xr = xt + n, *mt = xr + n, *mr = mt + n;
    gm_cooling_rates(m, T_tr, T_rot, xt, xr, mt, mr);
    double worst = 0;
    for (size_t k = 0; k < n; k++) {
        worst = fmax(worst, fabs(xt[k] - xi) / fmax(mt[k], mt[0]));
        if (m->rotates[k])
            worst = fmax(worst, fabs(xr[k] - xi) / fmax(mr[k], mt[0]));
    }
    free(xt);
    return worst;
}

/* Solves a scene's HCS and checks every rate equals the common one. */
static void assert_hcs_ok(gm_scene *s, double tol)
{
    gm_error e;
    int status = gm_scene_solve(s, &e);
    if (status != GM_OK) {
        print_error("solve failed: %s\n", e.message);
        fail();
    }
    double spread = rate_spread(s->mix, s->T_tr, s->T_rot, s->cooling_rate);
    if (!(spread <= tol)) {
        print_error("rates differ by %.3g (> %.3g)\n", spread, tol);
        fail();
    }
}

static gm_scene *pair_scene(double m2, double n2, double eps, double beta, size_t nt)
{
    gm_scene *s = gm_scene_alloc(2, nt);
    gm_mixture_set_species(s->mix, 0, 1.0, 1.0, 0.01, 0.4, NULL);
    gm_mixture_set_species(s->mix, 1, m2, 2.0, n2, 0.4, NULL);
    gm_mixture_set_restitution(s->mix, eps, beta, NULL);
    return s;
}

/* Mass ratios 1:1e6 and 1e6:1 between two dense species; times 0 and 1e300. */
static void test_extreme_mass_ratios(void **state)
{
    (void)state;
    const double ratios[] = {1e6, 1e-6};
    for (size_t c = 0; c < 2; c++) {
        gm_scene *s = pair_scene(ratios[c], 0.01, 0.8, 0.5, 3);
        s->want = GM_WANT_MSD | GM_WANT_TEMPERATURE_SERIES | GM_WANT_DIFFUSION_SERIES;
        s->times[0] = 0;
        s->times[1] = 1.0;
        s->times[2] = 1e300;
        assert_hcs_ok(s, 1e-12);
        for (size_t p = 0; p < 6; p++) {
            assert_true(isfinite(s->msd[p]) && s->msd[p] >= 0);
            assert_true(isfinite(s->T_tr_series[p]));
        }
        assert_true(s->msd[0] == 0.0 && s->msd[3] == 0.0);
        /* the estimate includes the condition of the problem (a bound,
         * 1.7e-12 here): it must stay under the tolerance, no warning */
        assert_true(s->error_estimate < s->tolerance);
        assert_int_equal(s->n_warnings, 0);
        gm_scene_free(s);
    }
}

/* Densities spanning 12 and 14 decades: the rare species tends to the exact
 * tracer (n = 0) linearly in its density.  (The response is ~1e4 n2/n1,
 * not n2/n1: a hot-spinning rough tracer drives the host's weak rotation.) */
static void test_density_span(void **state)
{
    (void)state;
    gm_scene *t = pair_scene(10.0, 0.0, 0.7, 0.3, 0);
    gm_scene *a = pair_scene(10.0, 1e-14, 0.7, 0.3, 0);
    gm_scene *b = pair_scene(10.0, 1e-12, 0.7, 0.3, 0);
    assert_hcs_ok(t, 1e-13);
    assert_hcs_ok(a, 1e-13);
    assert_hcs_ok(b, 1e-13);
    double da = a->T_tr[1] - t->T_tr[1], db = b->T_tr[1] - t->T_tr[1];
    assert_rel(da, 0.0, 1e-8 * t->T_tr[1]);
    assert_rel(db / da, 100.0, 1e-3); /* linear response */
    gm_scene_free(t);
    gm_scene_free(a);
    gm_scene_free(b);
}

/* eps = 0 (perfectly inelastic normal impact), with beta = 1 and -1 + 1e-9. */
static void test_restitution_extremes(void **state)
{
    (void)state;
    const double cases[][2] = {
        {0.0, 0.5}, {0.0, 1.0}, {0.0, -1.0}, {0.5, -1 + 1e-9}, {1.0, -1 + 1e-9}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        gm_scene *s = pair_scene(5.0, 0.02, cases[c][0], cases[c][1], 0);
        assert_hcs_ok(s, 1e-6);
        gm_scene_free(s);
    }
}

/* Packing fraction: just below 1 computes and warns; 1 is refused; tiny is fine. */
static void test_packing_limits(void **state)
{
    (void)state;
    gm_scene *s = gm_scene_alloc(1, 0);
    double n_at_phi1 = 6 / M_PI;
    gm_mixture_set_species(s->mix, 0, 1, 1, 0.999 * n_at_phi1, 0.4, NULL);
    gm_mixture_set_restitution(s->mix, 0.9, 0.5, NULL);
    assert_hcs_ok(s, 1e-13);
    assert_true(s->n_warnings == 1 && strstr(s->warnings[0], "packing fraction"));
    gm_mixture_set_species(s->mix, 0, 1, 1, 1.0001 * n_at_phi1, 0.4, NULL);
    gm_error e;
    assert_int_equal(gm_scene_solve(s, &e), GM_EDOMAIN);
    /* under the dilute model g2 = 1 does not diverge: the reason is the
     * impossible packing */
    gm_mixture_set_pair_correlation(s->mix, GM_G2_DILUTE);
    assert_int_equal(gm_scene_solve(s, &e), GM_EDOMAIN);
    assert_non_null(strstr(e.message, "not a valid packing"));
    assert_null(strstr(e.message, "diverges"));
    gm_mixture_set_pair_correlation(s->mix, GM_G2_PY);
    gm_mixture_set_species(s->mix, 0, 1, 1, 1e-12, 0.4, NULL);
    assert_hcs_ok(s, 1e-13);
    assert_int_equal((int)s->n_warnings, 0);
    gm_scene_free(s);
}

/* eps = 1 with no species that rotates (q = 0): no collision dissipates,
 * whatever beta, so there is no cooling (as for eps = 1, beta = +-1). */
static void test_no_cooling_without_rotation(void **state)
{
    (void)state;
    for (size_t n = 1; n <= 2; n++) {
        gm_scene *s = gm_scene_alloc(n, 2);
        for (size_t k = 0; k < n; k++)
            gm_mixture_set_species(s->mix, k, 1.0 + 2.0 * (double)k, 1.0, 0.01, 0.0, NULL);
        gm_mixture_set_restitution(s->mix, 1.0, 0.3, NULL);
        s->want = GM_WANT_MSD;
        s->times[0] = 1.0;
        s->times[1] = 1e6;
        gm_error e;
        assert_int_equal(gm_scene_solve(s, &e), GM_OK);
        assert_true(s->cooling_rate == 0.0 && !isfinite(s->tau0)); /* rendered null */
        for (size_t k = 0; k < n; k++) {
            assert_true(s->T_tr[k] == 1.0 && isnan(s->T_rot[k]));
            /* no cooling: 6 D t - 6 D tau_v (1 - e^-t/tau_v) */
            double t = 1e6, D = s->D[k], tv = s->tau_v[k];
            assert_rel(s->msd[k * 2 + 1], 6 * D * t - 6 * D * tv * (1 - exp(-t / tv)), 1e-14);
        }
        gm_scene_free(s);
    }
}

/* A given start away from equilibrium in a mixture that conserves energy
 * (eps = beta = 1): it relaxes to equipartition at the temperature that
 * conserves the energy, sum n (T_tr + T_rot) / (2 sum n), and stays; any
 * time span is answered (the explicit steppers alone would need steps of
 * the relaxation time for ever), and past the relaxation the MSD grows by
 * exactly 6 D (t2 - t1). */
static void test_conserving_given_start_long_span(void **state)
{
    (void)state;
    gm_scene *s = gm_scene_alloc(2, 3);
    gm_mixture_set_species(s->mix, 0, 1, 1, 0.01, 0.4, NULL);
    gm_mixture_set_species(s->mix, 1, 10, 2, 0.005, 0.3, NULL);
    gm_mixture_set_restitution(s->mix, 1, 1, NULL);
    s->start = GM_START_GIVEN;
    s->T_tr0[0] = 1;
    s->T_rot0[0] = 2;
    s->T_tr0[1] = 3;
    s->T_rot0[1] = 1;
    s->want = GM_WANT_MSD | GM_WANT_TEMPERATURE_SERIES | GM_WANT_DIFFUSION_SERIES;
    s->times[0] = 1e4;
    s->times[1] = 1e7;
    s->times[2] = 1e12;
    gm_error e;
    assert_int_equal(gm_scene_solve(s, &e), GM_OK);
    double T_eq = (0.01 * (1 + 2) + 0.005 * (3 + 1)) / (2 * 0.015);
    for (size_t k = 0; k < 2; k++) {
        for (size_t j = 0; j < 3; j++) {
            assert_rel(s->T_tr_series[k * 3 + j], T_eq, 1e-10);
            assert_rel(s->T_rot_series[k * 3 + j], T_eq, 1e-10);
        }
        double D = s->D_series[k * 3 + 2];
        assert_rel(s->msd[k * 3 + 2] - s->msd[k * 3 + 1], 6 * D * (1e12 - 1e7), 1e-10);
    }
    assert_true(s->error_estimate < s->tolerance);
    gm_scene_free(s);
}

/* 100 species through the scene, with MSD at 0 and 1e300. */
static void test_hundred_species_scene(void **state)
{
    (void)state;
    size_t n = 100;
    gm_scene *s = gm_scene_alloc(n, 2);
    for (size_t k = 0; k < n; k++) {
        double mass = pow(10, 6.0 * (double)k / (double)(n - 1)); /* 1 .. 1e6 */
        gm_mixture_set_species(s->mix, k, mass, 1.0 + (double)(k % 5) * 0.2,
                               1e-4 * pow(10, -(double)(k % 13)), (double)(k % 4) / 6.0, NULL);
    }
    gm_mixture_set_restitution(s->mix, 0.6, 0.2, NULL);
    s->want = GM_WANT_MSD;
    s->times[0] = 0;
    s->times[1] = 1e300;
    assert_hcs_ok(s, 1e-11);
    for (size_t k = 0; k < n; k++)
        assert_true(isfinite(s->msd[k * 2 + 1]) && s->msd[k * 2 + 1] > 0);
    gm_scene_free(s);
}

/* The scan: eps x beta x mass ratio x q on a grid; every point must have an
 * HCS with all rates equal (checked independently of the solver), or fail
 * with a specific status - none does on this grid. */
static void test_parameter_scan(void **state)
{
    (void)state;
    const double eps[] = {0, 0.25, 0.5, 0.75, 0.9, 0.99, 1};
    const double beta[] = {-1, -0.9999, -0.99, -0.9, -0.5, 0, 0.5, 0.9, 1};
    const double ratio[] = {1e-6, 1e-3, 0.1, 1, 10, 1e3, 1e6};
    const double q[] = {0, 0.1, 0.4, 2.0 / 3};
    size_t points = 0, continued = 0;
    double worst = 0;
    int most_iterations = 0;
    for (size_t a = 0; a < sizeof eps / sizeof eps[0]; a++)
        for (size_t b = 0; b < sizeof beta / sizeof beta[0]; b++)
            for (size_t c = 0; c < sizeof ratio / sizeof ratio[0]; c++)
                for (size_t d = 0; d < sizeof q / sizeof q[0]; d++) {
                    gm_mixture *m = gm_mixture_alloc(2);
                    gm_mixture_set_species(m, 0, 1.0, 1.0, 0.01, 0.4, NULL);
                    gm_mixture_set_species(m, 1, ratio[c], 1.5, 0.005, q[d], NULL);
                    gm_mixture_set_restitution(m, eps[a], beta[b], NULL);
                    assert_int_equal(gm_mixture_prepare(m, NULL), GM_OK);
                    gm_hcs_workspace *w = gm_hcs_alloc(m);
                    double T[2], Tr[2];
                    gm_hcs_result res;
                    gm_error e;
                    int status = gm_hcs_solve(w, 1.0, NULL, NULL, 0, T, Tr, &res, &e);
                    if (status != GM_OK) {
                        print_error("eps %g beta %g ratio %g q %g: %s\n", eps[a], beta[b], ratio[c],
                                    q[d], e.message);
                        fail();
                    }
                    double spread = rate_spread(m, T, Tr, res.cooling_rate);
                    /* near beta = -1 the translational rates are differences
                     * of terms (1+beta)^-1 larger: allow for that round-off */
                    double allowed = 1e-12 / fmin(1.0, 1e2 * (1 + beta[b]) + 1e-300);
                    if (!(spread <= fmax(1e-12, fmin(allowed, 1e-8)))) {
                        print_error("eps %g beta %g ratio %g q %g: spread %.3g\n", eps[a], beta[b],
                                    ratio[c], q[d], spread);
                        fail();
                    }
                    worst = fmax(worst, spread);
                    most_iterations =
                        res.iterations > most_iterations ? res.iterations : most_iterations;
                    continued += (size_t)res.used_continuation;
                    points++;
                    gm_hcs_free(w);
                    gm_mixture_free(m);
                }
    print_message("scan: %zu points converged, worst rate spread %.3g, at most %d iterations, "
                  "%zu needed continuation\n",
                  points, worst, most_iterations, continued);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_extreme_mass_ratios),
        cmocka_unit_test(test_density_span),
        cmocka_unit_test(test_restitution_extremes),
        cmocka_unit_test(test_packing_limits),
        cmocka_unit_test(test_hundred_species_scene),
        cmocka_unit_test(test_no_cooling_without_rotation),
        cmocka_unit_test(test_conserving_given_start_long_span),
        cmocka_unit_test(test_parameter_scan),
    };
    return cmocka_run_group_tests_name("hard cases", tests, NULL, NULL);
}
