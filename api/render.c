#include "render.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/calibration.h"
#include "core/cooling.h"
#include "core/scene_tracers.h"
#include "csv.h"
#include "json_write.h"
#include "numwriter.h"

#ifndef GM_VERSION
#define GM_VERSION "unknown"
#endif

/* The extended model's HCS state (docs/theory.md 6.9): a mixture of
 * Maxwellians in one of its two families, the cumulant theory, or a
 * Maxwellian (equilibrium, or the paper's temperatures kept). */
static const char *hcs_closure_name(gm_hcs_state state)
{
    switch (state) {
    case GM_HCS_LOGNORMAL_MIXTURE:
        return "lognormal_mixture";
    case GM_HCS_COUPLED_MIXTURE:
        return "coupled_mixture";
    case GM_HCS_CUMULANTS:
        return "cumulants";
    case GM_HCS_EQUILIBRIUM: /* Maxwellians at one temperature, exactly */
    case GM_HCS_MAXWELLIAN:
        break;
    }
    return "maxwellian";
}

static const char *gm_start_name(gm_start start)
{
    return start == GM_START_GIVEN ? "given" : "hcs";
}

static const char *gm_g2_name(gm_pair_correlation g2)
{
    return g2 == GM_G2_DILUTE ? "dilute" : "py";
}

/* Writes row k of a row-major [k * n_times + j] series, or null if absent. */
static void gm_put_row(gm_buf *b, const double *series, size_t k, size_t n_times)
{
    gm_json_put_doubles(b, series != NULL ? series + k * n_times : NULL, n_times, 1);
}

static void gm_render_species(const gm_request *req, size_t k, gm_buf *b)
{
    const gm_scene *s = req->scene;
    int rot = s->mix->rotates[k];
    size_t nt = s->n_times;
    gm_buf_puts(b, "{\"name\":");
    gm_json_put_string(b, gm_request_name(req, k));
    gm_json_put_key(b, "T_tr", 0);
    gm_json_put_double(b, s->T_tr[k]);
    gm_json_put_key(b, "T_rot", 0);
    gm_json_put_double(b, rot ? s->T_rot[k] : NAN);
    gm_json_put_key(b, "cooling_rate_tr", 0);
    gm_json_put_double(b, s->cooling_rate_tr[k]);
    gm_json_put_key(b, "cooling_rate_rot", 0);
    gm_json_put_double(b, rot ? s->cooling_rate_rot[k] : NAN);
    gm_json_put_key(b, "tau_v", 0);
    gm_json_put_double(b, s->tau_v[k]);
    gm_json_put_key(b, "D", 0);
    gm_json_put_double(b, s->D[k]);
    if (s->a20 != NULL) { /* the extended model's non-Maxwellian HCS */
        gm_json_put_key(b, "cumulants", 0);
        gm_buf_puts(b, "{\"a20\":");
        gm_json_put_double(b, s->a20[k]);
        gm_json_put_key(b, "a02", 0);
        gm_json_put_double(b, rot ? s->a02[k] : NAN);
        gm_json_put_key(b, "a11", 0);
        gm_json_put_double(b, rot ? s->a11[k] : NAN);
        if (s->orientation != NULL && isfinite(s->orientation[k])) { /* rough tracers */
            gm_json_put_key(b, "b", 0);
            gm_json_put_double(b, s->orientation[k]);
        }
        gm_buf_putc(b, '}');
    }
    if (s->spin_tail != NULL) { /* the extended model in the HCS */
        gm_json_put_key(b, "spin_tail_exponent", 0);
        gm_json_put_double(b, s->spin_tail[k]); /* null: no rotation, or no tail */
    }
    if (s->want & GM_WANT_TEMPERATURE_SERIES) {
        gm_json_put_key(b, "T_tr_series", 0);
        gm_put_row(b, s->T_tr_series, k, nt);
        gm_json_put_key(b, "T_rot_series", 0);
        if (rot)
            gm_put_row(b, s->T_rot_series, k, nt);
        else
            gm_buf_puts(b, "null");
    }
    if (s->want & GM_WANT_DIFFUSION_SERIES) {
        gm_json_put_key(b, "tau_v_series", 0);
        gm_put_row(b, s->tau_v_series, k, nt);
        gm_json_put_key(b, "D_series", 0);
        gm_put_row(b, s->D_series, k, nt);
    }
    if (s->want & GM_WANT_MSD) {
        gm_json_put_key(b, "msd", 0);
        gm_put_row(b, s->msd, k, nt);
    }
    gm_buf_putc(b, '}');
}

/* ---- meta.model: the expected deviation from the simulation ----------- */

static const char *const gm_cal_names[GM_CAL_QUANTITIES] = {"temperatures", "D", "msd"};
static const char *const gm_cal_words[GM_CAL_QUANTITIES] = {"temperatures", "D", "MSD"};

/* Threshold above which a warning names the species and the quantity. */
#define GM_MODEL_WARN_DEVIATION 0.10
/* Species named in warnings at most; the rest are counted in one more. */
#define GM_MODEL_WARN_SPECIES 8
/* Fewer effective map points than this near a request: an extrapolation.
 * On the held-out simulations the estimate brackets the measured deviation
 * in 83 % of the checks below 3 effective neighbours, 93 % from 3 to 5 and
 * 99 % above (docs/theory.md). */
#define GM_MODEL_FEW_NEIGHBOURS 3.0

static const char *const gm_group_names[GM_CAL_GROUPS] = {"eps",
                                                          "beta",
                                                          "ln_mass_ratio",
                                                          "ln_size_ratio",
                                                          "inertia",
                                                          "packing_fraction",
                                                          "number_fraction",
                                                          "spin_precession",
                                                          "ln_temperature_ratio",
                                                          "mixture_of_maxwellians",
                                                          "hcs_correction"};

static void gm_put_estimate(gm_buf *b, const char *key, double value, double uncertainty, int first)
{
    gm_json_put_key(b, key, first);
    gm_buf_puts(b, "{\"value\":");
    gm_json_put_double(b, value);
    gm_json_put_key(b, "uncertainty", 0);
    gm_json_put_double(b, uncertainty);
    gm_buf_putc(b, '}');
}

/* Is quantity q among the numbers this endpoint returns? */
static int gm_returns(gm_endpoint endpoint, int q)
{
    return q != GM_CAL_MSD || endpoint == GM_ENDPOINT_MSD || endpoint == GM_ENDPOINT_SIMULATE;
}

/* The estimate per species (est[k]) from the compiled calibration map. */
static void gm_model_estimates(const gm_scene *s, gm_cal_estimate *est, double *groups)
{
    for (size_t k = 0; k < s->mix->n; k++) {
        gm_calibration_groups(s->mix, k, s->T_tr, s->T_rot, gm_hcs_is_mixture(s->hcs_state),
                              s->hcs_shift != NULL ? s->hcs_shift[k] : 0.0,
                              groups + k * GM_CAL_GROUPS);
        gm_calibration_estimate((int)s->model, groups + k * GM_CAL_GROUPS, &est[k]);
        if (s->tracer_error != NULL && isfinite(s->tracer_error[3 * k]))
            gm_tracer_estimate(&s->tracer_error[3 * k], &est[k]);
        /* temperatures from a kinetic iterate: the map's estimate is the
         * closure's; the iterate's statistical error (of a ratio: both
         * species', so also a species not iterated when the first one is)
         * is added in quadrature, not assumed to cancel */
        const double *ke = s->kinetic_error;
        double own = ke != NULL && isfinite(ke[2 * k])
                         ? fmax(ke[2 * k], isfinite(ke[2 * k + 1]) ? ke[2 * k + 1] : 0.0)
                         : 0.0;
        double first = ke != NULL && k > 0 && isfinite(ke[0]) ? ke[0] : 0.0;
        if ((own > 0.0 || first > 0.0) && est[k].available) {
            double e = hypot(own, first);
            est[k].value[GM_CAL_TEMPERATURES] = hypot(est[k].value[GM_CAL_TEMPERATURES], e);
            est[k].uncertainty[GM_CAL_TEMPERATURES] =
                hypot(est[k].uncertainty[GM_CAL_TEMPERATURES], e);
        }
    }
}

static void gm_render_model(const gm_request *req, const gm_cal_estimate *est, const double *groups,
                            gm_buf *b)
{
    const gm_scene *s = req->scene;
    size_t n = s->mix->n;
    gm_json_put_key(b, "model", 0);
    gm_buf_puts(b, "{\"name\":");
    gm_json_put_string(b, s->model == GM_MODEL_EXTENDED ? "extended" : "paper");
    /* the largest over the species, with that species' uncertainty */
    gm_json_put_key(b, "expected_deviation", 0);
    gm_buf_putc(b, '{');
    for (int q = 0; q < GM_CAL_QUANTITIES; q++) {
        size_t worst = 0;
        for (size_t k = 1; k < n; k++)
            if (est[k].value[q] > est[worst].value[q] || isnan(est[worst].value[q]))
                worst = k;
        gm_put_estimate(b, gm_cal_names[q], est[worst].value[q], est[worst].uncertainty[q], q == 0);
    }
    gm_buf_putc(b, '}');
    gm_json_put_key(b, "species", 0);
    gm_buf_putc(b, '[');
    for (size_t k = 0; k < n; k++) {
        if (k > 0)
            gm_buf_putc(b, ',');
        gm_buf_puts(b, "{\"name\":");
        gm_json_put_string(b, gm_request_name(req, k));
        for (int q = 0; q < GM_CAL_QUANTITIES; q++)
            gm_put_estimate(b, gm_cal_names[q], est[k].value[q], est[k].uncertainty[q], 0);
        gm_json_put_key(b, "source", 0);
        gm_json_put_string(b, s->tracer_error != NULL && isfinite(s->tracer_error[3 * k])
                                  ? "kinetic_tracer"
                                  : "calibration_map");
        gm_json_put_key(b, "map_neighbours", 0);
        gm_json_put_double(b, est[k].neighbours);
        gm_json_put_key(b, "groups", 0);
        gm_buf_putc(b, '{');
        /* the closure group belongs to the extended model's estimate */
        int ng = s->model == GM_MODEL_EXTENDED ? GM_CAL_GROUPS : GM_CAL_GROUPS_PAPER;
        for (int g = 0; g < ng; g++) {
            gm_json_put_key(b, gm_group_names[g], g == 0);
            gm_json_put_double(b, groups[k * GM_CAL_GROUPS + g]);
        }
        gm_buf_putc(b, '}');
        gm_buf_putc(b, '}');
    }
    gm_buf_putc(b, ']');
    gm_json_put_key(b, "map_rows", 0);
    gm_json_put_long(b, (long)gm_calibration_rows());
    gm_json_put_key(b, "definition", 0);
    gm_json_put_string(b, "expected |simulation / model - 1| against a DSMC of the same "
                          "Enskog-Boltzmann mixture from a calibration map of seeded simulations "
                          "(docs/theory.md): temperatures = the worst of T_tr/T_tr[first "
                          "species], T_rot/T_tr and the cooling T(t)/T(0) up to about 150 tau0; "
                          "D = the Green-Kubo D(0); msd = the MSD at the end of the run (reduced "
                          "time 20 tau_v, at most 5 tau0); uncertainty = the map's spread there");
    gm_buf_putc(b, '}');
}

/* One warning per species whose expected deviation of a returned number
 * passes 10 %, and one when the map has little data near the request. */
static void gm_model_warnings(const gm_request *req, const gm_cal_estimate *est, gm_buf *b,
                              size_t *n_written)
{
    const gm_scene *s = req->scene;
    char w[GM_WARNING_SIZE];
    int sparse = 0;
    size_t named = 0, more = 0;
    for (size_t k = 0; k < s->mix->n; k++) {
        if (!est[k].available)
            continue;
        /* a kinetic tracer's estimate is its own statistics, not the map's */
        int kinetic = s->tracer_error != NULL && isfinite(s->tracer_error[3 * k]);
        sparse |= !kinetic && est[k].neighbours < GM_MODEL_FEW_NEIGHBOURS;
        size_t used = 0;
        for (int q = 0; q < GM_CAL_QUANTITIES; q++) {
            double v = est[k].value[q];
            if (!(v > GM_MODEL_WARN_DEVIATION) || !gm_returns(req->endpoint, q))
                continue;
            int wn =
                snprintf(w + used, sizeof w - used, "%s%s %.0f %% (+- %.0f %%)", used ? ", " : "",
                         gm_cal_words[q], 100 * v, 100 * est[k].uncertainty[q]);
            if (wn < 0 || (size_t)wn >= sizeof w - used)
                break;
            used += (size_t)wn;
        }
        if (used == 0)
            continue;
        if (named == GM_MODEL_WARN_SPECIES) {
            more++;
            continue;
        }
        named++;
        /* the map measures the simulation after its warm-up: a check of an
         * HCS answer starts there too */
        char how[64] = "a \"simulation\" object";
        if (s->start == GM_START_HCS && gm_cal_warmup > 0)
            snprintf(how, sizeof how, "\"simulation\":{\"warmup\":%d}", gm_cal_warmup);
        /* a heavy tracer relaxes slowly and its own collisions count in
         * the warm-up (docs/theory.md 6.11) */
        if (s->tracer_error != NULL && isfinite(s->tracer_error[3 * k]))
            snprintf(how, sizeof how, "\"simulation\":{\"warmup\":%d}", GM_TRACER_CHECK_WARMUP);
        char line[GM_WARNING_SIZE + 256 + sizeof how];
        snprintf(line, sizeof line,
                 "species \"%s\" is expected to deviate from the simulation by %s (the %s "
                 "model, meta.model); check with /v1/simulate (the same request with %s "
                 "added)%s",
                 gm_request_name(req, k), w, s->model == GM_MODEL_EXTENDED ? "extended" : "paper's",
                 how,
                 s->model == GM_MODEL_EXTENDED ? ""
                                               : ", or try the extended model (\"model\" "
                                                 "set to \"extended\")");
        if (*n_written > 0)
            gm_buf_putc(b, ',');
        gm_json_put_string(b, line);
        (*n_written)++;
    }
    if (more > 0) {
        char line[160];
        snprintf(line, sizeof line,
                 "%zu more species are expected to deviate from the simulation by more than "
                 "10 %% (meta.model.species)",
                 more);
        if (*n_written > 0)
            gm_buf_putc(b, ',');
        gm_json_put_string(b, line);
        (*n_written)++;
    }
    if (sparse) {
        if (*n_written > 0)
            gm_buf_putc(b, ',');
        gm_json_put_string(b, "the calibration map holds few simulations near this mixture: "
                              "meta.model.expected_deviation is an extrapolation; check with "
                              "/v1/simulate");
        (*n_written)++;
    }
}

static void gm_render_meta(const gm_request *req, gm_buf *b)
{
    const gm_scene *s = req->scene;
    gm_buf_puts(b, "\"meta\":{\"version\":");
    gm_json_put_string(b, GM_VERSION);
    gm_json_put_key(b, "endpoint", 0);
    gm_json_put_string(b, gm_endpoint_name(req->endpoint));
    gm_json_put_key(b, "method", 0);
    gm_json_put_string(b, s->method);
    gm_json_put_key(b, "start", 0);
    gm_json_put_string(b, gm_start_name(s->start));
    gm_json_put_key(b, "pair_correlation", 0);
    gm_json_put_string(b, gm_g2_name(s->mix->pair_correlation));
    gm_json_put_key(b, "packing_fraction", 0);
    gm_json_put_double(b, s->mix->packing_fraction);
    gm_json_put_key(b, "tolerance", 0);
    gm_json_put_double(b, s->tolerance);
    gm_json_put_key(b, "error_estimate", 0);
    gm_json_put_double(b, s->error_estimate);
    gm_json_put_key(b, "hcs", 0);
    if (s->start == GM_START_HCS) {
        gm_buf_puts(b, "{\"iterations\":");
        gm_json_put_long(b, s->hcs_iterations);
        gm_json_put_key(b, "residual", 0);
        gm_json_put_double(b, s->hcs_residual);
        gm_json_put_key(b, "relaxation_time", 0);
        gm_json_put_double(b, s->relaxation_time);
        if (s->model == GM_MODEL_EXTENDED) {
            gm_json_put_key(b, "closure", 0);
            gm_json_put_string(b, hcs_closure_name(s->hcs_state));
            if (s->kinetic_error != NULL) { /* scene_kinetic.h */
                gm_json_put_key(b, "temperatures", 0);
                gm_json_put_string(b, "kinetic_iterate");
                /* which species' temperatures are the iterate's (the rest
                 * keep the closure's) */
                gm_json_put_key(b, "iterated_species", 0);
                gm_buf_putc(b, '[');
                int first = 1;
                for (size_t k = 0; k < s->mix->n; k++)
                    if (isfinite(s->kinetic_error[2 * k])) {
                        if (!first)
                            gm_buf_putc(b, ',');
                        gm_json_put_string(b, gm_request_name(req, k));
                        first = 0;
                    }
                gm_buf_putc(b, ']');
            }
            if (s->tracer_error != NULL) { /* tracers from their own kinetic equation */
                gm_json_put_key(b, "tracers", 0);
                gm_json_put_string(b, "kinetic_monte_carlo");
            }
        }
        gm_buf_putc(b, '}');
    } else {
        gm_buf_puts(b, "null");
    }
    if (s->method != NULL && strcmp(s->method, "ode") == 0) {
        gm_json_put_key(b, "ode_steps", 0);
        gm_json_put_long(b, s->ode_steps);
    }
    gm_cal_estimate est_small[8];
    double groups_small[8 * GM_CAL_GROUPS];
    size_t n_sp = s->mix->n;
    gm_cal_estimate *est = n_sp <= 8 ? est_small : malloc(n_sp * sizeof *est);
    double *groups = n_sp <= 8 ? groups_small : malloc(n_sp * GM_CAL_GROUPS * sizeof *groups);
    if (est != NULL && groups != NULL) {
        gm_model_estimates(s, est, groups);
        gm_render_model(req, est, groups, b);
    } else {
        b->status = GM_BUF_NOMEM;
    }
    gm_json_put_key(b, "warnings", 0);
    gm_buf_putc(b, '[');
    size_t n = 0;
    for (size_t i = 0; i < req->n_warnings; i++, n++) {
        if (n > 0)
            gm_buf_putc(b, ',');
        gm_json_put_string(b, req->warnings[i]);
    }
    size_t nw = s->n_warnings < GM_MAX_WARNINGS ? s->n_warnings : GM_MAX_WARNINGS;
    for (size_t i = 0; i < nw; i++, n++) {
        if (n > 0)
            gm_buf_putc(b, ',');
        gm_json_put_string_n(b, s->warnings[i], strnlen(s->warnings[i], GM_WARNING_SIZE));
    }
    if (est != NULL && groups != NULL)
        gm_model_warnings(req, est, b, &n);
    if (est != est_small)
        free(est);
    if (groups != groups_small)
        free(groups);
    gm_buf_puts(b, "]}");
}

int gm_render_json(const gm_request *req, gm_buf *b)
{
    const gm_scene *s = req->scene;
    gm_buf_puts(b, "{\"species\":[");
    for (size_t k = 0; k < s->mix->n; k++) {
        if (k > 0)
            gm_buf_putc(b, ',');
        gm_render_species(req, k, b);
        if (b->status != GM_BUF_OK)
            return b->status;
    }
    gm_buf_putc(b, ']');
    gm_json_put_key(b, "cooling_rate", 0);
    gm_json_put_double(b, s->cooling_rate);
    gm_json_put_key(b, "tau0", 0);
    gm_json_put_double(b, s->tau0);
    if (req->has_times || (s->want & GM_WANT_MSD)) {
        gm_json_put_key(b, "times", 0);
        gm_json_put_doubles(b, s->times, s->n_times, 1);
    }
    if (s->want & GM_WANT_MSD) {
        gm_json_put_key(b, "msd_total", 0);
        gm_json_put_doubles(b, s->msd_total, s->n_times, 1);
    }
    gm_buf_putc(b, ',');
    gm_render_meta(req, b);
    return gm_buf_putc(b, '}');
}

/* ---- CSV -------------------------------------------------------------- */

/* A series' value at index, NAN (an empty cell) for an absent series. */
static double series_at(const double *series, size_t index)
{
    return series != NULL ? series[index] : NAN;
}

int gm_render_csv(const gm_request *req, gm_buf *b)
{
    const gm_scene *s = req->scene;
    size_t n = s->mix->n, nt = s->n_times;
    const int *rot = s->mix->rotates;
    gm_buf_putc(b, 't');
    for (size_t k = 0; k < n; k++) {
        const char *name = gm_request_name(req, k);
        if (s->want & GM_WANT_TEMPERATURE_SERIES) {
            gm_csv_column(b, "T_tr", name);
            if (rot[k])
                gm_csv_column(b, "T_rot", name);
        } else if (s->want & GM_WANT_DIFFUSION_SERIES) {
            gm_csv_column(b, "tau_v", name);
            gm_csv_column(b, "D", name);
        } else if (s->want & GM_WANT_MSD) {
            gm_csv_column(b, "msd", name);
        }
    }
    if (s->want & GM_WANT_MSD)
        gm_buf_puts(b, ",msd_total");
    for (size_t j = 0; j < nt; j++) {
        gm_buf_putc(b, '\n');
        char tmp[GM_DOUBLE_BUF_SIZE];
        if (isfinite(s->times[j]))
            gm_buf_append(b, tmp, gm_write_double(tmp, s->times[j]));
        for (size_t k = 0; k < n; k++) {
            size_t at = k * nt + j;
            if (s->want & GM_WANT_TEMPERATURE_SERIES) {
                gm_csv_number(b, series_at(s->T_tr_series, at));
                if (rot[k])
                    gm_csv_number(b, series_at(s->T_rot_series, at));
            } else if (s->want & GM_WANT_DIFFUSION_SERIES) {
                gm_csv_number(b, series_at(s->tau_v_series, at));
                gm_csv_number(b, series_at(s->D_series, at));
            } else if (s->want & GM_WANT_MSD) {
                gm_csv_number(b, series_at(s->msd, at));
            }
        }
        if (s->want & GM_WANT_MSD)
            gm_csv_number(b, series_at(s->msd_total, j));
        if (b->status != GM_BUF_OK)
            return b->status;
    }
    return b->status;
}
