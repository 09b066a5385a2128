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
 *     them);
 *   - a bath given as components (gm_tracer_hcs_tagged, the kinetic
 *     iterate of docs/theory.md 6.12) against the same bath as separate
 *     Maxwellian species, one per component with its share of the density:
 *     the two are the same kinetic equation, solved by two sampling paths;
 *     and a tagged particle of a gas of positive density in that gas's own
 *     equilibrium is at its temperature. */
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

/* One bath species b (m = 1, sigma = 1, n = 0.02) as two components of
 * equal weight, correlated (the hot velocities with the hot spins), and the
 * same bath as two species b1, b2 of density 0.01 each, Maxwellian at the
 * components' temperatures: a tagged tracer t (m = 3, sigma = 1.3) has one
 * kinetic equation in both. */
static gm_mixture *bath_mixture(int split, gm_error *e)
{
    gm_mixture *mix = gm_mixture_alloc(split ? 3 : 2);
    assert_non_null(mix);
    size_t nb = split ? 2 : 1;
    for (size_t i = 0; i < nb; i++)
        assert_int_equal(gm_mixture_set_species(mix, i, 1, 1, 0.02 / (double)nb, 0.4, e), GM_OK);
    assert_int_equal(gm_mixture_set_species(mix, nb, 3, 1.3, 0, 0.4, e), GM_OK);
    assert_int_equal(gm_mixture_set_restitution(mix, 0.8, 0.3, e), GM_OK);
    assert_int_equal(gm_mixture_prepare(mix, e), GM_OK);
    return mix;
}

static void test_components_are_species(void **state)
{
    (void)state;
    gm_error e;
    const double tv[2] = {0.1, 1.9}, tw[2] = {0.1, 3.9}, xi = 0.05;
    gm_mixture *one = bath_mixture(0, &e), *two = bath_mixture(1, &e);
    /* components: species-major, 2 per species (the tracer's are not read) */
    double weight[4] = {0.5, 0.5, 1, 0}, theta_v[4] = {tv[0], tv[1], 1, 1};
    double theta_w[4] = {tw[0], tw[1], 1, 1};
    gm_tracer_bath_components comp = {2, weight, theta_v, theta_w};
    double T1[2] = {1.0, 1.0}, R1[2] = {2.0, 1.0};
    double T2[3] = {tv[0], tv[1], 1.0}, R2[3] = {tw[0], tw[1], 1.0};
    gm_tracer_hcs_options o = {16384, 3, 200, 10, 0, 40, 0};
    gm_tracer_hcs_result a, b;
    assert_int_equal(
        gm_tracer_hcs_tagged(one, 1, &comp, T1, R1, xi, NULL, 0, &o, &a, NULL, NULL, &e), GM_OK);
    o.seed = 4;
    assert_int_equal(gm_tracer_hcs(two, 2, T2, R2, xi, NULL, 0, &o, &b, NULL, NULL, &e), GM_OK);
    printf("components: T_tr %.5f +- %.5f, T_rot %.5f +- %.5f, D %.4f +- %.4f\n", a.T_tr,
           a.T_tr_err, a.T_rot, a.T_rot_err, a.D, a.D_err);
    printf("species:    T_tr %.5f +- %.5f, T_rot %.5f +- %.5f, D %.4f +- %.4f\n", b.T_tr,
           b.T_tr_err, b.T_rot, b.T_rot_err, b.D, b.D_err);
    assert_true(within(a.T_tr, a.T_tr_err, b.T_tr, b.T_tr_err, 4.0, 0.0));
    assert_true(within(a.T_rot, a.T_rot_err, b.T_rot, b.T_rot_err, 4.0, 0.0));
    assert_true(within(a.D, a.D_err, b.D, b.D_err, 4.0, 0.0));
    /* the same bath as one Maxwellian at the mean temperatures is another
     * state: the comparison above can tell them apart */
    gm_tracer_hcs_result c;
    assert_int_equal(
        gm_tracer_hcs_tagged(one, 1, NULL, T1, R1, xi, NULL, 0, &o, &c, NULL, NULL, &e), GM_OK);
    printf("Maxwellian: T_tr %.5f +- %.5f, T_rot %.5f +- %.5f\n", c.T_tr, c.T_tr_err, c.T_rot,
           c.T_rot_err);
    assert_false(within(c.T_rot, c.T_rot_err, b.T_rot, b.T_rot_err, 4.0, 0.0) &&
                 within(c.T_tr, c.T_tr_err, b.T_tr, b.T_tr_err, 4.0, 0.0));

    /* components that are not a distribution, too many, or no species */
    double bad_w[4] = {0.5, -0.5, 1, 0};
    gm_tracer_bath_components bad = {2, bad_w, theta_v, theta_w};
    assert_int_equal(
        gm_tracer_hcs_tagged(one, 1, &bad, T1, R1, xi, NULL, 0, &o, &c, NULL, NULL, &e), GM_EINVAL);
    bad = comp;
    bad.n = GM_TRACER_HCS_MAX_COMPONENTS + 1;
    assert_int_equal(
        gm_tracer_hcs_tagged(one, 1, &bad, T1, R1, xi, NULL, 0, &o, &c, NULL, NULL, &e), GM_EINVAL);
    assert_int_equal(
        gm_tracer_hcs_tagged(one, 2, &comp, T1, R1, xi, NULL, 0, &o, &c, NULL, NULL, &e),
        GM_EINVAL);
    gm_mixture_free(one);
    gm_mixture_free(two);
}

/* A tagged particle of the gas itself (density > 0) in the elastic rough
 * gas's equilibrium, started far from it, relaxes to its temperatures. */
static void test_tagged_particle_of_the_gas(void **state)
{
    (void)state;
    gm_error e;
    gm_mixture *mix = gm_mixture_alloc(1);
    assert_int_equal(gm_mixture_set_species(mix, 0, 1, 1, 0.02, 0.4, &e), GM_OK);
    /* elastic and perfectly rough: energy is conserved, equipartition */
    assert_int_equal(gm_mixture_set_restitution(mix, 1.0, 1.0, &e), GM_OK);
    assert_int_equal(gm_mixture_prepare(mix, &e), GM_OK);
    double T[1] = {3.0}, R[1] = {0.2}; /* the start; the bath is the components */
    double weight[1] = {1.0}, theta_v[1] = {1.0}, theta_w[1] = {1.0};
    gm_tracer_bath_components comp = {1, weight, theta_v, theta_w};
    gm_tracer_hcs_options o = {4096, 5, 200, 10, 0, 40, 0};
    gm_tracer_hcs_result r;
    assert_int_equal(
        gm_tracer_hcs_tagged(mix, 0, &comp, T, R, 0.0, NULL, 0, &o, &r, NULL, NULL, &e), GM_OK);
    printf("tagged gas particle: T_tr %.5f +- %.5f, T_rot %.5f +- %.5f\n", r.T_tr, r.T_tr_err,
           r.T_rot, r.T_rot_err);
    assert_true(within(r.T_tr, r.T_tr_err, 1.0, 0.0, 4.0, 0.0));
    assert_true(within(r.T_rot, r.T_rot_err, 1.0, 0.0, 4.0, 0.0));
    /* the plain tracer solve still refuses a species of positive density */
    assert_int_equal(gm_tracer_hcs(mix, 0, T, R, 0.0, NULL, 0, &o, &r, NULL, NULL, &e), GM_EINVAL);
    gm_mixture_free(mix);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_elastic_self_diffusion),
        cmocka_unit_test(test_hot_spinning_tracer_in_elastic_bath),
        cmocka_unit_test(test_heavy_tracer_in_its_own_hcs),
        cmocka_unit_test(test_refuses_and_repeats),
        cmocka_unit_test(test_components_are_species),
        cmocka_unit_test(test_tagged_particle_of_the_gas),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    size_t total = sizeof tests / sizeof tests[0];
    printf("%zu passed, %d failed\n", total - (size_t)failed, failed);
    return failed ? 1 : 0;
}
