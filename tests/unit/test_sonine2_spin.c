/* The projection at a given spin (core/sonine2_spin.h), checked two ways:
 * its spin moments against a Monte-Carlo average of the collision rule
 * itself (gm_dsmc_collide), and its limits: with psi_1 alone it is the
 * precession model of core/extended.h; the precession is its antisymmetric
 * part, kappa_k exactly; with a vanishing own spin it is the two-term
 * projection of core/sonine2.h. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <gsl/gsl_errno.h>
#include <math.h>
#include <string.h>

#include "core/cooling.h"
#include "core/dsmc.h"
#include "core/extended.h"
#include "core/rng.h"
#include "core/sonine2.h"
#include "core/sonine2_spin.h"
#include "core/transport.h"
#include "core_fixtures.h"
#include "mc_pair.h"

static void psis(const double v[3], double th, double p[6])
{
    double f = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / (2 * th) - 2.5;
    for (int a = 0; a < 3; a++) {
        p[a] = v[a];
        p[3 + a] = v[a] * f;
    }
}

/* 4 pi <Theta(u.e)(u.e) m(y) psi_b . Delta psi_c> for the five spin
 * moments m of sonine2_spin.c (tr, tr y^2, y.M.y, eps y M, eps y M y^2),
 * y = (sigma_k / 2) w / s_a the particle's own standardised spin. */
static void mc_moments(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                       const double *T_rot, long samples, double mo[20], double err[20])
{
    gm_dsmc_pair pair;
    gm_dsmc_pair_init(mix, k, i, &pair);
    gm_rng r;
    gm_rng_seed(&r, 11, 0);
    double thk = T_tr[k] / mix->mass[k], thi = T_tr[i] / mix->mass[i];
    double Ik = 0.25 * mix->inertia[k] * mix->mass[k] * mix->diameter[k] * mix->diameter[k];
    double Ii = 0.25 * mix->inertia[i] * mix->mass[i] * mix->diameter[i] * mix->diameter[i];
    double swk = sqrt(T_rot[k] / Ik), swi = sqrt(T_rot[i] / Ii);
    double sa = sqrt(T_rot[k] / (mix->inertia[k] * mix->mass[k]));
    double s1[20] = {0}, s2[20] = {0};
    for (long j = 0; j < samples; j++) {
        double v[3], c[3], w1[3], w2[3], e[3], y[3];
        double un = mc_pair_state(&r, thk, thi, swk, swi, v, c, w1, w2, e);
        for (int a = 0; a < 3; a++)
            y[a] = 0.5 * mix->diameter[k] * w1[a] / sa;
        double x[20] = {0};
        if (un > 0) {
            double v1[3];
            memcpy(v1, v, sizeof v1);
            gm_dsmc_collide(&pair, e, v1, w1, c, w2, 0);
            double p[6], q[6], y2 = y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
            psis(v, thk, p);
            psis(v1, thk, q);
            for (int bc = 0; bc < 4; bc++) {
                const double *u = p + 3 * (bc >> 1);
                double d[3];
                for (int m = 0; m < 3; m++)
                    d[m] = q[3 * (bc & 1) + m] - p[3 * (bc & 1) + m];
                double tr = u[0] * d[0] + u[1] * d[1] + u[2] * d[2];
                double yu = y[0] * u[0] + y[1] * u[1] + y[2] * u[2];
                double yd = y[0] * d[0] + y[1] * d[1] + y[2] * d[2];
                double ex = y[0] * (u[1] * d[2] - u[2] * d[1]) +
                            y[1] * (u[2] * d[0] - u[0] * d[2]) + y[2] * (u[0] * d[1] - u[1] * d[0]);
                double wgt = 4 * M_PI * un;
                x[5 * bc] = wgt * tr;
                x[5 * bc + 1] = wgt * tr * y2;
                x[5 * bc + 2] = wgt * yu * yd;
                x[5 * bc + 3] = wgt * ex;
                x[5 * bc + 4] = wgt * ex * y2;
            }
        }
        for (int a = 0; a < 20; a++) {
            s1[a] += x[a];
            s2[a] += x[a] * x[a];
        }
    }
    for (int a = 0; a < 20; a++) {
        mo[a] = s1[a] / (double)samples;
        err[a] = sqrt((s2[a] / (double)samples - mo[a] * mo[a]) / (double)samples);
    }
}

/* The moments the coefficients f0, f2, g0, h0, h2 stand for
 * (<y^2> = 3, <y^4> = 15, <y^6> = 105). */
static void moments_of(const double c[5], double mo[5])
{
    mo[0] = 3 * c[0] + 9 * c[1] + 3 * c[2];
    mo[1] = 9 * c[0] + 45 * c[1] + 15 * c[2];
    mo[2] = 3 * c[0] + 15 * c[1] + 15 * c[2];
    mo[3] = 2 * (3 * c[3] + 15 * c[4]);
    mo[4] = 2 * (15 * c[3] + 105 * c[4]);
}

/* Every spin moment of a rough inelastic pair of unequal masses, sizes and
 * temperatures (both orders) against the Monte-Carlo of the collision rule;
 * the precession part of psi_1 is kappa_k exactly. */
static void test_against_collision_rule(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(0.7, 0.3, 4.0, 0.005);
    const double T_tr[2] = {1.0, 1.3}, T_rot[2] = {0.8, 1.6};
    for (size_t k = 0; k < 2; k++) {
        size_t i = 1 - k, p = k * 2 + i;
        double cq[20], mmc[20], err[20];
        gm_sonine2_spin_pair(mix, k, i, T_tr, T_rot, cq);
        mc_moments(mix, k, i, T_tr, T_rot, 1000000L, mmc, err);
        double pre = mix->nu_coef[p] * 3.0 / (4.0 * sqrt(2.0 * M_PI));
        double worst = 0;
        for (int bc = 0; bc < 4; bc++) {
            double c[5], mo[5];
            for (int j = 0; j < 5; j++)
                c[j] = cq[5 * bc + j] / pre;
            moments_of(c, mo);
            for (int j = 0; j < 5; j++) {
                double z = (mo[j] - mmc[5 * bc + j]) / err[5 * bc + j];
                /* moments that vanish by symmetry are 0 to round-off in both */
                if (err[5 * bc + j] < 1e-12 * fabs(mmc[5 * bc]))
                    z = 0;
                worst = fmax(worst, fabs(z));
                print_message("k=%zu bc=%d moment %d: quadrature %.6g, Monte-Carlo %.6g +- %.2g "
                              "(%.1f sigma)\n",
                              k, bc, j, mo[j], mmc[5 * bc + j], err[5 * bc + j], z);
                assert_true(fabs(z) < 4.5);
            }
        }
        print_message("k=%zu worst %.1f sigma\n", k, worst);
        /* the antisymmetric part of psi_1: M_xy = theta kappa_k (2 s_a / sigma_k) y
         * per partner species (extended.h) */
        double th = T_tr[k] / mix->mass[k];
        double sa = sqrt(T_rot[k] / (mix->inertia[k] * mix->mass[k]));
        double kappa_i = M_PI / 3.0 * mix->diameter[k] / mix->mass[k] * mix->eta[p] * pre;
        double want = th * kappa_i * 2.0 * sa / mix->diameter[k];
        print_message("k=%zu precession %.12g, kappa %.12g\n", k, -cq[3], want);
        assert_rel(-cq[3], want, 1e-10);
        assert_true(fabs(cq[4]) < 1e-10 * want); /* linear in the spin */
        /* the drag on psi_1 does not depend on the spin */
        assert_true(fabs(cq[1]) < 1e-10 * fabs(cq[0]) && fabs(cq[2]) < 1e-10 * fabs(cq[0]));
    }
    gm_mixture_free(mix);
}

/* With psi_1 alone the projection at a given spin is the precession model
 * of extended.h, whose spin average is in closed form. */
static void test_first_term_is_precession(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(0.9, 0.5, 50.0, 0.0);
    const double T_tr[2] = {1.0, 300.0}, T_rot[2] = {0.9, 4000.0};
    double xi_rot[2];
    for (size_t k = 0; k < 2; k++) {
        double tau = gm_tau_v(mix, k, T_tr, T_rot);
        xi_rot[k] = 0.0;
        gm_precession pr;
        gm_precession_eval(mix, k, T_tr, T_rot, xi_rot[k], tau, &pr);
        gm_sonine2_spin sp;
        gm_sonine2_spin_eval(mix, k, T_tr, T_rot, pr.gamma, pr.gamma_w, 1, &sp);
        print_message("k=%zu ratio %.12f, precession model %.12f\n", k, sp.ratio_first, pr.ratio);
        assert_true(sp.usable);
        assert_rel(sp.ratio_first, pr.ratio, 1e-8);
        /* the stability test alone says what the full evaluation finds */
        gm_sonine2_spin two;
        gm_sonine2_spin_eval(mix, k, T_tr, T_rot, pr.gamma, pr.gamma_w, 2, &two);
        int stable = gm_sonine2_spin_stable(mix, k, T_tr, T_rot, pr.gamma, pr.gamma_w);
        print_message("k=%zu two-term projection usable %d, stable %d\n", k, two.usable, stable);
        assert_int_equal(stable, two.usable);
    }
    gm_mixture_free(mix);
}

/* A vanishing own spin: the renewals drop out and the answer is the
 * two-term projection of sonine2.h (times the precession ratio, -> 1). */
static void test_small_spin_limit(void **state)
{
    (void)state;
    gm_mixture *mix = fixture_two(0.8, 0.4, 4.0, 0.005);
    const double T_tr[2] = {1.0, 1.3}, T_rot[2] = {1e-10, 1e-10};
    for (size_t k = 0; k < 2; k++) {
        double tau = gm_tau_v(mix, k, T_tr, T_rot);
        gm_precession pr;
        gm_precession_eval(mix, k, T_tr, T_rot, 0.0, tau, &pr);
        gm_sonine2 s2;
        gm_sonine2_eval(mix, k, T_tr, T_rot, pr.gamma, &s2);
        gm_sonine2_spin sp;
        gm_sonine2_spin_eval(mix, k, T_tr, T_rot, pr.gamma, pr.gamma_w, 2, &sp);
        print_message("k=%zu ratio %.12f, sonine2 x precession %.12f\n", k, sp.ratio,
                      s2.factor * pr.ratio);
        assert_true(sp.usable);
        assert_true(gm_sonine2_spin_stable(mix, k, T_tr, T_rot, pr.gamma, pr.gamma_w));
        assert_rel(sp.ratio, s2.factor * pr.ratio, 1e-8);
    }
    gm_mixture_free(mix);
}

/* The heavy rough tracer at its HCS temperatures (T_tr / T_gas = 4.7e3,
 * T_rot / T_tr = 547): its spin is frozen (gamma_w / gamma = 0.0045) and
 * the projection at a given spin is unstable (docs/theory.md 2c). */
static void test_heavy_tracer_unstable(void **state)
{
    (void)state;
    gm_mixture *mix = gm_mixture_alloc(2);
    gm_mixture_set_species(mix, 0, 1.0, 1.0, 0.01, 0.4, NULL);
    gm_mixture_set_species(mix, 1, 100.0, 2.0, 0.0, 0.4, NULL);
    gm_mixture_set_restitution(mix, 0.9, 0.5, NULL);
    gm_mixture_prepare(mix, NULL);
    const double T_tr[2] = {1.0, 4676.6741684901335},
                 T_rot[2] = {0.8670773812621974, 2558496.5964028733};
    double tau = gm_tau_v(mix, 1, T_tr, T_rot), xi = 2.0 / 179.501356999163; /* 2 / tau0 */
    gm_precession pr;
    gm_precession_eval(mix, 1, T_tr, T_rot, xi, tau, &pr);
    print_message("gamma_w / gamma = %.3g\n", pr.gamma_w / pr.gamma);
    assert_true(pr.gamma_w < 0.01 * pr.gamma);
    assert_false(gm_sonine2_spin_stable(mix, 1, T_tr, T_rot, pr.gamma, pr.gamma_w));
    gm_sonine2_spin sp;
    gm_sonine2_spin_eval(mix, 1, T_tr, T_rot, pr.gamma, pr.gamma_w, 2, &sp);
    assert_false(sp.usable);
    gm_mixture_free(mix);
}

/* Where the own spin does not enter (beta = -1, q = 0) the projection does
 * not apply, and the scene keeps sonine2.h. */
static void test_does_not_apply(void **state)
{
    (void)state;
    const double T_rot[2] = {1.0, 1.0};
    gm_mixture *smooth = fixture_two(0.8, -1.0, 4.0, 0.005);
    assert_false(gm_sonine2_spin_applies(smooth, 0, T_rot));
    gm_mixture *rough = fixture_two(0.8, 0.3, 4.0, 0.005);
    assert_true(gm_sonine2_spin_applies(rough, 0, T_rot));
    gm_mixture *qzero = fixture_one(0.8, 0.3, 0.0);
    assert_false(gm_sonine2_spin_applies(qzero, 0, T_rot));
    gm_mixture_free(smooth);
    gm_mixture_free(rough);
    gm_mixture_free(qzero);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_against_collision_rule),
        cmocka_unit_test(test_first_term_is_precession),
        cmocka_unit_test(test_small_spin_limit),
        cmocka_unit_test(test_heavy_tracer_unstable),
        cmocka_unit_test(test_does_not_apply),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    size_t total = sizeof tests / sizeof tests[0];
    printf("%zu passed, %d failed\n", total - (size_t)failed, failed);
    return failed ? 1 : 0;
}
