/* Cooling rates, tau_v and the mixture's derived quantities against
 * identities and hand-derived limits. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "core/cooling.h"
#include "core/mixture.h"
#include "core/transport.h"
#include "core_fixtures.h"

/* nu prefactor 4 sqrt(2 pi)/3 */
static double nu_one(double n, double sigma, double g2, double T, double m)
{
    return 4.0 * sqrt(2.0 * M_PI) / 3.0 * n * sigma * sigma * g2 * sqrt(2.0 * T / m);
}

static void test_pair_inertia_limits(void **state)
{
    (void)state;
    assert_rel(gm_pair_inertia(0.4, 1, 0.4, 7), 0.4, 1e-15); /* equal q: q_ki = q */
    assert_true(gm_pair_inertia(0.0, 1, 0.4, 1) == 0.0);
    assert_true(gm_pair_inertia(0.4, 1, 0.0, 1) == 0.0);
    /* q_k q_i (m_k+m_i)/(q_k m_k + q_i m_i) at 0.2, 2, 0.6, 3 */
    assert_rel(gm_pair_inertia(0.2, 2, 0.6, 3), 0.2 * 0.6 * 5 / (0.4 + 1.8), 1e-15);
    /* extreme masses: no overflow, tends to the light partner's q */
    assert_rel(gm_pair_inertia(0.2, 1e300, 0.6, 1e-300), 0.6, 1e-12);
}

static void test_mixture_derived(void **state)
{
    (void)state;
    gm_mixture *m = gm_mixture_alloc(2);
    assert_int_equal(gm_mixture_set_species(m, 0, 1.0, 1.0, 0.1, 0.4, NULL), GM_OK);
    assert_int_equal(gm_mixture_set_species(m, 1, 3.0, 2.0, 0.05, 0.0, NULL), GM_OK);
    assert_int_equal(gm_mixture_set_restitution(m, 0.8, 0.2, NULL), GM_OK);
    assert_int_equal(gm_mixture_prepare(m, NULL), GM_OK);
    double phi = M_PI / 6 * (0.1 * 1 + 0.05 * 8);
    assert_rel(m->packing_fraction, phi, 1e-15);
    double s2 = 0.1 * 1 + 0.05 * 4;
    /* g2 between species 0 and 1: sigma_01 = 1.5 */
    double g2 = 1 / (1 - phi) + 1.0 * 2.0 * M_PI * s2 / (4 * 1.5 * (1 - phi) * (1 - phi));
    assert_rel(m->g2[1], g2, 1e-14);
    assert_rel(m->g2[2], g2, 1e-14);
    assert_rel(m->m_red[1], 0.75, 1e-15);
    assert_rel(m->alpha[1], 0.75 * 1.8, 1e-15);
    assert_true(m->q_red[1] == 0.0 && m->eta[1] == 0.0); /* q_1 = 0 */
    assert_rel(m->eta[0], 0.5 * 0.4 * 1.2 / 1.4, 1e-15);
    assert_int_equal(m->rotates[0], 1);
    assert_int_equal(m->rotates[1], 0); /* q = 0 carries no rotational energy */
    assert_int_equal((int)m->n_rotating, 1);
    gm_mixture_free(m);
}

static void test_mixture_rejects(void **state)
{
    (void)state;
    gm_mixture *m = gm_mixture_alloc(2);
    gm_error e;
    assert_int_equal(gm_mixture_set_species(m, 0, 0.0, 1, 1, 0.4, &e), GM_EINVAL);
    assert_string_equal(e.field, "mass");
    assert_int_equal(gm_mixture_set_species(m, 0, 1, -1, 1, 0.4, &e), GM_EINVAL);
    assert_string_equal(e.field, "diameter");
    assert_int_equal(gm_mixture_set_species(m, 0, 1, 1, -1e-300, 0.4, &e), GM_EINVAL);
    assert_int_equal(gm_mixture_set_species(m, 0, 1, 1, NAN, 0.4, &e), GM_EINVAL);
    assert_int_equal(gm_mixture_set_species(m, 0, 1, 1, 1, 0.7, &e), GM_EINVAL);
    assert_string_equal(e.field, "inertia");
    assert_int_equal(gm_mixture_set_species(m, 0, INFINITY, 1, 1, 0.4, &e), GM_EINVAL);
    assert_int_equal(gm_mixture_set_species(m, 5, 1, 1, 1, 0.4, &e), GM_EINVAL);
    assert_int_equal(gm_mixture_set_restitution(m, 1.0000001, 0, &e), GM_EINVAL);
    assert_int_equal(gm_mixture_set_restitution(m, 0.5, -1.0000001, &e), GM_EINVAL);
    assert_int_equal(gm_mixture_set_restitution(m, 0.0, 1.0, &e), GM_OK);
    assert_int_equal(gm_mixture_set_species(m, 0, 1, 1, 0, 0.4, &e), GM_OK);
    assert_int_equal(gm_mixture_set_species(m, 1, 1, 1, 0, 0.4, &e), GM_OK);
    assert_int_equal(gm_mixture_prepare(m, &e), GM_EINVAL); /* total density 0 */
    /* phi >= 1 with either g2 */
    assert_int_equal(gm_mixture_set_species(m, 0, 1, 1, 1.0000001 * 6 / M_PI, 0.4, &e), GM_OK);
    assert_int_equal(gm_mixture_prepare(m, &e), GM_EDOMAIN);
    gm_mixture_set_pair_correlation(m, GM_G2_DILUTE);
    assert_int_equal(gm_mixture_prepare(m, &e), GM_EDOMAIN);
    assert_int_equal(gm_mixture_set_species(m, 0, 1, 1, 0.9 * 6 / M_PI, 0.4, &e), GM_OK);
    assert_int_equal(gm_mixture_prepare(m, &e), GM_OK);
    assert_null(gm_mixture_alloc(0));
    gm_mixture_free(m);
    gm_mixture_free(NULL);
}

/* eps = beta = 1 and one common temperature: every xi_ki vanishes. */
static void test_elastic_rough_equilibrium(void **state)
{
    (void)state;
    gm_mixture *m = gm_mixture_alloc(3);
    const double mass[3] = {1, 7, 300};
    for (size_t k = 0; k < 3; k++)
        gm_mixture_set_species(m, k, mass[k], 1 + k, 0.01, 0.1 + 0.2 * (double)k, NULL);
    gm_mixture_set_restitution(m, 1.0, 1.0, NULL);
    assert_int_equal(gm_mixture_prepare(m, NULL), GM_OK);
    assert_true(gm_mixture_conserves_energy(m));
    double T[3] = {2.5, 2.5, 2.5};
    for (size_t k = 0; k < 3; k++)
        for (size_t i = 0; i < 3; i++) {
            double nu = gm_collision_frequency(m, k, i, T);
            assert_true(fabs(gm_cooling_rate_tr_pair(m, k, i, T, T)) < 1e-14 * nu);
            assert_true(fabs(gm_cooling_rate_rot_pair(m, k, i, T, T)) < 1e-14 * nu);
        }
    gm_mixture_free(m);
}

/* eps = 1, beta = -1 and one common T_tr: every xi_ki^tr vanishes, nothing rotates. */
static void test_elastic_smooth_equilibrium(void **state)
{
    (void)state;
    gm_mixture *m = gm_mixture_alloc(3);
    for (size_t k = 0; k < 3; k++)
        gm_mixture_set_species(m, k, 1 + 10.0 * (double)k, 1 + 0.5 * (double)k, 0.02, 0.4, NULL);
    gm_mixture_set_restitution(m, 1.0, -1.0, NULL);
    assert_int_equal(gm_mixture_prepare(m, NULL), GM_OK);
    assert_int_equal((int)m->n_rotating, 0);
    double T[3] = {0.7, 0.7, 0.7}, Tr[3] = {1e9, 5, 1e-9}; /* T_rot is never read */
    for (size_t k = 0; k < 3; k++)
        for (size_t i = 0; i < 3; i++) {
            double nu = gm_collision_frequency(m, k, i, T);
            assert_true(fabs(gm_cooling_rate_tr_pair(m, k, i, T, Tr)) < 1e-14 * nu);
            assert_true(gm_cooling_rate_rot_pair(m, k, i, T, Tr) == 0.0);
        }
    gm_mixture_free(m);
}

/* One component: rates against the hand-derived forms (fixture header). */
static void test_one_component_rates(void **state)
{
    (void)state;
    const double cases[][3] = {
        {0.9, 0.5, 0.4}, {0.5, -0.5, 0.4}, {1.0, 0.3, 0.2}, {0.0, 1.0, 2.0 / 3}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        double eps = cases[c][0], beta = cases[c][1], q = cases[c][2];
        gm_mixture *m = fixture_one(eps, beta, q);
        double T = 1.7, theta = 2.3, Tr = theta * T;
        double a = 0.5 * (1 + eps), b = q * (1 + beta) / (2 * (1 + q));
        double phi = M_PI / 6 * 0.01;
        double g2 = 1 / (1 - phi) + M_PI * 0.01 / (4 * (1 - phi) * (1 - phi));
        double nu = nu_one(0.01, 1.0, g2, T, 1.0);
        double xi_tr, xi_rot;
        gm_cooling_rates(m, &T, &Tr, &xi_tr, &xi_rot, NULL, NULL);
        assert_rel(xi_tr, nu * (2 * (a + b) - 2 * (a * a + b * b) - 2 * b * b * theta / q), 1e-13);
        assert_rel(xi_rot, nu * (2 * b / q - 2 * b * b / (q * theta) - 2 * b * b / (q * q)), 1e-13);
        /* tau_v^-1 = tau_ad^-1 - xi^tr/2 (eq. tauadxi) */
        assert_rel(gm_tau_v_inv_pair(m, 0, 0, &T, &Tr),
                   gm_tau_v_ad_inv_pair(m, 0, 0, &T) - 0.5 * xi_tr, 1e-12);
        gm_mixture_free(m);
    }
}

/* Smooth one component: xi = nu (1 - eps^2)/2 and 1/tau_v = nu (1+eps)^2/4. */
static void test_smooth_one_component(void **state)
{
    (void)state;
    gm_mixture *m = fixture_one(0.8, -1.0, 0.4);
    assert_int_equal(m->rotates[0], 0);
    double T = 3.0, Tr = NAN;
    double phi = M_PI / 6 * 0.01;
    double g2 = 1 / (1 - phi) + M_PI * 0.01 / (4 * (1 - phi) * (1 - phi));
    double nu = nu_one(0.01, 1.0, g2, T, 1.0);
    double xi_tr, xi_rot;
    gm_cooling_rates(m, &T, &Tr, &xi_tr, &xi_rot, NULL, NULL);
    assert_rel(xi_tr, nu * (1 - 0.64) / 2, 1e-14);
    assert_true(xi_rot == 0.0);
    assert_rel(1.0 / gm_tau_v(m, 0, &T, &Tr), nu * 1.8 * 1.8 / 4, 1e-14);
    assert_rel(gm_diffusion(m, 0, &T, &Tr), T * 4 / (nu * 1.8 * 1.8), 1e-14);
    gm_mixture_free(m);
}

/* tau_v per pair against the adiabatic part minus half the cooling rate, in
 * a mixture with every kind of term (eq. tauadxi = eq. tauvconst). */
static void test_tau_v_identity_mixture(void **state)
{
    (void)state;
    gm_mixture *m = fixture_fig1();
    double T[3] = {1.0, 13.0, 40.0}, Tr[3] = {2.0, 0.5, 60.0};
    for (size_t k = 0; k < 3; k++)
        for (size_t i = 0; i < 3; i++) {
            double lhs = gm_tau_v_inv_pair(m, k, i, T, Tr);
            double rhs =
                gm_tau_v_ad_inv_pair(m, k, i, T) - 0.5 * gm_cooling_rate_tr_pair(m, k, i, T, Tr);
            assert_rel(lhs, rhs, 1e-12);
        }
    gm_mixture_free(m);
}

/* The analytic Jacobian against central differences in ln T. */
static void test_jacobian_matches_differences(void **state)
{
    (void)state;
    gm_mixture *m = gm_mixture_alloc(3);
    gm_mixture_set_species(m, 0, 1.0, 1.0, 0.02, 0.4, NULL);
    gm_mixture_set_species(m, 1, 9.0, 2.0, 0.01, 0.25, NULL);
    gm_mixture_set_species(m, 2, 40.0, 3.0, 0.0, 0.6, NULL); /* tracer */
    gm_mixture_set_restitution(m, 0.7, 0.3, NULL);
    gm_mixture_set_pair_restitution(m, 0, 1, 0.9, -0.2, NULL);
    assert_int_equal(gm_mixture_prepare(m, NULL), GM_OK);
    size_t n = 3, w = 6;
    double T[3] = {1.0, 3.0, 11.0}, Tr[3] = {0.8, 5.0, 2.0};
    double xt[3], xr[3], jac[36];
    gm_cooling_jacobian(m, T, Tr, xt, xr, NULL, NULL, jac);
    for (size_t c = 0; c < w; c++) {
        double h = 1e-5;
        double Tp[3], Tm[3], Rp[3], Rm[3], xtp[3], xrp[3], xtm[3], xrm[3];
        for (size_t k = 0; k < n; k++) {
            Tp[k] = Tm[k] = T[k];
            Rp[k] = Rm[k] = Tr[k];
        }
        double *vp = c < n ? &Tp[c] : &Rp[c - n], *vm = c < n ? &Tm[c] : &Rm[c - n];
        *vp *= exp(h);
        *vm *= exp(-h);
        gm_cooling_rates(m, Tp, Rp, xtp, xrp, NULL, NULL);
        gm_cooling_rates(m, Tm, Rm, xtm, xrm, NULL, NULL);
        for (size_t r = 0; r < w; r++) {
            double fd = r < n ? (xtp[r] - xtm[r]) / (2 * h) : (xrp[r - n] - xrm[r - n]) / (2 * h);
            double an = jac[r * w + c];
            double scale = fabs(r < n ? xt[r] : xr[r - n]) + fabs(an) + 1e-3;
            if (fabs(fd - an) > 1e-7 * scale) {
                print_error("jac[%zu][%zu] = %.12g, differences %.12g\n", r, c, an, fd);
                fail();
            }
        }
    }
    /* the rates from the Jacobian call equal the plain ones */
    double xt2[3], xr2[3];
    gm_cooling_rates(m, T, Tr, xt2, xr2, NULL, NULL);
    for (size_t k = 0; k < n; k++) {
        assert_rel(xt[k], xt2[k], 1e-15);
        assert_rel(xr[k], xr2[k], 1e-15);
    }
    gm_mixture_free(m);
}

/* Per-pair restitution equals the uniform one when every pair has it. */
static void test_pair_restitution_uniform(void **state)
{
    (void)state;
    gm_mixture *a = fixture_fig1(), *b = fixture_fig1();
    for (size_t k = 0; k < 3; k++)
        for (size_t i = k; i < 3; i++)
            gm_mixture_set_pair_restitution(b, k, i, 0.5, 0.5, NULL);
    gm_mixture_prepare(b, NULL);
    double T[3] = {1, 2, 3}, Tr[3] = {3, 2, 1}, xa[3], ra[3], xb[3], rb[3];
    gm_cooling_rates(a, T, Tr, xa, ra, NULL, NULL);
    gm_cooling_rates(b, T, Tr, xb, rb, NULL, NULL);
    for (size_t k = 0; k < 3; k++) {
        assert_true(xa[k] == xb[k]);
        assert_true(ra[k] == rb[k]);
    }
    /* and a different pair value changes only the rates that involve it */
    gm_mixture_set_pair_restitution(b, 1, 2, 0.9, 0.2, NULL);
    gm_mixture_prepare(b, NULL);
    assert_true(b->eps[1 * 3 + 2] == 0.9 && b->eps[2 * 3 + 1] == 0.9);
    gm_cooling_rates(b, T, Tr, xb, rb, NULL, NULL);
    /* species 0 collides with 1 and 2 under the old values: the same bits */
    assert_true(xb[0] == xa[0] && rb[0] == ra[0]);
    /* species 1 and 2 cool at other rates, translational and rotational */
    for (size_t k = 1; k < 3; k++) {
        assert_true(xb[k] != xa[k]);
        assert_true(rb[k] != ra[k]);
    }
    /* pair by pair: only (1,2) and (2,1) changed */
    for (size_t k = 0; k < 3; k++)
        for (size_t i = 0; i < 3; i++) {
            int involved = (k == 1 && i == 2) || (k == 2 && i == 1);
            double ta = gm_cooling_rate_tr_pair(a, k, i, T, Tr);
            double tb = gm_cooling_rate_tr_pair(b, k, i, T, Tr);
            double qa = gm_cooling_rate_rot_pair(a, k, i, T, Tr);
            double qb = gm_cooling_rate_rot_pair(b, k, i, T, Tr);
            if (involved ? ta == tb || qa == qb : ta != tb || qa != qb)
                fail_msg("pair (%zu,%zu): tr %.17g then %.17g, rot %.17g then %.17g", k, i, ta, tb,
                         qa, qb);
        }
    gm_mixture_free(a);
    gm_mixture_free(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pair_inertia_limits),
        cmocka_unit_test(test_mixture_derived),
        cmocka_unit_test(test_mixture_rejects),
        cmocka_unit_test(test_elastic_rough_equilibrium),
        cmocka_unit_test(test_elastic_smooth_equilibrium),
        cmocka_unit_test(test_one_component_rates),
        cmocka_unit_test(test_smooth_one_component),
        cmocka_unit_test(test_tau_v_identity_mixture),
        cmocka_unit_test(test_jacobian_matches_differences),
        cmocka_unit_test(test_pair_restitution_uniform),
    };
    return cmocka_run_group_tests_name("cooling", tests, NULL, NULL);
}
