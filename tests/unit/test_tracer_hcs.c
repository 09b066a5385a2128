/* A tracer's HCS from its own kinetic equation (core/tracer_hcs.h), checked
 * against what is known without it:
 *   - the elastic limit: a smooth tracer identical to its gas is at the
 *     gas's temperature, and its D is the converged self-diffusion of hard
 *     spheres, about 1.019 times the first Chapman-Enskog value (the
 *     paper's D; Chapman and Cowling), which no closure of the project
 *     reaches (the second approximation is 59/58 = 1.0172);
 *   - the simulation (core/dsmc.c, a different algorithm: pair majorants,
 *     a host population) of the heavy, fast-spinning tracer relaxing in an
 *     elastic bath, and of the same tracer in its own HCS after a long
 *     warm-up (docs/theory.md 6.11: 20000 particles x 4 replicas, seed 7,
 *     warm-up 12000 collisions per host particle);
 *   - its errors: bad input is refused, the answer is a function of the
 *     seed, and the batches' error bars are honest (two seeds agree within
 *     them). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/msd.h"
#include "core/scene.h"
#include "core/tracer_hcs.h"

/* |a - b| within k standard errors (combined) plus a relative slack. */
static int within(double a, double ea, double b, double eb, double k, double rel)
{
    return fabs(a - b) <= k * sqrt(ea * ea + eb * eb) + rel * fabs(b);
}

/* A gas (m = 1, sigma = 1, n, q = 0.4) and a tracer (m, sigma, q = 0.4). */
static gm_scene *gas_and_tracer(double eps, double beta, double m, double sigma, double n)
{
    gm_scene *s = gm_scene_alloc(2, 0);
    gm_error e;
    assert_non_null(s);
    assert_int_equal(gm_mixture_set_species(s->mix, 0, 1, 1, n, 0.4, &e), GM_OK);
    assert_int_equal(gm_mixture_set_species(s->mix, 1, m, sigma, 0, 0.4, &e), GM_OK);
    assert_int_equal(gm_mixture_set_restitution(s->mix, eps, beta, &e), GM_OK);
    s->want = 0;
    assert_int_equal(gm_scene_solve(s, &e), GM_OK);
    return s;
}

static void test_elastic_self_diffusion(void **state)
{
    (void)state;
    gm_scene *s = gas_and_tracer(1.0, -1.0, 1.0, 1.0, 0.01); /* smooth, elastic */
    /* the Maxwellian at the gas's temperature is the stationary state: no warm-up */
    gm_tracer_hcs_options o = {131072, 1, 1e-9, 1e-9, 0, 8 * s->tau_v[1], 0};
    gm_tracer_hcs_result r;
    gm_error e;
    assert_int_equal(
        gm_tracer_hcs(s->mix, 1, s->T_tr, s->T_rot, 0.0, NULL, 0, &o, &r, NULL, NULL, &e), GM_OK);
    printf("T_tr %.6f +- %.6f; D/D1 %.5f +- %.5f (converged hard spheres: about 1.019)\n", r.T_tr,
           r.T_tr_err, r.D / s->D[1], r.D_err / s->D[1]);
    assert_true(within(r.T_tr, r.T_tr_err, 1.0, 0.0, 3.0, 0.0));
    assert_true(isnan(r.T_rot)); /* a smooth tracer has no rotational unknown */
    assert_true(within(r.D / s->D[1], r.D_err / s->D[1], 1.019, 0.0, 3.0, 0.003));
    gm_scene_free(s);
}

/* docs/theory.md section 3: gas-gas eps = beta = 1, gas-tracer eps = 0.9,
 * beta = 0.5; the tracer starts Maxwellian at T_tr = 4677, T_rot/T_tr =
 * 547; the DSMC's MSD at t = 10, 50, 200 (granmix simulate, given start,
 * 40000 particles x 8 replicas, seed 21). */
static void test_hot_spinning_tracer_in_elastic_bath(void **state)
{
    (void)state;
    gm_mixture *mix = gm_mixture_alloc(2);
    gm_error e;
    assert_int_equal(gm_mixture_set_species(mix, 0, 1, 1, 0.01, 0.4, &e), GM_OK);
    assert_int_equal(gm_mixture_set_species(mix, 1, 100, 2, 0, 0.4, &e), GM_OK);
    assert_int_equal(gm_mixture_set_restitution(mix, 1, 1, &e), GM_OK);
    assert_int_equal(gm_mixture_set_pair_restitution(mix, 0, 1, 0.9, 0.5, &e), GM_OK);
    assert_int_equal(gm_mixture_prepare(mix, &e), GM_OK);
    double T_tr[2] = {1, 4677}, T_rot[2] = {1, 4677 * 547.0};
    const double t[3] = {10, 50, 200}, dsmc[3] = {12519.1, 143686.8, 598707.4},
                 dsmc_err[3] = {5.4, 175.6, 1325.9};
    double msd[3], msd_err[3];
    /* a warm-up of nothing: the Maxwellian start itself is observed */
    gm_tracer_hcs_options o = {65536, 3, 1e-12, 1e-12, 1, 10.0, 0};
    gm_tracer_hcs_result r;
    assert_int_equal(gm_tracer_hcs(mix, 1, T_tr, T_rot, 0.0, t, 3, &o, &r, msd, msd_err, &e),
                     GM_OK);
    for (int j = 0; j < 3; j++) {
        printf("t = %g: MSD %.5g +- %.2g, DSMC %.5g +- %.2g\n", t[j], msd[j], msd_err[j], dsmc[j],
               dsmc_err[j]);
        assert_true(within(msd[j], msd_err[j], dsmc[j], dsmc_err[j], 3.0, 0.0));
    }
    gm_mixture_free(mix);
}

/* The heavy tracer in its own HCS (cooling gas, eps = 0.9, beta = 0.5). */
static void test_heavy_tracer_in_its_own_hcs(void **state)
{
    (void)state;
    gm_scene *s = gas_and_tracer(0.9, 0.5, 100, 2, 0.01);
    double xi = s->cooling_rate, tau0 = 2.0 / xi;
    const double t[3] = {89.75, 359, 1795};
    const double dsmc[3] = {123704, 121055, 199010}, dsmc_err[3] = {407, 333, 999};
    double st[3], msd[3], msd_err[3];
    for (int j = 0; j < 3; j++)
        st[j] = gm_reduced_time_hcs(t[j], tau0);
    gm_tracer_hcs_options o = {
        2048, 5, 32 * s->relaxation_time, s->relaxation_time, 0, 8 * s->tau_v[1], 0};
    gm_tracer_hcs_result r;
    gm_error e;
    assert_int_equal(
        gm_tracer_hcs(s->mix, 1, s->T_tr, s->T_rot, xi, st, 3, &o, &r, msd, msd_err, &e), GM_OK);
    printf("T_tr %.5g +- %.2g (DSMC 3604), T_rot/T_tr %.5g (DSMC 416.4)\n", r.T_tr, r.T_tr_err,
           r.T_rot / r.T_tr);
    /* the DSMC's temperatures of the run above (its errors below 0.3 %);
     * the bath here is Maxwellian, the DSMC's gas is not quite (1.5 %) */
    assert_true(within(r.T_tr, r.T_tr_err, 3604.4, 0.0, 3.0, 0.02));
    assert_true(within(r.T_rot / r.T_tr, r.T_rot_err / r.T_tr, 416.36, 0.0, 3.0, 0.02));
    for (int j = 0; j < 3; j++) {
        printf("t = %g: MSD %.5g +- %.2g, DSMC %.5g +- %.2g\n", t[j], msd[j], msd_err[j], dsmc[j],
               dsmc_err[j]);
        assert_true(within(msd[j], msd_err[j], dsmc[j], dsmc_err[j], 3.0, 0.02));
    }
    gm_scene_free(s);
}

static void test_refuses_and_repeats(void **state)
{
    (void)state;
    gm_scene *s = gas_and_tracer(0.9, 0.5, 10, 2, 0.01);
    gm_tracer_hcs_options o = {
        160, 9, 5 * s->relaxation_time, s->relaxation_time, 0, 5 * s->tau_v[1], 0};
    gm_tracer_hcs_result r1, r2;
    gm_error e;
    double st[2] = {1.0, 10.0}, m1[2], m2[2], e1[2], e2[2];
    double xi = s->cooling_rate;
    /* the gas is not a tracer */
    assert_int_equal(gm_tracer_hcs(s->mix, 0, s->T_tr, s->T_rot, xi, st, 2, &o, &r1, m1, e1, &e),
                     GM_EINVAL);
    gm_tracer_hcs_options bad = o;
    bad.samples = 100; /* not a multiple of the batches */
    assert_int_equal(gm_tracer_hcs(s->mix, 1, s->T_tr, s->T_rot, xi, st, 2, &bad, &r1, m1, e1, &e),
                     GM_EINVAL);
    bad = o;
    bad.warmup = NAN;
    assert_int_equal(gm_tracer_hcs(s->mix, 1, s->T_tr, s->T_rot, xi, st, 2, &bad, &r1, m1, e1, &e),
                     GM_EINVAL);
    double desc[2] = {10.0, 1.0};
    assert_int_equal(gm_tracer_hcs(s->mix, 1, s->T_tr, s->T_rot, xi, desc, 2, &o, &r1, m1, e1, &e),
                     GM_EINVAL);
    assert_int_equal(gm_tracer_hcs(s->mix, 1, s->T_tr, s->T_rot, -1.0, st, 2, &o, &r1, m1, e1, &e),
                     GM_EINVAL);
    /* a deadline already past */
    bad = o;
    bad.deadline = 1e-9;
    bad.samples = 160 * 64;
    assert_int_equal(gm_tracer_hcs(s->mix, 1, s->T_tr, s->T_rot, xi, st, 2, &bad, &r1, m1, e1, &e),
                     GM_EBUDGET);
    /* the same seed: the same numbers; another seed: others, within the errors */
    assert_int_equal(gm_tracer_hcs(s->mix, 1, s->T_tr, s->T_rot, xi, st, 2, &o, &r1, m1, e1, &e),
                     GM_OK);
    assert_int_equal(gm_tracer_hcs(s->mix, 1, s->T_tr, s->T_rot, xi, st, 2, &o, &r2, m2, e2, &e),
                     GM_OK);
    assert_memory_equal(&r1, &r2, sizeof r1);
    assert_memory_equal(m1, m2, sizeof m1);
    o.seed = 10;
    assert_int_equal(gm_tracer_hcs(s->mix, 1, s->T_tr, s->T_rot, xi, st, 2, &o, &r2, m2, e2, &e),
                     GM_OK);
    assert_true(r1.T_tr != r2.T_tr);
    assert_true(within(r1.T_tr, r1.T_tr_err, r2.T_tr, r2.T_tr_err, 4.0, 0.0));
    assert_true(within(m1[1], e1[1], m2[1], e2[1], 4.0, 0.0));
    gm_scene_free(s);

    /* no bath: a tracer alone */
    gm_mixture *mix = gm_mixture_alloc(2);
    assert_int_equal(gm_mixture_set_species(mix, 0, 1, 1, 0.01, 0.4, &e), GM_OK);
    assert_int_equal(gm_mixture_set_species(mix, 1, 1, 1, 0, 0.4, &e), GM_OK);
    assert_int_equal(gm_mixture_prepare(mix, &e), GM_OK);
    mix->density[0] = 0.0; /* after prepare: a bath of no density */
    double T[2] = {1, 1};
    assert_int_equal(gm_tracer_hcs(mix, 1, T, T, 0.0, st, 2, &o, &r1, m1, e1, &e), GM_EINVAL);
    gm_mixture_free(mix);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_elastic_self_diffusion),
        cmocka_unit_test(test_hot_spinning_tracer_in_elastic_bath),
        cmocka_unit_test(test_heavy_tracer_in_its_own_hcs),
        cmocka_unit_test(test_refuses_and_repeats),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    size_t total = sizeof tests / sizeof tests[0];
    printf("%zu passed, %d failed\n", total - (size_t)failed, failed);
    return failed ? 1 : 0;
}
