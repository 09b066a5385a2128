/* The HCS solver against the closed-form one-component ratio, the paper's
 * Fig. 1 caption, exact identities, and the hard cases (near-smooth, near-elastic, heavy
 * rough tracers). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_eigen.h>

#include "core/cooling.h"
#include "core/hcs.h"
#include "core/mixture.h"
#include "core_fixtures.h"

static int solve(const gm_mixture *m, double *T_tr, double *T_rot, gm_hcs_result *res,
                 gm_error *err)
{
    gm_hcs_workspace *w = gm_hcs_alloc(m);
    assert_non_null(w);
    int s = gm_hcs_solve(w, 1.0, NULL, NULL, 0, T_tr, T_rot, res, err);
    gm_hcs_free(w);
    return s;
}

/* Every rate, recomputed from the public rate function, equals the reported
 * common rate to rtol of the rate's own term magnitude. */
static void assert_equal_rates(const gm_mixture *m, const double *T_tr, const double *T_rot,
                               double xi, double rtol)
{
    size_t n = m->n;
    double *xt = calloc(4 * n, sizeof *xt), *xr = xt + n, *mt = xr + n, *mr = mt + n;
    gm_cooling_rates(m, T_tr, T_rot, xt, xr, mt, mr);
    for (size_t k = 0; k < n; k++) {
        if (fabs(xt[k] - xi) > rtol * mt[k]) {
            print_error("species %zu: xi_tr %.17g vs xi %.17g (mag %.3g)\n", k, xt[k], xi, mt[k]);
            fail();
        }
        if (m->rotates[k] && fabs(xr[k] - xi) > rtol * mr[k]) {
            print_error("species %zu: xi_rot %.17g vs xi %.17g (mag %.3g)\n", k, xr[k], xi, mr[k]);
            fail();
        }
    }
    free(xt);
}

static void test_one_component_theta(void **state)
{
    (void)state;
    const double cases[][3] = {{0.9, 0.5, 0.4},  {0.5, -0.5, 0.4},   {1.0, 0.3, 0.4},
                               {0.7, 1.0, 0.4},  {0.0, 0.0, 0.4},    {0.9, 0.9, 2.0 / 3},
                               {0.9, 0.9, 1e-6}, {0.5, -0.999, 0.4}, {0.5, -1 + 1e-9, 0.4},
                               {1.0, 1.0, 0.4},  {0.0, 1.0, 0.1}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        double eps = cases[c][0], beta = cases[c][1], q = cases[c][2];
        gm_mixture *m = fixture_one(eps, beta, q);
        double T, Tr;
        gm_hcs_result res;
        gm_error e;
        assert_int_equal(solve(m, &T, &Tr, &res, &e), GM_OK);
        assert_true(T == 1.0);
        /* the solver's own error estimate (its last correction) must cover
         * the true error: q -> 0 is ill-conditioned (the translational rate
         * hardly depends on T_rot there) */
        assert_rel(Tr, one_component_theta(eps, beta, q), 1e-14 + 10 * res.step);
        if (q > 1e-3)
            assert_true(res.step < 1e-13);
        assert_equal_rates(m, &T, &Tr, res.cooling_rate, 1e-13);
        assert_true(res.residual < 1e-13);
        gm_mixture_free(m);
    }
}

/* Near beta = -1 the ratio grows like (1+beta)^-2 and xi -> 0 like (1+beta). */
static void test_near_smooth_scaling(void **state)
{
    (void)state;
    double xi_prev = 0, th_prev = 0;
    for (int p = 3; p <= 9; p += 3) {
        double beta = -1 + pow(10, -p);
        gm_mixture *m = fixture_one(0.8, beta, 0.4);
        double T, Tr;
        gm_hcs_result res;
        assert_int_equal(solve(m, &T, &Tr, &res, NULL), GM_OK);
        assert_rel(Tr, one_component_theta(0.8, beta, 0.4), 1e-13);
        if (p > 3) { /* asymptotically (1+beta)^-2 and (1+beta) */
            assert_rel(Tr / th_prev, 1e6, 3e-3);
            assert_rel(res.cooling_rate / xi_prev, 1e-3, 3e-3);
        }
        /* the reported rate is the well-conditioned one: its error estimate stays small */
        assert_true(res.cooling_rate_error < 1e-12);
        xi_prev = res.cooling_rate;
        th_prev = Tr;
        gm_mixture_free(m);
    }
}

/* The paper's Fig. 1 caption (6 significant digits).  Species 3, the
 * heaviest and slowest to relax, differs from the caption by 8e-6
 * relative (24.49380 vs 24.4936; 42.40457 vs 42.4045): consistent with a
 * caption taken from an ODE run not yet fully relaxed; the independent
 * high-precision reference (tests/ref) agrees with the values here. */
static void test_fig1_caption(void **state)
{
    (void)state;
    gm_mixture *m = fixture_fig1();
    double T[3], Tr[3];
    gm_hcs_result res;
    assert_int_equal(solve(m, T, Tr, &res, NULL), GM_OK);
    assert_rel(T[0], 1.0, 0);
    assert_rel(T[1], 16.6522, 5e-6);
    assert_rel(T[2], 24.4936, 1.2e-5);
    assert_rel(Tr[0], 1.39492, 5e-6);
    assert_rel(Tr[1], 24.3036, 5e-6);
    assert_rel(Tr[2], 42.4045, 5e-6);
    assert_equal_rates(m, T, Tr, res.cooling_rate, 1e-14);
    assert_false(res.used_continuation);
    gm_mixture_free(m);
}

static void test_smooth_has_no_rotation(void **state)
{
    (void)state;
    gm_mixture *m = fixture_two(0.6, -1.0, 20.0, 0.01);
    double T[2], Tr[2];
    gm_hcs_result res;
    assert_int_equal(solve(m, T, Tr, &res, NULL), GM_OK);
    assert_true(isnan(Tr[0]) && isnan(Tr[1]));
    assert_true(T[1] > 1.0);
    assert_equal_rates(m, T, Tr, res.cooling_rate, 1e-14);
    gm_mixture_free(m);
}

/* eps = 1, beta = +-1: equilibrium, xi = 0 exactly, all temperatures equal. */
static void test_no_cooling(void **state)
{
    (void)state;
    for (int sign = -1; sign <= 1; sign += 2) {
        gm_mixture *m = fixture_two(1.0, sign, 50.0, 0.02);
        double T[2], Tr[2];
        gm_hcs_result res;
        assert_int_equal(solve(m, T, Tr, &res, NULL), GM_OK);
        assert_true(res.cooling_rate == 0.0);
        assert_rel(T[1], 1.0, 1e-14);
        if (sign > 0) {
            assert_rel(Tr[0], 1.0, 1e-14);
            assert_rel(Tr[1], 1.0, 1e-14);
        } else {
            assert_true(isnan(Tr[0]));
        }
        gm_mixture_free(m);
    }
    /* eps = 1 with -1 < beta < 1 still cools */
    gm_mixture *m = fixture_two(1.0, 0.3, 50.0, 0.02);
    double T[2], Tr[2];
    gm_hcs_result res;
    assert_int_equal(solve(m, T, Tr, &res, NULL), GM_OK);
    assert_true(res.cooling_rate > 0);
    assert_equal_rates(m, T, Tr, res.cooling_rate, 1e-14);
    gm_mixture_free(m);
}

/* q = 0 for one species and 2/3 for another. */
static void test_inertia_extremes(void **state)
{
    (void)state;
    gm_mixture *m = gm_mixture_alloc(3);
    gm_mixture_set_species(m, 0, 1, 1, 0.01, 0.0, NULL);
    gm_mixture_set_species(m, 1, 2, 1.2, 0.01, 2.0 / 3, NULL);
    gm_mixture_set_species(m, 2, 3, 1.4, 0.01, 0.4, NULL);
    gm_mixture_set_restitution(m, 0.8, 0.4, NULL);
    gm_mixture_prepare(m, NULL);
    assert_int_equal(m->rotates[0], 0);
    double T[3], Tr[3];
    gm_hcs_result res;
    assert_int_equal(solve(m, T, Tr, &res, NULL), GM_OK);
    assert_true(isnan(Tr[0]));
    assert_true(Tr[1] > 0 && Tr[2] > 0);
    assert_equal_rates(m, T, Tr, res.cooling_rate, 1e-14);
    gm_mixture_free(m);
}

/* Heavy rough tracers: n = 0, mass up to 1e6 times the host's. */
static void test_heavy_tracer(void **state)
{
    (void)state;
    double prev = 1.0;
    for (int p = 2; p <= 12; p += 2) {
        double M = pow(10, p);
        gm_mixture *m = fixture_two(0.8, 0.5, M, 0.0);
        double T[2], Tr[2];
        gm_hcs_result res;
        gm_error e;
        assert_int_equal(solve(m, T, Tr, &res, &e), GM_OK);
        assert_true(T[1] > prev); /* grows steeply with mass */
        prev = T[1];
        assert_equal_rates(m, T, Tr, res.cooling_rate, 1e-12);
        gm_mixture_free(m);
    }
}

/* The host's HCS does not depend on a tracer: the tracer (n = 0) does not
 * act on the host, so host ratios equal the one-component ones. */
static void test_tracer_does_not_act(void **state)
{
    (void)state;
    gm_mixture *m = fixture_two(0.7, 0.2, 30.0, 0.0);
    double T[2], Tr[2];
    gm_hcs_result res;
    assert_int_equal(solve(m, T, Tr, &res, NULL), GM_OK);
    assert_rel(Tr[0], one_component_theta(0.7, 0.2, 0.4), 1e-13);
    gm_mixture_free(m);
}

/* A rotational temperature that exchanges energy with nobody: host species
 * whose only tangential partner is a tracer (per-pair beta) - no HCS. */
static void test_decoupled_rotation_is_an_error(void **state)
{
    (void)state;
    gm_mixture *m = fixture_two(0.8, 0.5, 2.0, 0.0);
    gm_mixture_set_pair_restitution(m, 0, 0, 0.8, -1.0, NULL);
    gm_mixture_prepare(m, NULL);
    assert_int_equal(m->rotates[0], 1);
    double T[2], Tr[2];
    gm_hcs_result res;
    gm_error e;
    gm_error_clear(&e);
    assert_int_equal(solve(m, T, Tr, &res, &e), GM_ENOHCS);
    assert_int_equal(e.species, 0);
    assert_string_equal(e.field, "T_rot");
    gm_mixture_free(m);
}

/* A start far from the solution (ratios of 1e250) still converges. */
static void test_far_start(void **state)
{
    (void)state;
    gm_mixture *m = fixture_fig1();
    double gT[3] = {1, 1e250, 1e-250}, gR[3] = {1e-200, 1e200, 1};
    double T[3], Tr[3], T0[3], Tr0[3];
    gm_hcs_result res, res0;
    gm_hcs_workspace *w = gm_hcs_alloc(m);
    assert_int_equal(gm_hcs_solve(w, 1.0, gT, gR, 0, T, Tr, &res, NULL), GM_OK);
    assert_int_equal(gm_hcs_solve(w, 1.0, NULL, NULL, 0, T0, Tr0, &res0, NULL), GM_OK);
    for (size_t k = 0; k < 3; k++) {
        assert_rel(T[k], T0[k], 1e-13);
        assert_rel(Tr[k], Tr0[k], 1e-13);
    }
    /* and the temperature scale only scales */
    assert_int_equal(gm_hcs_solve(w, 7.0, NULL, NULL, 0, T, Tr, &res, NULL), GM_OK);
    assert_rel(T[2], 7 * T0[2], 1e-13);
    assert_rel(res.cooling_rate, sqrt(7.0) * res0.cooling_rate, 1e-13);
    gm_hcs_free(w);
    gm_mixture_free(m);
}

/* The step-by-step API: init / iterate / test reaches the same state. */
static void test_iterate_api(void **state)
{
    (void)state;
    gm_mixture *m = fixture_fig1();
    gm_hcs_workspace *w = gm_hcs_alloc(m);
    assert_int_equal((int)gm_hcs_size(w), 2 + 3);
    assert_int_equal(gm_hcs_init(w, 1.0, NULL, NULL, NULL), GM_OK);
    int it = 0;
    while (gm_hcs_test(w) != GM_OK && it < 50) {
        assert_int_equal(gm_hcs_iterate(w, NULL), GM_OK);
        it++;
    }
    assert_int_equal(gm_hcs_test(w), GM_OK);
    assert_true(it >= 3 && it < 50);
    assert_int_equal(gm_hcs_init(w, -1.0, NULL, NULL, NULL), GM_EINVAL);
    gm_hcs_free(w);
    gm_hcs_free(NULL);
    gm_mixture_free(m);
}

/* F(x) of the ratio ODE, for the independent eigenvalue check. */
static void ratio_residual(const gm_mixture *m, const double *x, double *F)
{
    size_t n = m->n;
    double T[8] = {0}, Tr[8] = {0}, xt[8], xr[8];
    size_t j = 0;
    T[0] = 1.0;
    for (size_t k = 1; k < n; k++)
        T[k] = exp(x[j++]);
    for (size_t k = 0; k < n; k++)
        Tr[k] = m->rotates[k] ? exp(x[j++]) : 1.0;
    gm_cooling_rates(m, T, Tr, xt, xr, NULL, NULL);
    j = 0;
    for (size_t k = 1; k < n; k++)
        F[j++] = xt[k] - xt[0];
    for (size_t k = 0; k < n; k++)
        if (m->rotates[k])
            F[j++] = xr[k] - xt[0];
}

/* The slowest relaxation rate against the eigenvalues of a
 * central-difference Jacobian (GSL's nonsymmetric eigensolver). */
static void test_relaxation_rate(void **state)
{
    (void)state;
    gm_mixture *m = fixture_fig1();
    double T[3], Tr[3];
    gm_hcs_result res;
    assert_int_equal(solve(m, T, Tr, &res, NULL), GM_OK);
    size_t M = 5;
    double x[5] = {log(T[1]), log(T[2]), log(Tr[0]), log(Tr[1]), log(Tr[2])};
    gsl_matrix *J = gsl_matrix_alloc(M, M);
    for (size_t c = 0; c < M; c++) {
        double xp[5], xm[5], Fp[5], Fm[5], h = 1e-6;
        for (size_t j = 0; j < M; j++)
            xp[j] = xm[j] = x[j];
        xp[c] += h;
        xm[c] -= h;
        ratio_residual(m, xp, Fp);
        ratio_residual(m, xm, Fm);
        for (size_t r = 0; r < M; r++)
            gsl_matrix_set(J, r, c, (Fp[r] - Fm[r]) / (2 * h));
    }
    gsl_vector_complex *ev = gsl_vector_complex_alloc(M);
    gsl_eigen_nonsymm_workspace *ws = gsl_eigen_nonsymm_alloc(M);
    assert_int_equal(gsl_eigen_nonsymm(J, ev, ws), 0);
    double slowest = INFINITY;
    for (size_t j = 0; j < M; j++) {
        gsl_complex z = gsl_vector_complex_get(ev, j);
        assert_true(GSL_REAL(z) > 0); /* the HCS attracts */
        slowest = fmin(slowest, GSL_REAL(z));
    }
    assert_rel(res.relaxation_rate, slowest, 1e-6);
    gsl_eigen_nonsymm_free(ws);
    gsl_vector_complex_free(ev);
    gsl_matrix_free(J);
    gm_mixture_free(m);
}

/* 100 species spanning masses 1..1e4 and densities over 12 decades. */
static void test_hundred_species(void **state)
{
    (void)state;
    size_t n = 100;
    gm_mixture *m = gm_mixture_alloc(n);
    for (size_t k = 0; k < n; k++) {
        double mass = pow(10, 4.0 * (double)k / (double)(n - 1));
        double dens = 1e-5 * pow(10, -12.0 * (double)((k * 37) % n) / (double)(n - 1));
        gm_mixture_set_species(m, k, mass, cbrt(mass), dens, 0.1 + 0.5 * (double)(k % 7) / 6, NULL);
    }
    gm_mixture_set_restitution(m, 0.7, 0.4, NULL);
    assert_int_equal(gm_mixture_prepare(m, NULL), GM_OK);
    double *T = calloc(2 * n, sizeof *T), *Tr = T + n;
    gm_hcs_result res;
    gm_error e;
    assert_int_equal(solve(m, T, Tr, &res, &e), GM_OK);
    assert_equal_rates(m, T, Tr, res.cooling_rate, 1e-12);
    free(T);
    gm_mixture_free(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_one_component_theta),
        cmocka_unit_test(test_near_smooth_scaling),
        cmocka_unit_test(test_fig1_caption),
        cmocka_unit_test(test_smooth_has_no_rotation),
        cmocka_unit_test(test_no_cooling),
        cmocka_unit_test(test_inertia_extremes),
        cmocka_unit_test(test_heavy_tracer),
        cmocka_unit_test(test_tracer_does_not_act),
        cmocka_unit_test(test_decoupled_rotation_is_an_error),
        cmocka_unit_test(test_far_start),
        cmocka_unit_test(test_iterate_api),
        cmocka_unit_test(test_relaxation_rate),
        cmocka_unit_test(test_hundred_species),
    };
    return cmocka_run_group_tests_name("hcs", tests, NULL, NULL);
}
