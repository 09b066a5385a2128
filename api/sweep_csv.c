/* The pieces a sweep writes for its points: the CSV table (header, rows)
 * and the opening of a point's JSON (sweep_impl.h). */
#include "sweep_impl.h"

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "buf.h"
#include "core/dsmc.h"
#include "core/limits.h"
#include "core/scene.h"
#include "csv.h"
#include "json_pointer.h"
#include "json_write.h"
#include "loggrid.h"
#include "members.h"
#include "numwriter.h"
#include "pipeline.h"
#include "problem.h"
#include "render.h"
#include "request.h"
#include "shard.h"
#include "simulate.h"

/* ---- output pieces -------------------------------------------------------- */

void gm_put_axes(const gm_sweep *sw, gm_buf *b)
{
    gm_buf_puts(b, "{\"axes\":[");
    for (size_t i = 0; i < sw->n_axes; i++) {
        if (i > 0)
            gm_buf_putc(b, ',');
        gm_buf_puts(b, "{\"path\":");
        gm_json_put_string(b, sw->axes[i].path);
        gm_json_put_key(b, "values", 0);
        gm_json_put_doubles(b, sw->axes[i].values, sw->axes[i].n, 1);
        gm_buf_putc(b, '}');
    }
    gm_buf_putc(b, ']');
}

/* Species k's name as the base gives it (default "k+1"). */
static void gm_base_name(const gm_sweep *sw, size_t k, char *out, size_t size)
{
    const cJSON *sp = cJSON_GetObjectItemCaseSensitive(sw->base, "species");
    const cJSON *name = cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(sp, (int)k), "name");
    if (cJSON_IsString(name))
        snprintf(out, size, "%s", name->valuestring);
    else
        snprintf(out, size, "%zu", k + 1);
}

/* The simulation's columns of a simulate sweep, per species after the
 * theory's msd: the series of the "simulation" member of the response. */
static const char *const gm_sim_columns[] = {"sim_T_tr",      "sim_T_tr_err", "sim_T_rot",
                                             "sim_T_rot_err", "sim_msd",      "sim_msd_err",
                                             "sim_vacf",      "sim_vacf_err"};

void gm_csv_header(gm_sweep *sw, gm_buf *b)
{
    for (size_t i = 0; i < sw->n_axes; i++) {
        if (i > 0)
            gm_buf_putc(b, ',');
        gm_csv_text(b, sw->axes[i].path);
    }
    gm_buf_puts(b, ",status");
    size_t mid = 0;
    if (!sw->has_times) {
        gm_buf_puts(b, ",cooling_rate,tau0");
        mid += 2;
    } else {
        gm_buf_puts(b, ",t");
        mid += 1;
    }
    for (size_t k = 0; k < sw->n_species; k++) {
        char name[GM_API_NAME_MAX + 1];
        gm_base_name(sw, k, name, sizeof name);
        if (!sw->has_times) {
            static const char *const cols[] = {
                "T_tr", "T_rot", "cooling_rate_tr", "cooling_rate_rot", "tau_v", "D"};
            for (size_t c = 0; c < GM_COUNT(cols); c++)
                gm_csv_column(b, cols[c], name);
            mid += GM_COUNT(cols);
        } else if (sw->endpoint == GM_ENDPOINT_TEMPERATURES) {
            gm_csv_column(b, "T_tr", name);
            gm_csv_column(b, "T_rot", name);
            mid += 2;
        } else if (sw->endpoint == GM_ENDPOINT_DIFFUSION) {
            gm_csv_column(b, "tau_v", name);
            gm_csv_column(b, "D", name);
            mid += 2;
        } else {
            gm_csv_column(b, "msd", name);
            mid += 1;
            if (sw->endpoint == GM_ENDPOINT_SIMULATE) {
                for (size_t c = 0; c < GM_COUNT(gm_sim_columns); c++)
                    gm_csv_column(b, gm_sim_columns[c], name);
                mid += GM_COUNT(gm_sim_columns);
            }
        }
    }
    if (sw->has_times &&
        (sw->endpoint == GM_ENDPOINT_MSD || sw->endpoint == GM_ENDPOINT_SIMULATE)) {
        gm_buf_puts(b, ",msd_total");
        mid += 1;
    }
    gm_buf_puts(b, ",error\n");
    sw->csv_mid = mid;
}

/* The CSV cells that start every row of a point: its axis values. */
void gm_csv_row_start(const gm_sweep *sw, const double *values, int status, gm_buf *b)
{
    char tmp[GM_DOUBLE_BUF_SIZE];
    for (size_t i = 0; i < sw->n_axes; i++) {
        if (i > 0)
            gm_buf_putc(b, ',');
        gm_buf_append(b, tmp, gm_write_double(tmp, values[i]));
    }
    gm_buf_putc(b, ',');
    gm_json_put_long(b, status);
}

/* The rows of a solved point. */
void gm_csv_point(const gm_sweep *sw, const double *values, const gm_request *req,
                  const gm_dsmc_result *res, gm_buf *b)
{
    const gm_scene *s = req->scene;
    const int *rot = s->mix->rotates;
    size_t n = s->mix->n, nt = s->n_times;
    if (!sw->has_times) {
        gm_csv_row_start(sw, values, 200, b);
        gm_csv_number(b, s->cooling_rate);
        gm_csv_number(b, s->tau0);
        for (size_t k = 0; k < n && k < sw->n_species; k++) {
            gm_csv_number(b, s->T_tr[k]);
            gm_csv_number(b, rot[k] ? s->T_rot[k] : NAN);
            gm_csv_number(b, s->cooling_rate_tr[k]);
            gm_csv_number(b, rot[k] ? s->cooling_rate_rot[k] : NAN);
            gm_csv_number(b, s->tau_v[k]);
            gm_csv_number(b, s->D[k]);
        }
        gm_buf_puts(b, ",\n");
        return;
    }
    for (size_t j = 0; j < nt; j++) {
        gm_csv_row_start(sw, values, 200, b);
        gm_csv_number(b, s->times[j]);
        for (size_t k = 0; k < n && k < sw->n_species; k++) {
            size_t at = k * nt + j;
            if (sw->endpoint == GM_ENDPOINT_TEMPERATURES) {
                gm_csv_number(b, s->T_tr_series ? s->T_tr_series[at] : NAN);
                gm_csv_number(b, s->T_rot_series && rot[k] ? s->T_rot_series[at] : NAN);
            } else if (sw->endpoint == GM_ENDPOINT_DIFFUSION) {
                gm_csv_number(b, s->tau_v_series ? s->tau_v_series[at] : NAN);
                gm_csv_number(b, s->D_series ? s->D_series[at] : NAN);
            } else {
                gm_csv_number(b, s->msd ? s->msd[at] : NAN);
            }
            if (sw->endpoint == GM_ENDPOINT_SIMULATE && res != NULL && res->n_times == nt) {
                const double *series[] = {res->T_tr, res->T_tr_err, res->T_rot, res->T_rot_err,
                                          res->msd,  res->msd_err,  res->vacf,  res->vacf_err};
                for (size_t c = 0; c < GM_COUNT(series); c++)
                    gm_csv_number(b, series[c][at]);
            }
        }
        if (sw->endpoint == GM_ENDPOINT_MSD || sw->endpoint == GM_ENDPOINT_SIMULATE)
            gm_csv_number(b, s->msd_total ? s->msd_total[j] : NAN);
        gm_buf_puts(b, ",\n");
        if (b->status != GM_BUF_OK)
            return;
    }
}

/* The one row of a failed point: status, empty cells, the detail. */
void gm_csv_failed(const gm_sweep *sw, const double *values, const gm_problem *p, gm_buf *b)
{
    gm_csv_row_start(sw, values, p->status, b);
    for (size_t c = 0; c < sw->csv_mid; c++)
        gm_buf_putc(b, ',');
    gm_buf_putc(b, ',');
    gm_csv_text(b, p->detail);
    gm_buf_putc(b, '\n');
}

/* Opens a point object: {"index":[...],"values":[...], */
void gm_point_open(const gm_sweep *sw, const size_t *index, const double *values, gm_buf *b)
{
    gm_buf_puts(b, "{\"index\":[");
    for (size_t i = 0; i < sw->n_axes; i++) {
        if (i > 0)
            gm_buf_putc(b, ',');
        gm_json_put_long(b, (long)index[i]);
    }
    gm_buf_puts(b, "],\"values\":");
    gm_json_put_doubles(b, values, sw->n_axes, 1);
}
