/* A scene: chooses the path a request needs and fills its outputs. */
#include "scene.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cooling.h"
#include "cumulants.h"
#include "evolve.h"
#include "hcs.h"
#include "limits.h"
#include "msd.h"
#include "extended.h"
#include "sonine2.h"
#include "sonine2_spin.h"
#include "spin_tail.h"
#include "superstat.h"
#include "transport.h"

/* Room for "species \"<name>\"" with the longest name a caller passes. */
const char *gm_scene_species_label(const gm_scene *s, size_t k, char buf[GM_SCENE_LABEL_SIZE])
{
    if (s->names != NULL)
        snprintf(buf, GM_SCENE_LABEL_SIZE, "species \"%s\"", s->names + k * s->name_stride);
    else
        snprintf(buf, GM_SCENE_LABEL_SIZE, "species %zu", k + 1);
    return buf;
}

void gm_scene_warn(gm_scene *scene, const char *fmt, ...)
{
    if (scene->n_warnings >= GM_MAX_WARNINGS)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(scene->warnings[scene->n_warnings++], GM_WARNING_SIZE, fmt, ap);
    va_end(ap);
}

gm_scene *gm_scene_alloc(size_t n_species, size_t n_times)
{
    if (n_species == 0 || n_species > GM_MAX_SPECIES || n_times > GM_MAX_TIMES)
        return NULL;
    gm_scene *s = calloc(1, sizeof *s);
    if (s == NULL)
        return NULL;
    s->mix = gm_mixture_alloc(n_species);
    size_t n = n_species, nt = n_times;
    /* inputs (T_tr0, T_rot0, times) and t = 0 outputs in one block */
    s->T_tr0 = calloc(8 * n + nt + 1, sizeof(double));
    if (s->mix == NULL || s->T_tr0 == NULL) {
        gm_scene_free(s);
        return NULL;
    }
    s->T_rot0 = s->T_tr0 + n;
    s->T_tr = s->T_rot0 + n;
    s->T_rot = s->T_tr + n;
    s->cooling_rate_tr = s->T_rot + n;
    s->cooling_rate_rot = s->cooling_rate_tr + n;
    s->tau_v = s->cooling_rate_rot + n;
    s->D = s->tau_v + n;
    s->times = s->D + n;
    s->n_times = nt;
    s->T_tr0[0] = 1.0;
    s->start = GM_START_HCS;
    s->tolerance = GM_TOLERANCE_DEFAULT;
    s->integrator = GM_INTEGRATOR_RK8PD;
    s->method = "closed-form";
    s->cooling_rate = s->tau0 = s->relaxation_time = NAN;
    return s;
}

static void free_series(gm_scene *s)
{
    free(s->series_block);
    s->series_block = NULL;
    s->T_tr_series = s->T_rot_series = s->tau_v_series = s->D_series = NULL;
    s->msd = s->msd_total = NULL;
}

void gm_scene_free(gm_scene *s)
{
    if (s == NULL)
        return;
    free_series(s);
    free(s->a20);
    free(s->spin_tail);
    free(s->hcs_shift);
    free(s->tracer_error);
    free(s->kinetic_error);
    gm_mixture_free(s->mix);
    free(s->T_tr0);
    free(s);
}

/* Allocates the wanted series (all in one block). */
static int alloc_series(gm_scene *s, gm_error *err)
{
    free_series(s);
    size_t n = s->mix->n, nt = s->n_times, per = n * nt;
    if (nt == 0 || s->want == 0)
        return GM_OK;
    size_t count = 0;
    if (s->want & GM_WANT_TEMPERATURE_SERIES)
        count += 2 * per;
    if (s->want & GM_WANT_DIFFUSION_SERIES)
        count += 2 * per;
    if (s->want & GM_WANT_MSD)
        count += per + nt;
    double *block = malloc((count + 1) * sizeof *block);
    if (block == NULL)
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for %zu series values", count);
    double *p = block;
    if (s->want & GM_WANT_TEMPERATURE_SERIES) {
        s->T_tr_series = p;
        s->T_rot_series = p + per;
        p += 2 * per;
    }
    if (s->want & GM_WANT_DIFFUSION_SERIES) {
        s->tau_v_series = p;
        s->D_series = p + per;
        p += 2 * per;
    }
    if (s->want & GM_WANT_MSD) {
        s->msd = p;
        s->msd_total = p + per;
    }
    s->series_block = block;
    return GM_OK;
}

/* tau_v and D at t = 0 from the temperatures in s->T_tr / s->T_rot. */
static void transport_at_start(gm_scene *s)
{
    const gm_mixture *mix = s->mix;
    for (size_t k = 0; k < mix->n; k++) {
        s->tau_v[k] = gm_tau_v(mix, k, s->T_tr, s->T_rot);
        s->D[k] = s->T_tr[k] * s->tau_v[k] / mix->mass[k];
    }
}

/* The spin counts as frozen over the memory below this gamma_w / gamma
 * (the assumption of the projection at a given spin, sonine2_spin.h). */
#define GM_FROZEN_SPIN 0.1

/* The extended model's memory of species k at temperatures T_tr, T_rot (any
 * common scale), given the paper's tau_v and the rotational rate xi_rot
 * (extended.h, sonine2.h).  check_spin: also test the projection at a
 * given spin (sonine2_spin.h), for its warning only. */
typedef struct ext_memory {
    double ratio;      /* tau_v,ext / tau_v,paper */
    double par, perp;  /* the memory along and across the spin, in units of tau_v,ext */
    double f_par;      /* the share of the velocity along the spin (1/3: isotropic) */
    double s2_factor;  /* the second-Sonine factor */
    int s2_usable;     /* 0: its projection is not definite (factor 1 kept) */
    int spin_unstable; /* 1: the projection at a given spin is unstable here */
} ext_memory;

static void extended_species(const gm_mixture *mix, size_t k, const double *T_tr,
                             const double *T_rot, double xi_rot, double tau_v, double b,
                             int check_spin, const double (*ss_param)[5], int ss_family,
                             ext_memory *em)
{
    gm_precession pr;
    gm_precession_eval_oriented(mix, k, T_tr, T_rot, xi_rot, tau_v, b, &pr);
    if (ss_param != NULL && pr.kappa * pr.omega0 > 0) {
        /* the mixture of Maxwellians: the dephasing over its own joint
         * distribution (superstat.h); isotropic (b = 0) there */
        pr.p = gm_superstat_dephased(mix, k, ss_family, ss_param, pr.gamma + pr.gamma_w, pr.kappa);
        double tau_ext = (1.0 - 2.0 * pr.p / 3.0) / (pr.gamma + 2.0 * pr.gamma_w * pr.p / 3.0);
        pr.ratio = tau_ext * pr.gamma;
        pr.tau_par = 1.0 / (1.0 - 2.0 * pr.p / 3.0);
        pr.tau_perp = (1.0 - pr.p) * pr.tau_par;
    }
    /* beyond first Sonine: the speed dependence of the collision rate
     * (sonine2.h); a correction of its own order, so the two multiply */
    gm_sonine2 s2;
    gm_sonine2_eval(mix, k, T_tr, T_rot, 1.0 / tau_v, &s2);
    em->ratio = pr.ratio * s2.factor;
    em->par = pr.tau_par;
    em->perp = pr.tau_perp;
    em->f_par = pr.f_par;
    em->s2_factor = s2.factor;
    em->s2_usable = s2.usable;
    em->spin_unstable = 0;
    if (check_spin && pr.gamma_w < GM_FROZEN_SPIN * pr.gamma &&
        gm_sonine2_spin_applies(mix, k, T_rot)) {
        /* a spin that hardly changes over the memory: the projection at a
         * given spin, which holds the precession, the second Sonine term
         * and the spin trial functions together, must be stable.  Where it
         * is not, the Maxwellian reference itself fails (docs/theory.md
         * 2c); where it is, it still rests on that reference, and it
         * raised D where the simulations lie below: the answer keeps the
         * two corrections and only warns. */
        em->spin_unstable = !gm_sonine2_spin_stable(mix, k, T_tr, T_rot, pr.gamma, pr.gamma_w);
    }
}

/* The extended model's warnings for species k (at the start). */
static void extended_warnings(gm_scene *s, size_t k, const ext_memory *em)
{
    char label[GM_SCENE_LABEL_SIZE];
    if (!em->s2_usable)
        gm_scene_warn(s,
                      "the second-Sonine correction of %s is not usable here "
                      "(its projection is not definite); the first-Sonine memory is kept",
                      gm_scene_species_label(s, k, label));
    else if (fabs(em->s2_factor - 1.0) > 0.1)
        gm_scene_warn(s,
                      "accuracy degraded: the second-Sonine correction of %s is "
                      "%+.0f %% of its diffusion coefficient, beyond the range where the "
                      "terms it leaves out (third Sonine, spin trial functions) are small",
                      gm_scene_species_label(s, k, label), 100.0 * (em->s2_factor - 1.0));
    if (em->spin_unstable)
        gm_scene_warn(s,
                      "accuracy degraded: %s spins so fast that, at its larger "
                      "spins, its spin kicks heat it faster than its collisions relax it "
                      "(the projection at a given spin is unstable there): its velocity "
                      "and spin are correlated, which the Maxwellian closure leaves out "
                      "(its MSD can be far below the extended model's)",
                      gm_scene_species_label(s, k, label));
}

/* The superstat.h family of a mixture state (the log-normal's otherwise,
 * where the parameters are not read). */
static int superstat_family(gm_hcs_state state)
{
    return state == GM_HCS_COUPLED_MIXTURE ? GM_SUPERSTAT_COUPLED : GM_SUPERSTAT_LOGNORMAL;
}

/* The extended model in the HCS: the velocity memory with the precession
 * about the spin (extended.h); the closed-form MSD then uses its tau_v. */
static void extended_memory(gm_scene *s, double *tau_par, double *tau_perp, double *f_par)
{
    const gm_mixture *mix = s->mix;
    for (size_t k = 0; k < mix->n; k++) {
        ext_memory em;
        /* a rough tracer's velocity-spin orientation (orientation.h), where
         * the non-Maxwellian HCS has one; isotropic otherwise */
        double b = s->orientation != NULL && isfinite(s->orientation[k]) ? s->orientation[k] : 0.0;
        extended_species(mix, k, s->T_tr, s->T_rot, s->cooling_rate_rot[k], s->tau_v[k], b, 1,
                         gm_hcs_is_mixture(s->hcs_state) ? (const double(*)[5])s->superstat_param
                                                         : NULL,
                         superstat_family(s->hcs_state), &em);
        extended_warnings(s, k, &em);
        s->tau_v[k] *= em.ratio;
        s->D[k] = s->T_tr[k] * s->tau_v[k] / mix->mass[k];
        tau_par[k] = s->tau_v[k] * em.par;
        tau_perp[k] = s->tau_v[k] * em.perp;
        f_par[k] = em.f_par;
    }
}

/* Total MSD, eq. MSD: the number-density-weighted mean of the partial MSDs. */
static void msd_total(gm_scene *s)
{
    const gm_mixture *mix = s->mix;
    size_t nt = s->n_times;
    for (size_t j = 0; j < nt; j++) {
        double sum = 0;
        for (size_t k = 0; k < mix->n; k++)
            sum += mix->density[k] * s->msd[k * nt + j];
        s->msd_total[j] = sum / mix->total_density;
    }
}

/* Replaces non-finite series values (a quantity past the double range, such
 * as tau_v(t) = tau_v(0)(1 + t/tau0) at t = 1e300) by NAN, i.e. null, and
 * says so once per series. */
static void flag_overflow(gm_scene *s, double *series, size_t count, const char *name)
{
    if (series == NULL)
        return;
    size_t bad = 0;
    for (size_t p = 0; p < count; p++) {
        if (!isfinite(series[p]) && !isnan(series[p])) {
            series[p] = NAN;
            bad++;
        }
    }
    if (bad)
        gm_scene_warn(s, "%zu value(s) of %s exceed the double range and are null", bad, name);
}

/* The extended model's HCS: the temperatures and cooling rate with the
 * cumulants a20, a02, a11 of every species (cumulants.h), from the
 * paper's HCS in s->T_tr / s->T_rot; the cumulants go to s->a20..  Where
 * the cumulant theory has no solution (the non-linear theory's branch from
 * the Maxwellian ends before the full drive), or its ansatz is negative
 * for more than GM_CUMULANT_NEGATIVE_MAX of a species' particles (the
 * linear orientation theory of rough tracers: |a| > GM_CUMULANT_RANGE),
 * the paper's temperatures are kept, the cumulants are absent (NULL) and a
 * warning says why: a cumulant theory out of its range is no better than
 * the Maxwellian closure (docs/theory.md 6).  First, the exponent of every
 * species' spin tail (spin_tail.h, at the paper's HCS): where one is at
 * most GM_SPIN_TAIL_MIN the cumulant theory is past its a02 pole, and a
 * warning says so (the theory is still tried: on the calibration map its
 * solutions there are closer to the simulations than the paper's, in 27
 * of the 37 species where this happens). */
/* The scene takes a non-Maxwellian HCS as its state: block holds a20, a02,
 * a11 and (at 5 n) the orientation, n entries each, and becomes the scene's;
 * T_tr, T_rot (NULL: the scene's stay) are the state's temperatures. */
static void adopt_hcs_state(gm_scene *s, double *block, const double *T_tr, const double *T_rot)
{
    size_t n = s->mix->n;
    if (T_tr != NULL) {
        memcpy(s->T_tr, T_tr, n * sizeof *T_tr);
        memcpy(s->T_rot, T_rot, n * sizeof *T_rot);
    }
    s->a20 = block;
    s->a02 = block + n;
    s->a11 = block + 2 * n;
    s->orientation = block + 5 * n;
}

static int nonmaxwellian_hcs(gm_scene *s, double *xi, gm_error *err)
{
    char label[GM_SCENE_LABEL_SIZE];
    size_t n = s->mix->n;
    free(s->a20);
    s->a20 = s->a02 = s->a11 = NULL;
    s->hcs_state = GM_HCS_MAXWELLIAN;
    free(s->spin_tail);
    s->spin_tail = malloc(n * sizeof *s->spin_tail);
    double *block = malloc(6 * n * sizeof *block);
    if (block == NULL || s->spin_tail == NULL) {
        free(block);
        free(s->spin_tail);
        s->spin_tail = NULL;
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the cumulants");
    }
    int heavy_tail = -1; /* the species with the heaviest spin tail below the minimum */
    for (size_t k = 0; k < n; k++) {
        s->spin_tail[k] = gm_spin_tail_exponent(s->mix, k, s->T_tr, *xi);
        if (s->spin_tail[k] <= GM_SPIN_TAIL_MIN &&
            (heavy_tail < 0 || s->spin_tail[k] < s->spin_tail[heavy_tail]))
            heavy_tail = (int)k;
    }
    s->orientation = NULL;
    if (gm_mixture_conserves_energy(s->mix)) {
        /* equilibrium: Maxwellians at one temperature, exactly */
        for (size_t k = 0; k < n; k++) {
            block[k] = 0.0;
            block[n + k] = block[2 * n + k] = s->mix->rotates[k] ? 0.0 : NAN;
            block[5 * n + k] = NAN;
        }
        adopt_hcs_state(s, block, NULL, NULL);
        s->hcs_state = GM_HCS_EQUILIBRIUM;
        return GM_OK;
    }
    if (heavy_tail >= 0)
        gm_scene_warn(s,
                      "accuracy degraded: the spin distribution of %s has a power-law "
                      "tail, its moments finite only below the order %.4g (docs/theory.md 6.8): "
                      "its fourth moment, which the cumulant a02 stands for, is past the "
                      "cumulant theory's pole at order 4",
                      gm_scene_species_label(s, (size_t)heavy_tail, label),
                      s->spin_tail[heavy_tail]);
    double *T_tr = block + 3 * n, *T_rot = block + 4 * n;
    memcpy(T_tr, s->T_tr, n * sizeof *T_tr);
    memcpy(T_rot, s->T_rot, n * sizeof *T_rot);
    /* first the mixture of Maxwellians (superstat.h, docs/theory.md 6.9):
     * where it has a root it is the state; where not, the cumulant theory */
    {
        gm_superstat_result sr;
        gm_error why_ss;
        int ss = gm_superstat_hcs(s->mix, s->deadline, *xi, T_tr, T_rot, block, block + n,
                                  block + 2 * n, &sr, &why_ss);
        if (ss == GM_ENOMEM || ss == GM_EBUDGET) {
            free(block);
            if (err != NULL)
                *err = why_ss;
            return ss;
        }
        if (ss == GM_OK) {
            for (size_t k = 0; k < n; k++)
                block[5 * n + k] = NAN; /* no orientation in this state */
            adopt_hcs_state(s, block, T_tr, T_rot);
            s->hcs_state = sr.family == GM_SUPERSTAT_COUPLED ? GM_HCS_COUPLED_MIXTURE
                                                             : GM_HCS_LOGNORMAL_MIXTURE;
            memcpy(s->superstat_param, sr.param, sizeof s->superstat_param);
            *xi = sr.cooling_rate;
            return GM_OK;
        }
        memcpy(T_tr, s->T_tr, n * sizeof *T_tr);
        memcpy(T_rot, s->T_rot, n * sizeof *T_rot);
    }
    gm_cumulants_result cr;
    gm_error why;
    double *b = block + 5 * n;
    for (size_t k = 0; k < n; k++)
        b[k] = NAN; /* untouched where the solve fails */
    /* rough tracers: their orientation in the linear theory (6.6); every
     * other mixture, or where that is out of range: the non-linear theory
     * (6.7), the products of cumulants kept */
    int any_oriented = 0;
    for (size_t k = 0; k < n; k++)
        any_oriented |=
            s->mix->rotates[k] && s->mix->density[k] == 0.0 && s->mix->total_density > 0.0;
    int status = any_oriented ? gm_cumulants_hcs_oriented(s->mix, s->deadline, T_tr, T_rot, block,
                                                          block + n, block + 2 * n, b, &cr, &why)
                              : GM_ENOCONV;
    /* a rough tracer's orientation b (orientation.h) is a relative change of
     * a fourth moment like the cumulants: beyond the same range, or where it
     * takes them there, the theory without it is kept, and says so */
    int oriented = 0, worst = -1;
    for (size_t k = 0; k < n; k++)
        if (isfinite(b[k])) {
            oriented = 1;
            if (worst < 0 || fabs(b[k]) > fabs(b[worst]))
                worst = (int)k;
        }
    if (oriented && status != GM_ENOMEM && status != GM_EBUDGET &&
        (status != GM_OK || cr.largest > GM_CUMULANT_RANGE || fabs(b[worst]) > GM_CUMULANT_RANGE)) {
        if (status == GM_OK)
            gm_scene_warn(s,
                          "accuracy degraded: the velocity-spin orientation of %s is "
                          "b = %.2g in the linear theory (with the largest cumulant %.2g), beyond "
                          "the range |b|, |a| <= %.2g where it holds; the temperatures and the "
                          "memory leave the orientation out (b = 0)",
                          gm_scene_species_label(s, (size_t)worst, label), b[worst], cr.largest,
                          GM_CUMULANT_RANGE);
        else
            gm_scene_warn(s, "accuracy degraded: the velocity-spin orientation of the rough "
                             "tracers has no solution in the linear theory; the temperatures and "
                             "the memory leave it out (b = 0)");
        for (size_t k = 0; k < n; k++)
            b[k] = NAN;
        oriented = 0;
    }
    int nonlinear = !oriented && status != GM_ENOMEM && status != GM_EBUDGET;
    if (nonlinear) {
        memcpy(T_tr, s->T_tr, n * sizeof *T_tr);
        memcpy(T_rot, s->T_rot, n * sizeof *T_rot);
        status = gm_cumulants_hcs_nonlinear(s->mix, s->deadline, T_tr, T_rot, block, block + n,
                                            block + 2 * n, &cr, &why);
    }
    if (status == GM_ENOMEM || status == GM_EBUDGET) {
        free(block);
        if (err != NULL)
            *err = why;
        return status;
    }
    if (status != GM_OK) {
        free(block);
        if (nonlinear)
            gm_scene_warn(
                s,
                "accuracy degraded: the non-Maxwellian HCS of the extended model has no "
                "solution: the cumulant equations' branch from the Maxwellian was followed to "
                "only %.0f %% of the inelastic drive (some distribution is far from "
                "Gaussian; docs/theory.md 6.7); the temperatures are the paper's",
                100.0 * cr.lambda_reached);
        else
            gm_scene_warn(s, "accuracy degraded: the non-Maxwellian HCS of the extended model has "
                             "no solution near the Maxwellian one (the cumulant expansion does "
                             "not hold: some distribution is far from Gaussian); the "
                             "temperatures are the paper's");
        return GM_OK;
    }
    /* the ansatz must be a distribution where the particles are: its
     * negative part may hold at most GM_CUMULANT_NEGATIVE_MAX of them */
    for (size_t k = 0; nonlinear && k < n; k++) {
        double nu = gm_cumulants_negative_part(block[k], block[n + k], block[2 * n + k]);
        if (!(nu <= GM_CUMULANT_NEGATIVE_MAX)) {
            gm_scene_warn(s,
                          "accuracy degraded: the cumulant ansatz of %s (a20 = %.2g, "
                          "a02 = %.2g, a11 = %.2g) is negative for %.2g %% of its particles, "
                          "beyond the %.0f %% where it describes a distribution; the "
                          "temperatures are the paper's",
                          gm_scene_species_label(s, k, label), block[k], block[n + k],
                          block[2 * n + k], 100.0 * nu, 100.0 * GM_CUMULANT_NEGATIVE_MAX);
            free(block);
            return GM_OK;
        }
    }
    if (!nonlinear && cr.largest > GM_CUMULANT_RANGE) {
        free(block);
        gm_scene_warn(s,
                      "accuracy degraded: a cumulant of %s is %.2g in the linear "
                      "cumulant theory, beyond the range |a| <= %.2g where it holds; the "
                      "temperatures are the paper's",
                      gm_scene_species_label(s, (size_t)cr.largest_species, label), cr.largest,
                      GM_CUMULANT_RANGE);
        return GM_OK;
    }
    adopt_hcs_state(s, block, T_tr, T_rot);
    s->hcs_state = GM_HCS_CUMULANTS;
    *xi = cr.cooling_rate;
    return GM_OK;
}

/* The closed-form MSD rows of the HCS (eq. R2theo), species by species:
 * the reduced time s(t) is the species' common clock, so it is computed
 * once per time; each row is gm_msd_hcs bit for bit (gm_msd_hcs_row).  The
 * extended model's row is the share f_par of the row along the spin plus
 * the rest of the row across it (one third and two thirds when the spin's
 * orientation is isotropic).  GM_ENOMEM when the scratch rows cannot be
 * had. */
static int msd_rows_hcs(gm_scene *s, double tau0, const double *tau_par, const double *tau_perp,
                        const double *f_par)
{
    const gm_mixture *mix = s->mix;
    size_t n = mix->n, nt = s->n_times;
    double *red = malloc((tau_par != NULL ? 3 : 1) * (nt ? nt : 1) * sizeof *red);
    if (red == NULL)
        return GM_ENOMEM;
    for (size_t j = 0; j < nt; j++)
        red[j] = gm_reduced_time_hcs(s->times[j], tau0);
    for (size_t k = 0; k < n; k++) {
        double *row = s->msd + k * nt;
        if (tau_par == NULL || tau_par[k] == tau_perp[k]) {
            gm_msd_hcs_row(red, nt, s->D[k], s->tau_v[k], row);
            continue;
        }
        double T_m = s->T_tr[k] / mix->mass[k];
        double *par = red + nt, *perp = red + 2 * nt;
        gm_msd_hcs_row(red, nt, T_m * tau_par[k], tau_par[k], par);
        gm_msd_hcs_row(red, nt, T_m * tau_perp[k], tau_perp[k], perp);
        if (f_par[k] == 1.0 / 3.0) /* isotropic orientation: as before, bit for bit */
            for (size_t j = 0; j < nt; j++)
                row[j] = par[j] / 3.0 + 2.0 * perp[j] / 3.0;
        else
            for (size_t j = 0; j < nt; j++)
                row[j] = f_par[k] * par[j] + (1.0 - f_par[k]) * perp[j];
    }
    free(red);
    return GM_OK;
}

/* How far the extended HCS moves from the paper's (scene.h hcs_shift): the
 * largest change of the logarithms the temperature answers are judged on.
 * Writes s->hcs_shift (n entries). */
static void hcs_shift(gm_scene *s, const double *T_tr_p, const double *T_rot_p, double xi_paper,
                      double xi)
{
    const gm_mixture *mix = s->mix;
    double d_xi = xi_paper > 0 && xi > 0 ? fabs(log(xi / xi_paper)) : 0.0;
    for (size_t k = 0; k < mix->n; k++) {
        double d = d_xi;
        double d_ratio = fabs(log(s->T_tr[k] / s->T_tr[0]) - log(T_tr_p[k] / T_tr_p[0]));
        d = d_ratio > d ? d_ratio : d;
        if (mix->rotates[k]) {
            double d_rot = fabs(log(s->T_rot[k] / s->T_tr[k]) - log(T_rot_p[k] / T_tr_p[k]));
            d = d_rot > d ? d_rot : d;
        }
        /* a temperature at 0 or overflowing: "moved very far", still a number */
        s->hcs_shift[k] = isfinite(d) ? d : 1e3;
    }
}

void gm_scene_hcs_series(gm_scene *s)
{
    const gm_mixture *mix = s->mix;
    size_t n = mix->n, nt = s->n_times;
    for (size_t j = 0; j < nt && (s->T_tr_series || s->tau_v_series); j++) {
        double h = gm_haff_factor(s->times[j], s->tau0);
        for (size_t k = 0; k < n; k++) {
            size_t p = k * nt + j;
            if (s->T_tr_series) {
                s->T_tr_series[p] = s->T_tr[k] * h * h;
                s->T_rot_series[p] = mix->rotates[k] ? s->T_rot[k] * h * h : NAN;
            }
            if (s->tau_v_series) {
                s->tau_v_series[p] = s->tau_v[k] / h;
                s->D_series[p] = s->D[k] * h;
            }
        }
    }
}

/* The HCS path: Haff's law and the closed-form MSD; no ODE. */
/* A requested kinetic iterate not applied: why. */
static void kinetic_iterate_declined(gm_scene *s)
{
    char label[GM_SCENE_LABEL_SIZE];
    const char *mode = s->kinetic_iterate == GM_KINETIC_ALWAYS ? "always" : "finite_tails";
    int tail = gm_scene_heavy_spin_tail(s);
    if (!gm_hcs_is_mixture(s->hcs_state))
        gm_scene_warn(s,
                      "\"kinetic_iterate\": \"%s\" is not applied here: the HCS is not a "
                      "mixture of Maxwellians (meta.hcs.closure %s), whose components the "
                      "iterate draws its partners from",
                      mode,
                      s->hcs_state == GM_HCS_CUMULANTS     ? "cumulants"
                      : s->hcs_state == GM_HCS_EQUILIBRIUM ? "maxwellian: equilibrium"
                                                           : "maxwellian");
    else if (tail >= 0)
        gm_scene_warn(s,
                      "\"kinetic_iterate\": \"finite_tails\" is not applied here: the spin "
                      "tail of %s is past the closure's pole (its fourth moment diverges), "
                      "where the iterate did worse than the closure on the calibration "
                      "simulations, and no species is light among heavies (docs/theory.md "
                      "6.12-6.13; \"always\" applies it anyway)",
                      gm_scene_species_label(s, (size_t)tail, label));
}

static int solve_hcs(gm_scene *s, gm_error *err)
{
    const gm_mixture *mix = s->mix;
    size_t n = mix->n;
    gm_hcs_workspace *w = gm_hcs_alloc(mix);
    if (w == NULL)
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the HCS solver");
    gm_hcs_result res;
    gm_hcs_set_accuracy(w, s->tolerance);
    int status = gm_hcs_solve(w, s->T_tr0[0], s->hcs_guess_T_tr, s->hcs_guess_T_rot, s->deadline,
                              s->T_tr, s->T_rot, &res, err);
    gm_hcs_free(w);
    if (status != GM_OK)
        return status;

    double xi = res.cooling_rate;
    /* the extended model with tracers: the hosts by themselves, then each
     * tracer from its own kinetic equation (scene_tracers.h) */
    int any_tracer = 0;
    for (size_t k = 0; k < n; k++)
        any_tracer |= gm_scene_is_kinetic_tracer(s, k);
    if (s->model == GM_MODEL_EXTENDED && any_tracer) {
        double relax = res.relaxation_rate > 0 ? 1.0 / res.relaxation_rate : NAN;
        status = gm_scene_hcs_with_tracers(s, xi, relax, err);
        if (status != GM_ENOCONV)
            return status;
    }
    free(s->hcs_shift);
    s->hcs_shift = NULL;
    if (s->model == GM_MODEL_EXTENDED) {
        s->hcs_shift = malloc(n * sizeof *s->hcs_shift);
        /* the paper's HCS, kept to measure how far the extended one moves */
        double *paper = malloc(2 * n * sizeof *paper);
        if (s->hcs_shift == NULL || paper == NULL) {
            free(paper);
            return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the HCS solver");
        }
        double *T_tr_p = paper, *T_rot_p = paper + n;
        memcpy(T_tr_p, s->T_tr, n * sizeof *T_tr_p);
        memcpy(T_rot_p, s->T_rot, n * sizeof *T_rot_p);
        double xi_paper = xi;
        status = nonmaxwellian_hcs(s, &xi, err);
        /* the temperatures from one kinetic iterate on the closure's state
         * where the request's rule picks a species (scene_kinetic.h) */
        if (status == GM_OK && gm_scene_needs_kinetic_iterate(s))
            status = gm_scene_kinetic_iterate(
                s, xi, res.relaxation_rate > 0 ? 1.0 / res.relaxation_rate : NAN, err);
        else if (status == GM_OK && s->kinetic_iterate >= GM_KINETIC_FINITE_TAILS)
            kinetic_iterate_declined(s);
        else if (status == GM_OK && gm_hcs_is_mixture(s->hcs_state) &&
                 gm_scene_heavy_spin_tail(s) >= 0)
            gm_scene_warn(s, "the temperatures are the closure's; \"kinetic_iterate\": \"always\" "
                             "would take them from one kinetic iterate instead (docs/theory.md "
                             "6.12: on most mixtures of the calibration map with a spin tail "
                             "past the pole and no light species among heavies, it was worse "
                             "than the closure)");
        if (status == GM_OK) /* the served HCS's move from the paper's */
            hcs_shift(s, T_tr_p, T_rot_p, xi_paper, xi);
        free(paper);
        if (status != GM_OK)
            return status;
    }
    s->cooling_rate = xi;
    s->tau0 = xi > 0 ? 2.0 / xi : INFINITY;
    for (size_t k = 0; k < n; k++) {
        s->cooling_rate_tr[k] = xi;
        s->cooling_rate_rot[k] = mix->rotates[k] ? xi : NAN;
    }
    transport_at_start(s);
    /* the HCS as a mixture of Maxwellians: the drag of the same reference
     * state (superstat.h), the cooling term at its own rate */
    for (size_t k = 0; gm_hcs_is_mixture(s->hcs_state) && k < n; k++) {
        s->tau_v[k] =
            1.0 / (gm_superstat_drag(mix, k, superstat_family(s->hcs_state), s->superstat_param) -
                   0.5 * xi);
        s->D[k] = s->T_tr[k] * s->tau_v[k] / mix->mass[k];
    }
    /* the extended model's memory: the share f_par along the spin, the rest
     * across it (tau_par, tau_perp; extended.h) */
    double *tau_par = NULL, *tau_perp = NULL, *f_par = NULL;
    if (s->model == GM_MODEL_EXTENDED) {
        tau_par = malloc(3 * n * sizeof *tau_par);
        if (tau_par == NULL)
            return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the extended model");
        tau_perp = tau_par + n;
        f_par = tau_par + 2 * n;
        extended_memory(s, tau_par, tau_perp, f_par);
    }
    s->hcs_iterations = res.iterations;
    s->hcs_residual = res.residual;
    s->relaxation_time = res.relaxation_rate > 0 ? 1.0 / res.relaxation_rate : NAN;
    s->method = "closed-form";

    /* Error budget: the temperatures carry the larger of the solver's last
     * correction and the condition bound of the solution (hcs.h), plus
     * rounding; tau_v and D depend on them with sensitivity <= 1; the
     * series and the MSD on D, tau_v and tau0, whose relative
     * sensitivities are <= 1 each. */
    double e_T = fmax(res.step, res.T_error) + 8 * DBL_EPSILON * (double)n;
    double e_xi = res.cooling_rate_error;
    s->error_estimate = 4 * e_T + (s->want & GM_WANT_MSD ? 2 * e_xi : e_xi) + 16 * DBL_EPSILON;
    if (!(s->error_estimate <= s->tolerance))
        gm_scene_warn(s,
                      "accuracy degraded: the HCS is ill-conditioned here (a small change of "
                      "the inputs moves it far); temperatures are known to about %.1e and the "
                      "cooling rate to about %.1e relative, above the tolerance %.1e",
                      e_T, e_xi, s->tolerance);
    /* the kinetic iterate's statistical error, after that numerical check */
    if (s->kinetic_error != NULL)
        gm_scene_kinetic_report(s);

    /* A perturbation of the ratios decays at a rate lambda(t) proportional
     * to sqrt(T), i.e. like (1 + t/tau0)^(-lambda tau0): a power law.  With
     * lambda tau0 < 1/2, reducing it 1000-fold takes more than 1e6 tau0. */
    double tau0 = s->tau0;
    double exponent = res.relaxation_rate * tau0;
    if (isfinite(tau0) && res.relaxation_rate > 0 && exponent < 0.5) {
        double decades = 3.0 / exponent; /* log10 of the time for a 1000-fold approach */
        if (decades < 300)
            gm_scene_warn(s,
                          "the HCS is reached slowly: deviations of the temperature ratios "
                          "decay like (1 + t/tau0)^-%.3g, so from other initial temperatures "
                          "a 1000-fold approach takes t = %.3g tau0",
                          exponent, pow(10.0, decades));
        else
            gm_scene_warn(s,
                          "the HCS is practically unreachable: deviations of the temperature "
                          "ratios decay like (1 + t/tau0)^-%.3g, so a 1000-fold approach "
                          "takes t = 1e%.0f tau0",
                          exponent, decades);
    }

    gm_scene_hcs_series(s);
    int status_msd = s->msd ? msd_rows_hcs(s, tau0, tau_par, tau_perp, f_par) : GM_OK;
    free(tau_par);
    if (status_msd != GM_OK)
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the MSD series");
    return GM_OK;
}

/* 1 when the given start is equilibrium: a mixture that conserves energy
 * and one temperature for every T^tr and every T^rot that exists. */
static int stationary_start(const gm_scene *s)
{
    const gm_mixture *mix = s->mix;
    if (!gm_mixture_conserves_energy(mix))
        return 0;
    double T = s->T_tr0[0];
    for (size_t k = 0; k < mix->n; k++)
        if (s->T_tr0[k] != T || (mix->rotates[k] && s->T_rot0[k] != T))
            return 0;
    return 1;
}

/* Series of a stationary state: constant temperatures, tau_v and D, and
 * the no-cooling MSD 6 D t - 6 D tau_v (1 - e^-t/tau_v) (eq. R2theo with
 * tau0 = infinity). */
static void fill_stationary_series(gm_scene *s)
{
    const gm_mixture *mix = s->mix;
    size_t n = mix->n, nt = s->n_times;
    for (size_t j = 0; j < nt; j++) {
        for (size_t k = 0; k < n; k++) {
            size_t p = k * nt + j;
            if (s->T_tr_series) {
                s->T_tr_series[p] = s->T_tr[k];
                s->T_rot_series[p] = mix->rotates[k] ? s->T_rot[k] : NAN;
            }
            if (s->tau_v_series) {
                s->tau_v_series[p] = s->tau_v[k];
                s->D_series[p] = s->D[k];
            }
            if (s->msd)
                s->msd[p] = gm_msd_hcs(s->times[j], s->D[k], s->tau_v[k], INFINITY);
        }
    }
}

/* The extended memory along the temperature ODEs (gm_evolve_options.memory):
 * the factor at the instantaneous temperatures, for the whole memory or for
 * its part along (par) or across (perp) the spin. */
enum { MEMORY_TOTAL, MEMORY_PAR, MEMORY_PERP };
typedef struct memory_ctx {
    const gm_mixture *mix;
    int part;
} memory_ctx;

static double extended_factor(void *ctx, size_t k, const double *T_tr, const double *T_rot,
                              const double *xi_rot, const double *tau_v)
{
    const memory_ctx *c = ctx;
    ext_memory em;
    extended_species(c->mix, k, T_tr, T_rot, c->mix->rotates[k] ? xi_rot[k] : NAN, tau_v[k], 0.0, 0,
                     NULL, 0, &em);
    return em.ratio * (c->part == MEMORY_PAR ? em.par : c->part == MEMORY_PERP ? em.perp : 1.0);
}

/* The extended model from a given start: gm_evolve with the memory factor
 * at every instant; when some species precesses, once for the memory along
 * the spin and once across it, combined with weights 1/3 and 2/3 as in the
 * HCS (which it reproduces when started there). */
static int evolve_extended(gm_scene *s, const gm_evolve_options *base, int split, gm_error *err)
{
    const gm_mixture *mix = s->mix;
    size_t per = mix->n * s->n_times;
    memory_ctx c = {.mix = mix, .part = split ? MEMORY_PAR : MEMORY_TOTAL};
    gm_evolve_options opts = *base;
    opts.memory = extended_factor;
    opts.memory_ctx = &c;
    gm_evolve_output out = {.T_tr = s->T_tr_series,
                            .T_rot = s->T_rot_series,
                            .tau_v = s->tau_v_series,
                            .D = s->D_series,
                            .msd = s->msd};
    int status = gm_evolve(mix, s->T_tr0, s->T_rot0, s->times, s->n_times, &opts, &out, err);
    if (status != GM_OK || !split) {
        s->ode_steps = out.steps;
        s->error_estimate = out.error_estimate;
        return status;
    }
    /* the part across the spin: tau_v, D and MSD; the temperatures are the same */
    double *other = malloc((3 * per + 1) * sizeof *other);
    if (other == NULL)
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the extended model");
    gm_evolve_output out2 = {.tau_v = s->tau_v_series ? other : NULL,
                             .D = s->D_series ? other + per : NULL,
                             .msd = s->msd ? other + 2 * per : NULL};
    c.part = MEMORY_PERP;
    status = gm_evolve(mix, s->T_tr0, s->T_rot0, s->times, s->n_times, &opts, &out2, err);
    if (status == GM_OK) {
        double *mine[3] = {s->tau_v_series, s->D_series, s->msd};
        for (int q = 0; q < 3; q++)
            if (mine[q] != NULL)
                for (size_t j = 0; j < per; j++)
                    mine[q][j] = (mine[q][j] + 2.0 * other[q * per + j]) / 3.0;
        s->ode_steps = out.steps + out2.steps;
        s->error_estimate = fmax(out.error_estimate, out2.error_estimate);
    }
    free(other);
    return status;
}

/* The general path: the ODEs from the given temperatures. */
static int solve_given(gm_scene *s, gm_error *err)
{
    const gm_mixture *mix = s->mix;
    size_t n = mix->n;
    for (size_t k = 0; k < n; k++) {
        if (!(isfinite(s->T_tr0[k]) && s->T_tr0[k] > 0))
            return gm_fail(err, GM_EINVAL, (int)k, "T_tr",
                           "species %zu needs an initial T_tr > 0 with start \"given\"", k + 1);
        if (mix->rotates[k] && !(isfinite(s->T_rot0[k]) && s->T_rot0[k] > 0))
            return gm_fail(err, GM_EINVAL, (int)k, "T_rot",
                           "species %zu rotates and needs an initial T_rot > 0 with start "
                           "\"given\"",
                           k + 1);
        s->T_tr[k] = s->T_tr0[k];
        s->T_rot[k] = mix->rotates[k] ? s->T_rot0[k] : NAN;
    }
    gm_cooling_rates(mix, s->T_tr, s->T_rot, s->cooling_rate_tr, s->cooling_rate_rot, NULL, NULL);
    for (size_t k = 0; k < n; k++)
        if (!mix->rotates[k])
            s->cooling_rate_rot[k] = NAN;
    transport_at_start(s);
    /* the extended model: its memory at the start (and its warnings), and
     * whether any species precesses (then the MSD has two parts) */
    int split = 0;
    double *tau_par = NULL;
    if (s->model == GM_MODEL_EXTENDED) {
        tau_par = malloc(2 * n * sizeof *tau_par);
        if (tau_par == NULL)
            return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the extended model");
        for (size_t k = 0; k < n; k++) {
            ext_memory em;
            extended_species(mix, k, s->T_tr, s->T_rot, s->cooling_rate_rot[k], s->tau_v[k], 0.0, 1,
                             NULL, 0, &em);
            extended_warnings(s, k, &em);
            s->tau_v[k] *= em.ratio;
            s->D[k] = s->T_tr[k] * s->tau_v[k] / mix->mass[k];
            tau_par[k] = s->tau_v[k] * em.par;
            tau_par[n + k] = s->tau_v[k] * em.perp;
            split |= em.par != em.perp;
        }
    }
    s->cooling_rate = NAN;
    s->tau0 = NAN;
    s->relaxation_time = NAN;
    s->hcs_iterations = 0;
    s->hcs_residual = NAN;
    s->method = "ode";
    s->error_estimate = 0;
    if (stationary_start(s)) {
        /* No collision dissipates and every temperature is equal: the
         * start is equilibrium and stays so (the rates vanish exactly),
         * whatever the time span: closed forms, no stepping. */
        for (size_t k = 0; k < n; k++) {
            s->cooling_rate_tr[k] = 0.0;
            if (mix->rotates[k])
                s->cooling_rate_rot[k] = 0.0;
        }
        s->method = "closed-form";
        s->error_estimate = 8 * DBL_EPSILON * (double)n + 16 * DBL_EPSILON;
        fill_stationary_series(s);
        if (split && s->msd) /* the extended memory's two parts, as in the HCS */
            for (size_t k = 0; k < n; k++) {
                double T_m = s->T_tr[k] / mix->mass[k], tp = tau_par[k], tq = tau_par[n + k];
                for (size_t j = 0; j < s->n_times; j++)
                    s->msd[k * s->n_times + j] =
                        gm_msd_hcs(s->times[j], T_m * tp, tp, INFINITY) / 3.0 +
                        2.0 * gm_msd_hcs(s->times[j], T_m * tq, tq, INFINITY) / 3.0;
            }
        free(tau_par);
        return GM_OK;
    }
    free(tau_par);
    if (s->n_times == 0 || s->want == 0)
        return GM_OK; /* t = 0 values only: nothing to integrate */

    gm_evolve_options opts = {.tolerance = s->tolerance,
                              .integrator = s->integrator,
                              .deadline = s->deadline,
                              .single_pass = 0};
    if (s->model == GM_MODEL_EXTENDED) {
        int status = evolve_extended(s, &opts, split, err);
        if (status != GM_OK)
            return status;
    } else {
        gm_evolve_output out = {.T_tr = s->T_tr_series,
                                .T_rot = s->T_rot_series,
                                .tau_v = s->tau_v_series,
                                .D = s->D_series,
                                .msd = s->msd};
        int status = gm_evolve(mix, s->T_tr0, s->T_rot0, s->times, s->n_times, &opts, &out, err);
        if (status != GM_OK)
            return status;
        s->ode_steps = out.steps;
        s->error_estimate = out.error_estimate;
    }
    if (s->error_estimate > s->tolerance)
        gm_scene_warn(s,
                      "accuracy degraded: the estimated relative error %.2g exceeds the "
                      "requested tolerance %.2g",
                      s->error_estimate, s->tolerance);
    return GM_OK;
}

int gm_scene_solve(gm_scene *s, gm_error *err)
{
    gm_error_clear(err);
    s->n_warnings = 0;
    s->hcs_state = GM_HCS_MAXWELLIAN; /* until the extended HCS finds another */
    free(s->tracer_error);
    s->tracer_error = NULL;
    free(s->kinetic_error);
    s->kinetic_error = NULL;
    s->ode_steps = 0;
    gm_mixture *mix = s->mix;
    if (!mix->prepared) {
        int status = gm_mixture_prepare(mix, err);
        if (status != GM_OK)
            return status;
    }
    if (mix->packing_fraction > GM_PHI_FLUID_LIMIT)
        gm_scene_warn(s,
                      "packing fraction %.4g is above %.2g, past the fluid range of hard "
                      "spheres and of the Enskog / Percus-Yevick contact value: results are "
                      "extrapolations",
                      mix->packing_fraction, GM_PHI_FLUID_LIMIT);
    for (size_t j = 0; j < s->n_times; j++)
        if (!(isfinite(s->times[j]) && s->times[j] >= 0))
            return gm_fail(err, GM_EINVAL, -1, "times", "time %zu must be finite and >= 0", j);
    if (!(s->tolerance >= GM_TOLERANCE_MIN && s->tolerance <= GM_TOLERANCE_MAX))
        return gm_fail(err, GM_EINVAL, -1, "tolerance", "tolerance must lie in [%g, %g]",
                       GM_TOLERANCE_MIN, GM_TOLERANCE_MAX);
    int status = alloc_series(s, err);
    if (status != GM_OK)
        return status;
    status = s->start == GM_START_HCS ? solve_hcs(s, err) : solve_given(s, err);
    if (status != GM_OK)
        return status;

    size_t per = mix->n * s->n_times;
    if (s->msd)
        msd_total(s);
    flag_overflow(s, s->T_tr_series, per, "T_tr_series");
    flag_overflow(s, s->T_rot_series, per, "T_rot_series");
    flag_overflow(s, s->tau_v_series, per, "tau_v_series");
    flag_overflow(s, s->D_series, per, "D_series");
    flag_overflow(s, s->msd, per, "msd");
    if (s->msd_total)
        flag_overflow(s, s->msd_total, s->n_times, "msd_total");

    /* Outputs that must exist must be finite: a NAN here is a failure, not a null. */
    for (size_t k = 0; k < mix->n; k++) {
        int bad =
            !isfinite(s->T_tr[k]) || !isfinite(s->tau_v[k]) || !isfinite(s->D[k]) ||
            !isfinite(s->cooling_rate_tr[k]) ||
            (mix->rotates[k] && (!isfinite(s->T_rot[k]) || !isfinite(s->cooling_rate_rot[k])));
        if (bad)
            return gm_fail(err, GM_ENUMERIC, (int)k, "",
                           "species %zu: a value at t = 0 is not finite (overflow of the "
                           "double range for these inputs)",
                           k + 1);
    }
    if (!isfinite(s->error_estimate))
        s->error_estimate = 1.0;
    return GM_OK;
}
