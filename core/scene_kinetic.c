/* One kinetic iterate of the extended model's temperatures: scene_kinetic.h. */
#include "scene_kinetic.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "collision.h"
#include "scene_tracers.h"
#include "spin_tail.h"
#include "superstat.h"
#include "tracer_hcs.h"
#include "transport.h"

int gm_scene_heavy_spin_tail(const gm_scene *s)
{
    if (s->spin_tail == NULL)
        return -1;
    int worst = -1;
    for (size_t k = 0; k < s->mix->n; k++)
        if (s->mix->density[k] > 0.0 && s->spin_tail[k] <= GM_SPIN_TAIL_MIN &&
            (worst < 0 || s->spin_tail[k] < s->spin_tail[worst]))
            worst = (int)k;
    return worst;
}

int gm_scene_is_light_among_heavies(const gm_scene *s, size_t k)
{
    const gm_mixture *mix = s->mix;
    if (!(mix->density[k] > 0.0))
        return 0;
    double all = 0.0, heavy = 0.0;
    for (size_t i = 0; i < mix->n; i++) {
        if (!(mix->density[i] > 0.0))
            continue;
        double nu = gm_collision_frequency(mix, k, i, s->T_tr);
        all += nu;
        if (mix->mass[i] >= GM_KINETIC_LIGHT_MASS_RATIO * mix->mass[k])
            heavy += nu;
    }
    return all > 0.0 && heavy >= GM_KINETIC_LIGHT_RATE_FRACTION * all;
}

int gm_scene_kinetic_species(const gm_scene *s, size_t k)
{
    if (s->kinetic_iterate == GM_KINETIC_NEVER || !gm_hcs_is_mixture(s->hcs_state) ||
        !(s->mix->density[k] > 0.0))
        return 0;
    if (s->kinetic_iterate == GM_KINETIC_ALWAYS ||
        (s->kinetic_iterate == GM_KINETIC_FINITE_TAILS && gm_scene_heavy_spin_tail(s) < 0))
        return 1;
    return gm_scene_is_light_among_heavies(s, k);
}

int gm_scene_needs_kinetic_iterate(const gm_scene *s)
{
    for (size_t k = 0; k < s->mix->n; k++)
        if (gm_scene_kinetic_species(s, k))
            return 1;
    return 0;
}

int gm_scene_kinetic_iterate(gm_scene *s, double xi, double relax, gm_error *err)
{
    const gm_mixture *mix = s->mix;
    size_t n = mix->n;
    enum { C = GM_SUPERSTAT_COMPONENTS };
    int family =
        s->hcs_state == GM_HCS_COUPLED_MIXTURE ? GM_SUPERSTAT_COUPLED : GM_SUPERSTAT_LOGNORMAL;
    double *block = malloc((3 * C + 4) * n * sizeof *block);
    double *error = malloc(2 * n * sizeof *error);
    if (block == NULL || error == NULL) {
        free(block);
        free(error);
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the kinetic iterate");
    }
    double *weight = block, *theta_v = block + C * n, *theta_w = block + 2 * C * n;
    double *T_tr = block + 3 * C * n, *T_rot = T_tr + n, *rel_tr = T_rot + n, *rel_rot = rel_tr + n;
    /* the closure's state, its components exactly as it solved them; a
     * tracer (density 0) is no partner, and its components are not read */
    for (size_t i = 0; i < n && i < GM_SUPERSTAT_MAX_SPECIES; i++)
        if (gm_superstat_components(mix, i, family, s->superstat_param, weight + i * C,
                                    theta_v + i * C, theta_w + i * C) != C) {
            free(block);
            free(error);
            return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the kinetic iterate");
        }
    gm_tracer_bath_components comp = {C, weight, theta_v, theta_w};
    int status = GM_OK;
    for (size_t k = 0; k < n && status == GM_OK; k++) {
        T_tr[k] = s->T_tr[k];
        T_rot[k] = s->T_rot[k];
        rel_tr[k] = rel_rot[k] = NAN;
        /* which species: decided on the closure's temperatures, which the
         * loop leaves in s (the moves come after it) */
        if (!gm_scene_kinetic_species(s, k))
            continue;
        /* the length as a tracer's (scene_tracers.h): the Green-Kubo window
         * in the paper's tau_v, a warm-up of many relaxation times, each
         * batch one chain (re-warmed briefly between particles, already
         * stationary); the samples: what GM_KINETIC_EVENTS buys */
        double tau_v = gm_tau_v(mix, k, s->T_tr, s->T_rot);
        double u_D = GM_TRACER_GREEN_KUBO_TAU_V * tau_v;
        double warm = GM_TRACER_WARMUP_RELAXATIONS * (isfinite(relax) && relax > 0 ? relax : u_D);
        double rewarm = u_D / 8.0;
        double observe = u_D * (1.0 + (GM_TRACER_HCS_ORIGINS - 1.0) / GM_TRACER_HCS_LAG_SLOTS);
        double rate = gm_tracer_hcs_event_rate(mix, k, s->T_tr);
        double fixed = GM_TRACER_HCS_BATCHES * rate * warm;
        double per = rate * (rewarm + observe);
        double can = per > 0 && isfinite(per) ? (GM_KINETIC_EVENTS - fixed) / per : 0.0;
        size_t samples = can < GM_KINETIC_SAMPLES_MIN   ? GM_KINETIC_SAMPLES_MIN
                         : can > GM_KINETIC_SAMPLES_MAX ? GM_KINETIC_SAMPLES_MAX
                                                        : (size_t)can;
        samples -= samples % GM_TRACER_HCS_BATCHES;
        gm_tracer_hcs_options o = {samples, GM_KINETIC_SEED + k, warm, rewarm, 0, u_D, s->deadline};
        gm_tracer_hcs_result r;
        status = gm_tracer_hcs_tagged(mix, k, &comp, s->T_tr, s->T_rot, xi, NULL, 0, &o, &r, NULL,
                                      NULL, err);
        if (status == GM_EBUDGET)
            gm_fail(err, GM_EBUDGET, -1, "",
                    "the kinetic iterate ran out of the compute budget (about a second per "
                    "species here; \"kinetic_iterate\": \"never\" gives the closure's "
                    "temperatures in milliseconds)");
        if (status != GM_OK)
            break;
        T_tr[k] = r.T_tr;
        rel_tr[k] = GM_KINETIC_ERROR_INFLATION * r.T_tr_err / r.T_tr;
        if (mix->rotates[k]) {
            T_rot[k] = r.T_rot;
            rel_rot[k] = GM_KINETIC_ERROR_INFLATION * r.T_rot_err / r.T_rot;
        }
    }
    if (status != GM_OK) {
        free(block);
        free(error);
        return status;
    }
    /* the scale: the first species keeps its T_tr (the request's); a
     * species not iterated keeps the closure's temperatures in the
     * closure's scale (the one the iterates are in: their partners and
     * cooling rate are the closure's); the state keeps the closure's shape
     * (its spreads and correlation, the answer's cumulants) at the new
     * temperatures, so that the drag of the memory and the answer describe
     * one state */
    double scale = s->T_tr[0] / T_tr[0];
    for (size_t k = 0; k < n; k++) {
        if (mix->density[k] <= 0.0)
            continue;
        double T_new = k == 0 ? s->T_tr[0] : T_tr[k] * scale;
        if (k < GM_SUPERSTAT_MAX_SPECIES)
            s->superstat_param[k][0] += log(T_new / s->T_tr[k]);
        s->T_tr[k] = T_new;
        if (mix->rotates[k]) {
            if (k < GM_SUPERSTAT_MAX_SPECIES)
                s->superstat_param[k][2] += log(T_rot[k] * scale / s->T_rot[k]);
            s->T_rot[k] = T_rot[k] * scale;
        }
        error[2 * k] = rel_tr[k];
        error[2 * k + 1] = rel_rot[k];
    }
    for (size_t k = 0; k < n; k++)
        if (!(mix->density[k] > 0.0))
            error[2 * k] = error[2 * k + 1] = NAN;
    free(s->kinetic_error);
    s->kinetic_error = error;
    free(block);
    return GM_OK;
}

/* The kinetic iterate's statistical errors (scene_kinetic.h): into the
 * error estimate (a temperature ratio carries both species' errors; D, the
 * MSD and tau_v follow T_tr with sensitivity <= 1) and one warning. */
void gm_scene_kinetic_report(gm_scene *s)
{
    size_t n = s->mix->n;
    const double *e = s->kinetic_error;
    char label[GM_SCENE_LABEL_SIZE], list[GM_WARNING_SIZE] = "";
    size_t used = 0;
    for (size_t k = 0; k < n; k++) {
        if (!isfinite(e[2 * k]))
            continue;
        double worst = fmax(e[2 * k], isfinite(e[2 * k + 1]) ? e[2 * k + 1] : 0.0);
        s->error_estimate = fmax(s->error_estimate, hypot(worst, isfinite(e[0]) ? e[0] : 0.0));
        int w =
            isfinite(e[2 * k + 1])
                ? snprintf(list + used, sizeof list - used, "%s%s T_tr %.1f %%, T_rot %.1f %%",
                           used ? "; " : "", gm_scene_species_label(s, k, label), 100 * e[2 * k],
                           100 * e[2 * k + 1])
                : snprintf(list + used, sizeof list - used, "%s%s T_tr %.1f %%", used ? "; " : "",
                           gm_scene_species_label(s, k, label), 100 * e[2 * k]);
        if (w < 0 || (size_t)w >= sizeof list - used)
            break;
        used += (size_t)w;
    }
    int all = 1;
    for (size_t k = 0; k < n; k++)
        all &= !(s->mix->density[k] > 0.0) || isfinite(e[2 * k]);
    if (all)
        gm_scene_warn(s,
                      "the temperatures are one kinetic iterate on the mixture-of-Maxwellians "
                      "state (a tagged-particle Monte-Carlo of each species among partners "
                      "drawn from it, docs/theory.md 6.12, as the request asks); their "
                      "statistical errors: %s",
                      list);
    else
        gm_scene_warn(s,
                      "the temperatures of each light species among partners at least %g "
                      "times heavier are one kinetic iterate on the mixture-of-Maxwellians "
                      "state (docs/theory.md 6.13; the other species': the closure's; "
                      "\"kinetic_iterate\": \"never\" gives the closure's for all); their "
                      "statistical errors: %s",
                      GM_KINETIC_LIGHT_MASS_RATIO, list);
}
