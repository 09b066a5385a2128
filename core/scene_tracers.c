/* The extended model's HCS of a mixture with tracers: scene_tracers.h. */
#include "scene_tracers.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cooling.h"
#include "limits.h"
#include "msd.h"
#include "tracer_hcs.h"
#include "transport.h"

void gm_tracer_estimate(const double rel_err[3], gm_cal_estimate *est)
{
    const double bias[3] = {GM_TRACER_DEVIATION_T, GM_TRACER_DEVIATION_D, GM_TRACER_DEVIATION_MSD};
    /* the expected size of a deviation that is the bias and the
     * statistical error together (independent) */
    for (int q = 0; q < GM_CAL_QUANTITIES; q++) {
        est->value[q] = hypot(bias[q], rel_err[q]);
        est->uncertainty[q] = est->value[q];
    }
    est->neighbours = 0.0; /* not from the map */
    est->available = 1;
}

int gm_scene_is_kinetic_tracer(const gm_scene *s, size_t k)
{
    return s->mix->density[k] == 0.0 && s->mix->total_density > 0.0;
}

/* The hosts' scene: every species of positive density, with the pair
 * restitution and the contact values of the full mixture (a tracer adds
 * nothing to the packing, so they are the hosts' own), the same options,
 * and the full mixture's HCS scale carried by the first host at its paper
 * temperature when the first species is a tracer. */
static int host_scene(const gm_scene *s, const size_t *host, size_t nh, char *names, double *guess,
                      gm_scene **out, gm_error *err)
{
    const gm_mixture *mix = s->mix;
    size_t n = mix->n;
    gm_scene *h = gm_scene_alloc(nh, s->n_times);
    double *g2 = malloc(nh * nh * sizeof *g2);
    *out = NULL;
    if (h == NULL || g2 == NULL) {
        gm_scene_free(h);
        free(g2);
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the hosts' scene");
    }
    for (size_t a = 0; a < nh; a++) {
        size_t k = host[a];
        gm_mixture_set_species(h->mix, a, mix->mass[k], mix->diameter[k], mix->density[k],
                               mix->inertia[k], err);
        for (size_t b = 0; b < nh; b++) {
            size_t p = k * n + host[b];
            h->mix->eps[a * nh + b] = mix->eps[p];
            h->mix->beta[a * nh + b] = mix->beta[p];
            g2[a * nh + b] = mix->g2[p];
        }
    }
    h->mix->pair_correlation = mix->pair_correlation;
    int status = gm_mixture_prepare_with_g2(h->mix, g2, err);
    free(g2);
    if (status != GM_OK) {
        gm_scene_free(h);
        return status;
    }
    h->start = GM_START_HCS;
    h->T_tr0[0] = host[0] == 0 ? s->T_tr0[0] : s->T_tr[host[0]];
    memcpy(h->times, s->times, s->n_times * sizeof *h->times);
    h->want = s->want;
    h->tolerance = s->tolerance;
    h->integrator = s->integrator;
    h->model = GM_MODEL_EXTENDED;
    h->kinetic_iterate = s->kinetic_iterate;
    h->deadline = s->deadline;
    if (s->hcs_guess_T_tr != NULL) {
        for (size_t a = 0; a < nh; a++) {
            guess[a] = s->hcs_guess_T_tr[host[a]];
            guess[nh + a] = s->hcs_guess_T_rot[host[a]];
        }
        h->hcs_guess_T_tr = guess;
        h->hcs_guess_T_rot = guess + nh;
    }
    if (s->names != NULL) { /* the hosts' warnings name them as the request does */
        for (size_t a = 0; a < nh; a++)
            memcpy(names + a * s->name_stride, s->names + host[a] * s->name_stride, s->name_stride);
        h->names = names;
        h->name_stride = s->name_stride;
    }
    *out = h;
    return GM_OK;
}

/* Candidate events one sample of tracer k is expected to take: its rate
 * at the paper's temperatures (the bound's excess included, about 1.2x)
 * over the warm-up and the observation. */
static double events_per_sample(const gm_scene *s, size_t k, double warmup, double observe)
{
    return gm_tracer_hcs_event_rate(s->mix, k, s->T_tr) * (warmup + observe);
}

/* The reduced times of the request's times, ascending, with the order
 * that puts them back: order[r] is the index of the r-th smallest. */
static void sorted_reduced_times(const gm_scene *s, double tau0, double *st, size_t *order)
{
    size_t nt = s->n_times;
    for (size_t j = 0; j < nt; j++)
        order[j] = j;
    for (size_t a = 1; a < nt; a++) { /* insertion sort: nt is small */
        size_t x = order[a], b = a;
        while (b > 0 && s->times[order[b - 1]] > s->times[x]) {
            order[b] = order[b - 1];
            b--;
        }
        order[b] = x;
    }
    for (size_t r = 0; r < nt; r++)
        st[r] = isfinite(tau0) ? gm_reduced_time_hcs(s->times[order[r]], tau0) : s->times[order[r]];
}

int gm_scene_hcs_with_tracers(gm_scene *s, double xi_paper, double relax_paper, gm_error *err)
{
    gm_mixture *mix = s->mix;
    size_t n = mix->n, nt = s->n_times, nh = 0;
    size_t host[GM_MAX_SPECIES];
    for (size_t k = 0; k < n; k++)
        if (!gm_scene_is_kinetic_tracer(s, k))
            host[nh++] = k;

    /* the samples each tracer can afford; none affordable: the closure */
    double warm = GM_TRACER_WARMUP_RELAXATIONS * (isfinite(relax_paper) ? relax_paper : 0.0);
    size_t samples[GM_MAX_SPECIES];
    for (size_t k = 0; k < n; k++) {
        samples[k] = 0;
        if (!gm_scene_is_kinetic_tracer(s, k))
            continue;
        double tau_v = gm_tau_v(mix, k, s->T_tr, s->T_rot);
        double u_D = GM_TRACER_GREEN_KUBO_TAU_V * tau_v;
        double w = warm > 0 ? warm : 4.0 * u_D;
        double tau0 = xi_paper > 0 ? 2.0 / xi_paper : INFINITY;
        double last = 0.0;
        for (size_t j = 0; j < nt; j++)
            last =
                fmax(last, isfinite(tau0) ? gm_reduced_time_hcs(s->times[j], tau0) : s->times[j]);
        double observe =
            fmax(last, u_D * (1.0 + (GM_TRACER_HCS_ORIGINS - 1.0) / GM_TRACER_HCS_LAG_SLOTS));
        /* each batch's chain warms up once in full, each sample re-warms */
        double per = events_per_sample(s, k, w / GM_TRACER_WARMUP_RELAXATIONS, observe);
        double fixed = GM_TRACER_HCS_BATCHES * events_per_sample(s, k, w, 0.0);
        double left = GM_TRACER_EVENTS_MAX - fixed;
        size_t can = isfinite(per) && per > 0 && left > 0 ? (size_t)fmin(left / per, 1e9) : 0;
        can = can > GM_TRACER_SAMPLES ? GM_TRACER_SAMPLES : can;
        can -= can % GM_TRACER_HCS_BATCHES;
        if (can < GM_TRACER_SAMPLES_MIN) {
            char label[GM_SCENE_LABEL_SIZE];
            gm_scene_warn(s,
                          "accuracy degraded: the own kinetic equation of the tracer %s would "
                          "take more than %.0e collisions here (docs/theory.md 6.11); the "
                          "closure's answer is kept for the tracers",
                          gm_scene_species_label(s, k, label), GM_TRACER_EVENTS_MAX);
            return GM_ENOCONV;
        }
        samples[k] = can;
    }

    /* the hosts by themselves */
    char *names = s->names != NULL ? malloc(nh * s->name_stride) : NULL;
    double *guess = s->hcs_guess_T_tr != NULL ? malloc(2 * nh * sizeof *guess) : NULL;
    double *paper = malloc(2 * n * sizeof *paper);
    if ((s->names != NULL && names == NULL) || (s->hcs_guess_T_tr != NULL && guess == NULL) ||
        paper == NULL) {
        free(names);
        free(guess);
        free(paper);
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the hosts' scene");
    }
    memcpy(paper, s->T_tr, n * sizeof *paper);
    memcpy(paper + n, s->T_rot, n * sizeof *paper);
    gm_scene *h;
    int status = host_scene(s, host, nh, names, guess, &h, err);
    if (status == GM_OK)
        status = gm_scene_solve(h, err);
    if (h != NULL && status != GM_OK && err != NULL && err->species >= 0)
        err->species = (int)host[err->species]; /* the request's numbering */
    if (status != GM_OK) {
        gm_scene_free(h);
        free(names);
        free(guess);
        free(paper);
        return status;
    }

    /* the hosts' answer, into the request's numbering */
    double xi = h->cooling_rate;
    s->hcs_state = h->hcs_state;
    s->cooling_rate = xi;
    s->tau0 = h->tau0;
    s->method = h->method;
    s->hcs_iterations = h->hcs_iterations;
    s->hcs_residual = h->hcs_residual;
    s->relaxation_time = relax_paper; /* the tracers' modes are among its modes */
    s->error_estimate = h->error_estimate;
    for (size_t w = 0; w < h->n_warnings; w++)
        gm_scene_warn(s, "%s", h->warnings[w]);
    free(s->a20);
    free(s->spin_tail);
    free(s->hcs_shift);
    s->a20 = s->a02 = s->a11 = s->orientation = NULL;
    s->spin_tail = malloc(n * sizeof *s->spin_tail);
    s->hcs_shift = malloc(n * sizeof *s->hcs_shift);
    free(s->tracer_error);
    s->tracer_error = malloc(3 * n * sizeof *s->tracer_error);
    double *block = h->a20 != NULL ? malloc(6 * n * sizeof *block) : NULL;
    double *st = malloc((2 * nt + 1) * sizeof *st);
    size_t *order = malloc((nt + 1) * sizeof *order);
    /* the hosts' temperatures may come from a kinetic iterate */
    free(s->kinetic_error);
    s->kinetic_error = h->kinetic_error != NULL ? malloc(2 * n * sizeof *s->kinetic_error) : NULL;
    if (s->spin_tail == NULL || s->hcs_shift == NULL || s->tracer_error == NULL ||
        (h->a20 != NULL && block == NULL) || st == NULL || order == NULL ||
        (h->kinetic_error != NULL && s->kinetic_error == NULL)) {
        gm_scene_free(h);
        free(names);
        free(guess);
        free(paper);
        free(block);
        free(st);
        free(order);
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the tracers' answer");
    }
    memset(s->superstat_param, 0, sizeof s->superstat_param);
    if (s->kinetic_error != NULL) {
        for (size_t k = 0; k < 2 * n; k++)
            s->kinetic_error[k] = NAN;
        for (size_t a = 0; a < nh; a++) {
            s->kinetic_error[2 * host[a]] = h->kinetic_error[2 * a];
            s->kinetic_error[2 * host[a] + 1] = h->kinetic_error[2 * a + 1];
        }
    }
    for (size_t a = 0; a < nh; a++) {
        size_t k = host[a];
        s->T_tr[k] = h->T_tr[a];
        s->T_rot[k] = h->T_rot[a];
        s->tau_v[k] = h->tau_v[a];
        s->D[k] = h->D[a];
        s->spin_tail[k] = h->spin_tail != NULL ? h->spin_tail[a] : NAN;
        s->hcs_shift[k] = h->hcs_shift != NULL ? h->hcs_shift[a] : 0.0;
        if (a < GM_SUPERSTAT_MAX_SPECIES && k < GM_SUPERSTAT_MAX_SPECIES)
            memcpy(s->superstat_param[k], h->superstat_param[a], sizeof s->superstat_param[k]);
        for (size_t q = 0; q < 3; q++)
            s->tracer_error[3 * k + q] = NAN;
        if (block != NULL) {
            block[k] = h->a20[a];
            block[n + k] = h->a02[a];
            block[2 * n + k] = h->a11[a];
            block[5 * n + k] = h->orientation != NULL ? h->orientation[a] : NAN;
        }
        for (size_t j = 0; j < nt && s->msd != NULL; j++)
            s->msd[k * nt + j] = h->msd[a * nt + j];
    }

    /* each tracer in the hosts' bath */
    double tau0 = s->tau0;
    sorted_reduced_times(s, tau0, st, order);
    double *msd_sorted = st + nt;
    for (size_t k = 0; k < n && status == GM_OK; k++) {
        if (!gm_scene_is_kinetic_tracer(s, k))
            continue;
        double tau_v_paper = gm_tau_v(mix, k, paper, paper + n);
        double w = warm > 0 ? warm : 4.0 * GM_TRACER_GREEN_KUBO_TAU_V * tau_v_paper;
        gm_tracer_hcs_options o = {samples[k], GM_TRACER_SEED + k,
                                   w,          w / GM_TRACER_WARMUP_RELAXATIONS,
                                   0,          GM_TRACER_GREEN_KUBO_TAU_V * tau_v_paper,
                                   s->deadline};
        gm_tracer_hcs_result r;
        double *msd_err = malloc((nt + 1) * sizeof *msd_err);
        if (msd_err == NULL) {
            status = gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the tracers' answer");
            break;
        }
        /* the start: the paper's temperatures in the hosts' scale */
        double scale = s->T_tr[host[0]] / paper[host[0]];
        s->T_tr[k] = paper[k] * scale;
        s->T_rot[k] = paper[n + k] * scale;
        status = gm_tracer_hcs(mix, k, s->T_tr, s->T_rot, isfinite(xi) && xi > 0 ? xi : 0.0, st, nt,
                               &o, &r, msd_sorted, msd_err, err);
        if (status != GM_OK) {
            free(msd_err);
            break;
        }
        /* in equilibrium every species is at the one temperature, exactly;
         * the solve still gives the tracer's D, which no closure has */
        int equilibrium = gm_mixture_conserves_energy(mix);
        if (!equilibrium) {
            s->T_tr[k] = r.T_tr;
            s->T_rot[k] = mix->rotates[k] ? r.T_rot : NAN;
        }
        s->D[k] = r.D;
        s->tau_v[k] = r.D * mix->mass[k] / s->T_tr[k];
        double e_T = equilibrium ? 0.0 : r.T_tr_err / r.T_tr, e_msd = 0.0;
        if (mix->rotates[k] && !equilibrium)
            e_T = fmax(e_T, r.T_rot_err / r.T_rot);
        for (size_t q = 0; q < nt; q++) {
            if (s->msd != NULL)
                s->msd[k * nt + order[q]] = msd_sorted[q];
            if (msd_sorted[q] > 0)
                e_msd = fmax(e_msd, msd_err[q] / msd_sorted[q]);
        }
        free(msd_err);
        s->tracer_error[3 * k] = e_T;
        s->tracer_error[3 * k + 1] = fabs(r.D_err / r.D);
        s->tracer_error[3 * k + 2] = e_msd;
        s->error_estimate = fmax(s->error_estimate, 2.0 * fmax(e_T, s->tracer_error[3 * k + 1]));
        if (s->want & GM_WANT_MSD)
            s->error_estimate = fmax(s->error_estimate, 2.0 * e_msd);
        /* the tail's exponent (spin_tail.h) belongs to the closures' mean
         * rates; the solve has the distribution itself */
        s->spin_tail[k] = NAN;
        if (block != NULL)
            block[k] = block[n + k] = block[2 * n + k] = block[5 * n + k] = NAN;
        double shift = fabs(log(xi / xi_paper));
        shift = fmax(shift, fabs(log(s->T_tr[k] / s->T_tr[0]) - log(paper[k] / paper[0])));
        if (mix->rotates[k])
            shift = fmax(shift, fabs(log(s->T_rot[k] / s->T_tr[k]) - log(paper[n + k] / paper[k])));
        s->hcs_shift[k] = isfinite(shift) ? shift : 1e3;
        char label[GM_SCENE_LABEL_SIZE], msd_words[48] = "";
        gm_scene_species_label(s, k, label);
        if (s->msd != NULL) /* only where the MSD is returned */
            snprintf(msd_words, sizeof msd_words, ", MSD %.2g %%", 100.0 * e_msd);
        gm_scene_warn(s,
                      "%s is a tracer: the extended model solves it from its own kinetic "
                      "equation in the gas's HCS, without a closure, by a seeded Monte-Carlo of "
                      "%zu test particles (docs/theory.md 6.11); its statistical errors (one "
                      "standard error): temperatures %.2g %%, D %.2g %%%s",
                      label, samples[k], 100.0 * e_T, 100.0 * s->tracer_error[3 * k + 1],
                      msd_words);
        if (!(r.D > 3.0 * fabs(r.D_err)))
            gm_scene_warn(s,
                          "accuracy degraded: the Green-Kubo D of %s, %.3g, is within three "
                          "standard errors (%.2g) of zero",
                          label, r.D, r.D_err);
    }
    gm_scene_free(h);
    free(names);
    free(guess);
    free(paper);
    free(st);
    free(order);
    if (status != GM_OK) {
        free(block);
        return status;
    }
    if (host[0] != 0) {
        /* the scale: the first species' T_tr is a statistical output here */
        char label[GM_SCENE_LABEL_SIZE];
        gm_scene_warn(s,
                      "the first species, %s, is a tracer: its temperature is an output of the "
                      "tracer solve (T_tr = %.6g against the requested %.6g, within its "
                      "statistical error); the scale is held by the gas, at the paper "
                      "model's temperature for it",
                      gm_scene_species_label(s, 0, label), s->T_tr[0], s->T_tr0[0]);
    }
    if (block != NULL) {
        s->a20 = block;
        s->a02 = block + n;
        s->a11 = block + 2 * n;
        s->orientation = block + 5 * n;
    }
    for (size_t k = 0; k < n; k++) {
        s->cooling_rate_tr[k] = xi;
        s->cooling_rate_rot[k] = mix->rotates[k] ? xi : NAN;
    }
    gm_scene_hcs_series(s);
    return GM_OK;
}
