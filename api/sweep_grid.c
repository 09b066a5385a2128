/* A sweep's axes: each a path into the base and its values, given or a
 * grid (sweep_impl.h). */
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

static const char *const gm_axis_fields[] = {"path", "values", "from", "to", "points", "spacing"};
enum { AX_PATH, AX_VALUES, AX_FROM, AX_TO, AX_POINTS, AX_SPACING };

/* ---- parsing ------------------------------------------------------------ */

/* Reads "values": an array of 1..GM_SWEEP_MAX_POINTS finite numbers. */
static void gm_axis_values(gm_axis *ax, const cJSON *arr, const char *at, gm_problem *p)
{
    char ptr[64];
    snprintf(ptr, sizeof ptr, "%s/values", at);
    if (!cJSON_IsArray(arr)) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, ptr, "must be an array of numbers, got %s",
                       gm_json_type_name(arr));
        return;
    }
    size_t n = (size_t)cJSON_GetArraySize(arr);
    if (n == 0 || n > GM_SWEEP_MAX_POINTS) {
        gm_problem_add(p, GM_PROBLEM_VALUE, ptr, "must hold 1 to %d values, got %zu",
                       GM_SWEEP_MAX_POINTS, n);
        return;
    }
    double *v = malloc(n * sizeof *v);
    if (v == NULL) {
        p->nomem = 1;
        return;
    }
    size_t before = gm_problem_count(p), j = 0;
    const cJSON *el;
    cJSON_ArrayForEach (el, arr) {
        char eptr[96];
        snprintf(eptr, sizeof eptr, "%s/%zu", ptr, j);
        gm_json_number(el, eptr, "a number", p, &v[j]);
        j++;
    }
    if (gm_problem_count(p) != before) {
        free(v);
        return;
    }
    ax->values = v;
    ax->n = n;
}

/* Reads a grid {from, to, points, spacing}: the endpoints are exact, a log
 * grid is from * exp(j ln(to/from) / (points - 1)), decades exact
 * (api/loggrid.h); from > to runs down. */
static void gm_axis_grid(gm_axis *ax, const cJSON *const *f, const char *at, gm_problem *p)
{
    char ptr[64], b1[GM_DOUBLE_BUF_SIZE], b2[GM_DOUBLE_BUF_SIZE];
    double from = 0, to = 0, points = 0;
    int ok = 1;
    snprintf(ptr, sizeof ptr, "%s/from", at);
    if (f[AX_FROM] == NULL) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, ptr,
                       "is required: the first value (or give "
                       "\"values\")");
        ok = 0;
    } else {
        ok &= gm_json_number(f[AX_FROM], ptr, "a number", p, &from);
    }
    snprintf(ptr, sizeof ptr, "%s/to", at);
    if (f[AX_TO] == NULL) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, ptr, "is required: the last value");
        ok = 0;
    } else {
        ok &= gm_json_number(f[AX_TO], ptr, "a number", p, &to);
    }
    snprintf(ptr, sizeof ptr, "%s/points", at);
    if (f[AX_POINTS] == NULL) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, ptr, "is required: an integer from 1 to %d",
                       GM_SWEEP_MAX_POINTS);
        ok = 0;
    } else if (gm_json_number(f[AX_POINTS], ptr, "an integer", p, &points)) {
        if (points != floor(points) || points < 1 || points > GM_SWEEP_MAX_POINTS) {
            gm_problem_add(p, GM_PROBLEM_VALUE, ptr, "must be an integer from 1 to %d, got %s",
                           GM_SWEEP_MAX_POINTS, (gm_write_double(b1, points), b1));
            ok = 0;
        }
    } else {
        ok = 0;
    }
    int log_spacing = 0;
    snprintf(ptr, sizeof ptr, "%s/spacing", at);
    if (f[AX_SPACING] != NULL) {
        const cJSON *sp = f[AX_SPACING];
        if (!cJSON_IsString(sp)) {
            gm_problem_add(p, GM_PROBLEM_SHAPE, ptr, "must be \"linear\" or \"log\", got %s",
                           gm_json_type_name(sp));
            ok = 0;
        } else if (strcmp(sp->valuestring, "log") == 0) {
            log_spacing = 1;
        } else if (strcmp(sp->valuestring, "linear") != 0) {
            gm_problem_add(p, GM_PROBLEM_VALUE, ptr, "must be \"linear\" or \"log\", got \"%.*s\"",
                           (int)gm_utf8_prefix(sp->valuestring, strlen(sp->valuestring), 48),
                           sp->valuestring);
            ok = 0;
        }
    }
    if (!ok)
        return;
    if (log_spacing && !(from > 0 && to > 0)) {
        snprintf(ptr, sizeof ptr, "%s/%s", at, from > 0 ? "to" : "from");
        gm_problem_add(p, GM_PROBLEM_VALUE, ptr,
                       "must be > 0 for \"spacing\": \"log\", got %s (use \"linear\")",
                       (gm_write_double(b1, from > 0 ? to : from), b1));
        return;
    }
    if (points == 1 && from != to) {
        snprintf(ptr, sizeof ptr, "%s/points", at);
        gm_problem_add(p, GM_PROBLEM_VALUE, ptr,
                       "must be > 1 when from (%s) != to (%s); one point needs from == to",
                       (gm_write_double(b1, from), b1), (gm_write_double(b2, to), b2));
        return;
    }
    size_t n = (size_t)points;
    double *v = malloc(n * sizeof *v);
    if (v == NULL) {
        p->nomem = 1;
        return;
    }
    v[0] = from;
    double last = (double)(n - 1);
    for (size_t j = 1; j + 1 < n; j++) {
        double x = (double)j / last;
        v[j] = log_spacing ? gm_log_grid_point(from, to, j, n - 1) : from + (to - from) * x;
    }
    if (n > 1)
        v[n - 1] = to;
    ax->values = v;
    ax->n = n;
}

/* Reads axis i: its path (resolved to a number in the base) and values. */
void gm_parse_axis(gm_sweep *sw, const cJSON *obj, size_t i, gm_problem *p)
{
    char at[32], ptr[64];
    snprintf(at, sizeof at, "/axes/%zu", i);
    if (!cJSON_IsObject(obj)) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, at,
                       "must be an object {\"path\", \"values\"} or {\"path\", \"from\", \"to\", "
                       "\"points\", \"spacing\"}, got %s",
                       gm_json_type_name(obj));
        return;
    }
    const cJSON *f[GM_COUNT(gm_axis_fields)];
    gm_members_collect(obj, at, gm_axis_fields, GM_COUNT(gm_axis_fields), f, p);
    gm_axis *ax = &sw->axes[i];

    snprintf(ptr, sizeof ptr, "%s/path", at);
    if (f[AX_PATH] == NULL) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, ptr,
                       "is required: a JSON Pointer to a number in base, such as "
                       "\"/restitution/tangential\" or \"/species/1/mass\"");
    } else if (!cJSON_IsString(f[AX_PATH])) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, ptr, "must be a string (a JSON Pointer), got %s",
                       gm_json_type_name(f[AX_PATH]));
    } else {
        const char *path = f[AX_PATH]->valuestring;
        size_t len = strlen(path);
        char why[200];
        cJSON *target = NULL;
        if (len > GM_SWEEP_PATH_MAX) {
            gm_problem_add(p, GM_PROBLEM_VALUE, ptr, "is %zu bytes long; at most %d allowed", len,
                           GM_SWEEP_PATH_MAX);
        } else if (sw->base != NULL) {
            target = gm_json_pointer_get(sw->base, path, why, sizeof why);
            if (target == NULL)
                gm_problem_add(p, GM_PROBLEM_VALUE, ptr, "%s", why);
            else if (!cJSON_IsNumber(target))
                gm_problem_add(p, GM_PROBLEM_VALUE, ptr,
                               "must point at a number in the base, but \"%.*s\" is %s there",
                               (int)gm_utf8_prefix(path, len, 80), path, gm_json_type_name(target));
            else
                ax->target = target;
        }
        for (size_t j = 0; j < i && ax->target != NULL; j++) {
            if (sw->axes[j].target == ax->target) {
                gm_problem_add(p, GM_PROBLEM_VALUE, ptr,
                               "names the same number as /axes/%zu/path; each axis needs its own",
                               j);
                ax->target = NULL;
            }
        }
        ax->path = malloc(len + 1);
        if (ax->path == NULL)
            p->nomem = 1;
        else
            memcpy(ax->path, path, len + 1);
    }

    int grid =
        f[AX_FROM] != NULL || f[AX_TO] != NULL || f[AX_POINTS] != NULL || f[AX_SPACING] != NULL;
    if (f[AX_VALUES] != NULL && grid) {
        gm_problem_add(p, GM_PROBLEM_SHAPE, at,
                       "give either \"values\" or \"from\", \"to\", \"points\" (and "
                       "\"spacing\"), not both");
    } else if (f[AX_VALUES] != NULL) {
        gm_axis_values(ax, f[AX_VALUES], at, p);
    } else if (grid) {
        gm_axis_grid(ax, f, at, p);
    } else {
        snprintf(ptr, sizeof ptr, "%s/values", at);
        gm_problem_add(p, GM_PROBLEM_SHAPE, ptr,
                       "is required: an array of numbers, or give \"from\", \"to\", \"points\"");
    }
}

/* Number of times the base asks for (0 without "times"); an axis on
 * /times/points counts with its largest value. */
double gm_base_times(const gm_sweep *sw)
{
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(sw->base, "times");
    if (cJSON_IsArray(t))
        return cJSON_GetArraySize(t);
    if (!cJSON_IsObject(t))
        return 0;
    const cJSON *pts = cJSON_GetObjectItemCaseSensitive(t, "points");
    double n = cJSON_IsNumber(pts) ? pts->valuedouble : 1;
    for (size_t i = 0; i < sw->n_axes; i++) {
        if (sw->axes[i].target != pts || pts == NULL)
            continue;
        for (size_t j = 0; j < sw->axes[i].n; j++)
            n = fmax(n, sw->axes[i].values[j]);
    }
    return isfinite(n) && n > 0 ? fmin(n, GM_MAX_TIMES) : 0;
}

/* Refuses (422 at /axes) a sweep whose output the base already says would
 * pass the ceiling: about 25 bytes a number, plus names and meta. */
void gm_check_size(gm_sweep *sw, size_t n_points, gm_problem *p)
{
    double nt = gm_base_times(sw), ns = (double)sw->n_species;
    double per_time = sw->endpoint == GM_ENDPOINT_MSD        ? ns + 2
                      : sw->endpoint == GM_ENDPOINT_SIMULATE ? 9 * ns + 2
                                                             : 2 * ns + 1;
    double per_point = 25.0 * (nt * per_time + 6 * ns) + 120 * ns + 800;
    double total = per_point * (double)n_points;
    sw->expected_bytes = total;
    if (total > (double)(GM_SWEEP_MAX_BYTES - GM_SWEEP_TRAILER_RESERVE))
        gm_problem_add(p, GM_PROBLEM_VALUE, "/axes",
                       "the sweep would return about %.0f MiB (%zu points of about %.0f kB), "
                       "more than the %zu MiB a response may hold; ask for fewer points or "
                       "fewer times",
                       total / 1048576.0, n_points, per_point / 1000.0, GM_SWEEP_MAX_BYTES >> 20);
}

/* Reads what the base says about species (count, for continuation and the
 * CSV header) and times. */
int gm_base_shape(gm_sweep *sw)
{
    const cJSON *sp = cJSON_GetObjectItemCaseSensitive(sw->base, "species");
    size_t n = cJSON_IsArray(sp) ? (size_t)cJSON_GetArraySize(sp) : 0;
    sw->n_species = n <= GM_MAX_SPECIES ? n : 0;
    sw->has_times = cJSON_GetObjectItemCaseSensitive(sw->base, "times") != NULL;
    if (sw->n_species == 0)
        return 0;
    double *block = malloc(4 * sw->n_species * sizeof *block);
    if (block == NULL)
        return -1;
    sw->prev_T_tr = block;
    sw->prev_T_rot = block + sw->n_species;
    sw->row_T_tr = block + 2 * sw->n_species;
    sw->row_T_rot = block + 3 * sw->n_species;
    return 0;
}
