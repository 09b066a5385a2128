/* Sweeps (see sweep.h): parse and check the grid, then run every point
 * through the single-request path (run.h) and write the output piece by
 * piece. */
#include "sweep.h"

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "buf.h"
#include "csv.h"
#include "core/dsmc.h"
#include "core/limits.h"
#include "core/scene.h"
#include "json_write.h"
#include "loggrid.h"
#include "members.h"
#include "numwriter.h"
#include "problem.h"
#include "render.h"
#include "request.h"
#include "pipeline.h"
#include "shard.h"
#include "simulate.h"

#ifndef GM_VERSION
#define GM_VERSION "unknown"
#endif

#define GM_COUNT(a) (sizeof(a) / sizeof((a)[0]))

/* Room kept below GM_SWEEP_MAX_BYTES for the closing piece (meta). */
#define GM_SWEEP_TRAILER_RESERVE 4096

/* Longest axis path accepted, in bytes. */
#define GM_SWEEP_PATH_MAX 256

static const char gm_type_ndjson[] = "application/x-ndjson";

static const char *const gm_sweep_fields[] = {"endpoint", "base", "axes", "continuation"};
enum { SW_ENDPOINT, SW_BASE, SW_AXES, SW_CONTINUATION };

static const char *const gm_axis_fields[] = {"path", "values", "from", "to", "points", "spacing"};
enum { AX_PATH, AX_VALUES, AX_FROM, AX_TO, AX_POINTS, AX_SPACING };

typedef struct gm_axis {
    char *path;     /* owned copy of the pointer */
    double *values; /* owned */
    size_t n;
    cJSON *target; /* the number in the base that this axis sets (borrowed) */
} gm_axis;

struct gm_sweep {
    cJSON *root; /* the parsed body (owned); base lives inside it */
    cJSON *base;
    gm_endpoint endpoint;
    gm_format format;
    int continuation;
    gm_axis axes[GM_SWEEP_MAX_AXES];
    size_t n_axes;
    double budget;           /* seconds */
    double deadline;         /* gm_clock_seconds() value */
    double simulate_seconds; /* opts->simulate_seconds (the CLI: no limit) */
    size_t simulate_threads;
    unsigned long long *collisions; /* the caller's collision counter (metrics), or NULL */

    /* a shard (gm_sweep_set_shard): points [first, end) of shard k of n;
     * n = 0: the whole sweep */
    size_t shard_k, shard_n, first, end;
    size_t q; /* the point being written */

    /* from the base, for the CSV header and the continuation arrays */
    size_t n_species; /* 0 when base.species is not a usable array */
    int has_times;

    /* continuation: the HCS of the previous point and of the first point of
     * the previous row; one block of 4 * n_species doubles */
    double *prev_T_tr, *prev_T_rot, *row_T_tr, *row_T_rot;
    int have_prev, have_row;

    size_t sent;   /* bytes emitted */
    int too_large; /* the output ceiling was reached */
    size_t too_large_points;
    size_t csv_mid; /* CSV cells between "status" and "error" */
    gm_sweep_stats stats;
};

/* ---- JSON Pointer (RFC 6901) ------------------------------------------ */

/* Decodes one reference token tok[0..n) (~1 -> '/', ~0 -> '~') into out.
 * Returns 0, or -1 for a '~' not followed by 0 or 1. */
static int gm_pointer_token(const char *tok, size_t n, char *out)
{
    size_t w = 0;
    for (size_t i = 0; i < n; i++) {
        if (tok[i] != '~') {
            out[w++] = tok[i];
            continue;
        }
        if (i + 1 >= n || (tok[i + 1] != '0' && tok[i + 1] != '1'))
            return -1;
        out[w++] = tok[i + 1] == '0' ? '~' : '/';
        i++;
    }
    out[w] = '\0';
    return 0;
}

/* Reads an array index token: "0" or digits without a leading zero.
 * Returns the index, or -1 (not an index, or too large). */
static long gm_pointer_index(const char *tok)
{
    size_t n = strlen(tok);
    if (n == 0 || n > 9 || (n > 1 && tok[0] == '0'))
        return -1;
    long v = 0;
    for (size_t i = 0; i < n; i++) {
        if (tok[i] < '0' || tok[i] > '9')
            return -1;
        v = v * 10 + (tok[i] - '0');
    }
    return v;
}

cJSON *gm_json_pointer_get(cJSON *root, const char *pointer, char *why, size_t why_size)
{
    if (pointer[0] == '\0')
        return root; /* "" is the whole document */
    if (pointer[0] != '/') {
        snprintf(why, why_size, "must start with \"/\" (a JSON Pointer, RFC 6901)");
        return NULL;
    }
    size_t len = strlen(pointer);
    char *tok = malloc(len + 1);
    if (tok == NULL) {
        snprintf(why, why_size, "out of memory");
        return NULL;
    }
    cJSON *cur = root;
    const char *p = pointer + 1;
    for (;;) {
        size_t n = strcspn(p, "/");
        size_t at = (size_t)(p - pointer);
        if (gm_pointer_token(p, n, tok) != 0) {
            snprintf(why, why_size,
                     "has a \"~\" at byte %zu not followed by 0 or 1 (write ~0 for ~, ~1 for /)",
                     at);
            cur = NULL;
            break;
        }
        cJSON *next = NULL;
        if (cJSON_IsObject(cur)) {
            next = cJSON_GetObjectItemCaseSensitive(cur, tok);
            if (next == NULL)
                snprintf(why, why_size, "does not exist in the base: no member \"%.*s\" at %.*s",
                         (int)gm_utf8_prefix(tok, strlen(tok), 48), tok, (int)at,
                         at > 0 ? pointer : "");
        } else if (cJSON_IsArray(cur)) {
            long i = gm_pointer_index(tok);
            int size = cJSON_GetArraySize(cur);
            if (i < 0)
                snprintf(why, why_size,
                         "does not exist in the base: \"%.*s\" is not an array index at %.*s",
                         (int)gm_utf8_prefix(tok, strlen(tok), 48), tok, (int)at,
                         at > 0 ? pointer : "/");
            else if (i >= size)
                snprintf(why, why_size,
                         "does not exist in the base: index %ld is past the end of %.*s "
                         "(%d elements)",
                         i, (int)at, at > 0 ? pointer : "/", size);
            else
                next = cJSON_GetArrayItem(cur, (int)i);
        } else {
            snprintf(why, why_size, "does not exist in the base: %.*s is not an object or array",
                     (int)at, pointer);
        }
        cur = next;
        if (cur == NULL || p[n] == '\0')
            break;
        p += n + 1;
    }
    free(tok);
    return cur;
}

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
static void gm_parse_axis(gm_sweep *sw, const cJSON *obj, size_t i, gm_problem *p)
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
static double gm_base_times(const gm_sweep *sw)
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
static void gm_check_size(gm_sweep *sw, size_t n_points, gm_problem *p)
{
    double nt = gm_base_times(sw), ns = (double)sw->n_species;
    double per_time = sw->endpoint == GM_ENDPOINT_MSD        ? ns + 2
                      : sw->endpoint == GM_ENDPOINT_SIMULATE ? 9 * ns + 2
                                                             : 2 * ns + 1;
    double per_point = 25.0 * (nt * per_time + 6 * ns) + 120 * ns + 800;
    double total = per_point * (double)n_points;
    if (total > (double)(GM_SWEEP_MAX_BYTES - GM_SWEEP_TRAILER_RESERVE))
        gm_problem_add(p, GM_PROBLEM_VALUE, "/axes",
                       "the sweep would return about %.0f MiB (%zu points of about %.0f kB), "
                       "more than the %zu MiB a response may hold; ask for fewer points or "
                       "fewer times",
                       total / 1048576.0, n_points, per_point / 1000.0, GM_SWEEP_MAX_BYTES >> 20);
}

/* Reads what the base says about species (count, for continuation and the
 * CSV header) and times. */
static int gm_base_shape(gm_sweep *sw)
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

void gm_sweep_free(gm_sweep *sw)
{
    if (sw == NULL)
        return;
    for (size_t i = 0; i < GM_SWEEP_MAX_AXES; i++) {
        free(sw->axes[i].path);
        free(sw->axes[i].values);
    }
    free(sw->prev_T_tr);
    cJSON_Delete(sw->root);
    free(sw);
}

gm_sweep *gm_sweep_open(const char *body, size_t length, const gm_api_options *opts,
                        gm_api_reply *reply)
{
    memset(reply, 0, sizeof *reply);
    gm_problem p;
    gm_problem_init(&p);
    gm_sweep *sw = calloc(1, sizeof *sw);
    if (sw == NULL) {
        gm_api_problem_reply(reply, 503, "out-of-memory", "Out of memory",
                             "the server ran out of memory while reading the request");
        return NULL;
    }
    sw->format = opts != NULL ? opts->format : GM_FORMAT_JSON;
    sw->budget = opts != NULL && opts->compute_seconds > 0 ? opts->compute_seconds
                                                           : GM_DEFAULT_DEADLINE_SECONDS;
    sw->deadline = gm_clock_seconds() + sw->budget;
    sw->simulate_seconds = opts != NULL ? opts->simulate_seconds : 0;
    sw->simulate_threads = opts != NULL ? opts->simulate_threads : 0;
    sw->collisions = opts != NULL ? opts->collisions : NULL;
    sw->continuation = 1;
    sw->root = gm_request_read_json(body != NULL ? body : "", body != NULL ? length : 0, &p);
    if (sw->root == NULL)
        goto fail;
    if (!cJSON_IsObject(sw->root)) {
        gm_problem_add(&p, GM_PROBLEM_SHAPE, "",
                       "the sweep request must be a JSON object {\"endpoint\", \"base\", "
                       "\"axes\"}, got %s",
                       gm_json_type_name(sw->root));
        goto conclude;
    }
    const cJSON *f[GM_COUNT(gm_sweep_fields)];
    gm_members_collect(sw->root, "", gm_sweep_fields, GM_COUNT(gm_sweep_fields), f, &p);

    const char *endpoints = "\"temperatures\", \"diffusion\", \"msd\" or \"simulate\"";
    if (f[SW_ENDPOINT] == NULL) {
        gm_problem_add(&p, GM_PROBLEM_SHAPE, "/endpoint", "is required: %s", endpoints);
    } else if (!cJSON_IsString(f[SW_ENDPOINT])) {
        gm_problem_add(&p, GM_PROBLEM_SHAPE, "/endpoint", "must be %s, got %s", endpoints,
                       gm_json_type_name(f[SW_ENDPOINT]));
    } else {
        int e = gm_endpoint_from_name(f[SW_ENDPOINT]->valuestring);
        if (e == GM_ENDPOINT_TEMPERATURES || e == GM_ENDPOINT_DIFFUSION || e == GM_ENDPOINT_MSD ||
            e == GM_ENDPOINT_SIMULATE) {
            sw->endpoint = (gm_endpoint)e;
            if (e == GM_ENDPOINT_SIMULATE && sw->simulate_seconds > 0) {
                /* simulations get the caller's simulation budget */
                sw->budget = sw->simulate_seconds;
                sw->deadline = gm_clock_seconds() + sw->budget;
            }
        } else {
            const char *v = f[SW_ENDPOINT]->valuestring;
            gm_problem_add(&p, GM_PROBLEM_VALUE, "/endpoint", "must be %s, got \"%.*s\"", endpoints,
                           (int)gm_utf8_prefix(v, strlen(v), 48), v);
        }
    }
    if (f[SW_CONTINUATION] != NULL) {
        if (cJSON_IsBool(f[SW_CONTINUATION]))
            sw->continuation = cJSON_IsTrue(f[SW_CONTINUATION]);
        else
            gm_problem_add(&p, GM_PROBLEM_SHAPE, "/continuation", "must be true or false, got %s",
                           gm_json_type_name(f[SW_CONTINUATION]));
    }
    if (f[SW_BASE] == NULL) {
        gm_problem_add(&p, GM_PROBLEM_SHAPE, "/base",
                       "is required: the request (as for the endpoint) that the axes vary");
    } else if (!cJSON_IsObject(f[SW_BASE])) {
        gm_problem_add(&p, GM_PROBLEM_SHAPE, "/base", "must be an object (a request), got %s",
                       gm_json_type_name(f[SW_BASE]));
    } else {
        sw->base = (cJSON *)f[SW_BASE];
        if (gm_base_shape(sw) != 0)
            p.nomem = 1;
    }

    const cJSON *axes = f[SW_AXES];
    if (axes == NULL) {
        gm_problem_add(&p, GM_PROBLEM_SHAPE, "/axes",
                       "is required: an array of 1 or 2 axes {\"path\", \"values\"}");
    } else if (!cJSON_IsArray(axes)) {
        gm_problem_add(&p, GM_PROBLEM_SHAPE, "/axes",
                       "must be an array of 1 or 2 axes {\"path\", \"values\"}, got %s",
                       gm_json_type_name(axes));
    } else {
        size_t n = (size_t)cJSON_GetArraySize(axes);
        if (n < 1 || n > GM_SWEEP_MAX_AXES) {
            gm_problem_add(&p, GM_PROBLEM_VALUE, "/axes", "must hold 1 or 2 axes, got %zu", n);
        } else {
            sw->n_axes = n;
            size_t i = 0;
            const cJSON *el;
            cJSON_ArrayForEach (el, axes) {
                gm_parse_axis(sw, el, i++, &p);
            }
        }
    }

    if (gm_problem_count(&p) == 0 && !p.nomem) {
        double points = 1;
        for (size_t i = 0; i < sw->n_axes; i++)
            points *= (double)sw->axes[i].n;
        if (points > GM_SWEEP_MAX_POINTS)
            gm_problem_add(&p, GM_PROBLEM_VALUE, "/axes",
                           "the grid has %.0f points; a sweep may have at most %d", points,
                           GM_SWEEP_MAX_POINTS);
        else
            gm_check_size(sw, (size_t)points, &p);
        sw->stats.points = (size_t)points;
    }

conclude:
    if (!gm_problem_conclude(&p)) {
        gm_problem_free(&p);
        return sw;
    }
fail:
    gm_api_reply_problem(reply, &p);
    gm_problem_free(&p);
    gm_sweep_free(sw);
    return NULL;
}

const char *gm_sweep_content_type(const gm_sweep *sw)
{
    switch (sw->format) {
    case GM_FORMAT_CSV:
        return gm_type_csv;
    case GM_FORMAT_NDJSON:
        return gm_type_ndjson;
    default:
        return gm_type_json;
    }
}

void gm_sweep_get_stats(const gm_sweep *sw, gm_sweep_stats *stats) { *stats = sw->stats; }

/* ---- output pieces -------------------------------------------------------- */

static void gm_put_axes(const gm_sweep *sw, gm_buf *b)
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

static void gm_csv_header(gm_sweep *sw, gm_buf *b)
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
static void gm_csv_row_start(const gm_sweep *sw, const double *values, int status, gm_buf *b)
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
static void gm_csv_point(const gm_sweep *sw, const double *values, const gm_request *req,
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
static void gm_csv_failed(const gm_sweep *sw, const double *values, const gm_problem *p, gm_buf *b)
{
    gm_csv_row_start(sw, values, p->status, b);
    for (size_t c = 0; c < sw->csv_mid; c++)
        gm_buf_putc(b, ',');
    gm_buf_putc(b, ',');
    gm_csv_text(b, p->detail);
    gm_buf_putc(b, '\n');
}

/* Opens a point object: {"index":[...],"values":[...], */
static void gm_point_open(const gm_sweep *sw, const size_t *index, const double *values, gm_buf *b)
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

void gm_sweep_meta_of(const gm_sweep *sw, gm_sweep_meta *m)
{
    memset(m, 0, sizeof *m);
    m->endpoint = sw->endpoint;
    m->format = sw->format;
    m->continuation = sw->continuation;
    m->budget = sw->budget;
    m->stats = sw->stats;
    m->too_large = sw->too_large;
    m->too_large_points = sw->too_large_points;
}

static void gm_put_meta(const gm_sweep *sw, gm_buf *b)
{
    gm_sweep_meta m;
    gm_sweep_meta_of(sw, &m);
    gm_sweep_put_meta(b, &m);
}

int gm_sweep_set_shard(gm_sweep *sw, size_t k, size_t n)
{
    if (n < 1 || k < 1 || k > n)
        return -1;
    sw->shard_k = k;
    sw->shard_n = n;
    sw->first = (size_t)((unsigned long long)sw->stats.points * (k - 1) / n);
    sw->end = (size_t)((unsigned long long)sw->stats.points * k / n);
    return 0;
}

/* ---- running -------------------------------------------------------------- */

/* Hands piece to emit; returns nonzero when the sweep must stop. */
static int gm_sweep_send(gm_sweep *sw, gm_buf *piece, gm_sweep_emit emit, void *ctx)
{
    if (piece->status != GM_BUF_OK)
        return 1; /* out of memory for our own output: nothing sane to send */
    sw->sent += piece->len;
    int stop = emit(ctx, piece->data != NULL ? piece->data : "", piece->len) != 0;
    gm_buf_reset(piece);
    return stop;
}

/* Chooses the HCS starting guess of a point (continuation, see sweep.h). */
static void gm_sweep_guess(gm_sweep *sw, size_t j, size_t i0, gm_api_hint *hint)
{
    hint->n_species = sw->n_species;
    hint->guess_T_tr = hint->guess_T_rot = NULL;
    if (!sw->continuation || sw->n_species == 0)
        return;
    if (sw->n_axes == 2 && j == 0 && i0 > 0 && sw->have_row) {
        /* the first point of a row starts where the previous row started */
        memcpy(sw->prev_T_tr, sw->row_T_tr, sw->n_species * sizeof(double));
        memcpy(sw->prev_T_rot, sw->row_T_rot, sw->n_species * sizeof(double));
        sw->have_prev = 1;
    }
    if (sw->have_prev) {
        hint->guess_T_tr = sw->prev_T_tr;
        hint->guess_T_rot = sw->prev_T_rot;
    }
}

/* Remembers a solved point's HCS for its neighbours. */
static void gm_sweep_remember(gm_sweep *sw, const gm_scene *s, size_t j)
{
    if (s->start != GM_START_HCS || sw->n_species == 0 || s->mix->n != sw->n_species)
        return;
    size_t bytes = sw->n_species * sizeof(double);
    memcpy(sw->prev_T_tr, s->T_tr, bytes);
    memcpy(sw->prev_T_rot, s->T_rot, bytes);
    sw->have_prev = 1;
    if (j == 0) {
        memcpy(sw->row_T_tr, s->T_tr, bytes);
        memcpy(sw->row_T_rot, s->T_rot, bytes);
        sw->have_row = 1;
    }
}

/* Writes a point's piece: its JSON object, NDJSON line or CSV rows, from
 * the solved req (and its rendered body) or from the problem p. */
static void gm_sweep_write(const gm_sweep *sw, const size_t *index, const double *values,
                           int solved, const gm_request *req, const gm_dsmc_result *res,
                           const gm_buf *body, const gm_problem *p, gm_buf *piece)
{
    if (sw->format == GM_FORMAT_CSV) {
        if (solved)
            gm_csv_point(sw, values, req, res, piece);
        else
            gm_csv_failed(sw, values, p, piece);
        return;
    }
    if (sw->format == GM_FORMAT_JSON && sw->q > 0)
        gm_buf_putc(piece, ',');
    gm_point_open(sw, index, values, piece);
    if (solved) {
        gm_buf_puts(piece, ",\"response\":");
        gm_buf_append(piece, body->data, body->len);
    } else {
        gm_buf_puts(piece, ",\"error\":");
        gm_problem_render(p, piece);
    }
    gm_buf_putc(piece, '}');
    if (sw->format == GM_FORMAT_NDJSON)
        gm_buf_putc(piece, '\n');
}

static void gm_too_large_problem(gm_problem *p)
{
    gm_problem_free(p);
    gm_problem_init(p);
    gm_problem_set(p, 422, "sweep-too-large", "Sweep output too large",
                   "the sweep's output reached the %zu MiB ceiling before this point; ask for "
                   "fewer points or fewer times",
                   GM_SWEEP_MAX_BYTES >> 20);
}

/* The theory of a simulate point: a copy of the base (the simulation's
 * options are read from it and removed) through gm_simulate_prepare.
 * Returns 1 with req solved (remembered for continuation), else 0 with p
 * set; so gets the options. */
static int gm_sweep_simulate_theory(gm_sweep *sw, const size_t *index, const gm_api_options *opts,
                                    const gm_api_hint *hint, gm_request *req,
                                    gm_simulate_options *so, gm_problem *p)
{
    cJSON *copy = cJSON_Duplicate(sw->base, 1);
    if (copy == NULL) {
        gm_problem_set(p, 503, "out-of-memory", "Out of memory",
                       "the server ran out of memory for this point");
        return 0;
    }
    int rc = gm_simulate_prepare(copy, opts, hint, req, so, p);
    cJSON_Delete(copy);
    if (rc != 0)
        return 0;
    if (req->scene->start == GM_START_HCS)
        sw->stats.hcs_iterations += req->scene->hcs_iterations;
    gm_sweep_remember(sw, req->scene, index[sw->n_axes - 1]);
    return 1;
}

/* A simulate point: the theory, then the simulation, then (unless CSV)
 * the endpoint's response in body.  Returns 1 when solved. */
static int gm_sweep_simulate(gm_sweep *sw, const size_t *index, gm_api_options *opts,
                             const gm_api_hint *hint, gm_request *req, gm_dsmc_result *res,
                             gm_buf *body, gm_problem *p)
{
    gm_simulate_options so;
    if (!gm_sweep_simulate_theory(sw, index, opts, hint, req, &so, p))
        return 0;
    opts->simulate_seconds = 0; /* the simulation ends with the sweep's deadline */
    opts->simulate_threads = sw->simulate_threads;
    opts->collisions = sw->collisions;
    if (gm_simulate_run(req, &so, opts, res, p) != 0)
        return 0;
    return sw->format == GM_FORMAT_CSV || gm_simulate_render(req, &so, res, body, p) == 0;
}

/* Solves a point before this shard's first one without writing it, so
 * that continuation carries exactly what it carries in the whole sweep
 * (the same guesses in the same order; see gm_sweep_set_shard). */
static void gm_sweep_replay(gm_sweep *sw, const size_t *index)
{
    if (!sw->continuation || gm_clock_seconds() > sw->deadline)
        return;
    gm_problem p;
    gm_problem_init(&p);
    gm_request req;
    memset(&req, 0, sizeof req);
    gm_api_options opts;
    memset(&opts, 0, sizeof opts);
    opts.format = GM_FORMAT_JSON;
    opts.compute_seconds = sw->budget;
    gm_api_hint hint;
    gm_sweep_guess(sw, index[sw->n_axes - 1], index[0], &hint);
    hint.deadline = sw->deadline;
    long iterations = sw->stats.hcs_iterations;
    if (sw->endpoint == GM_ENDPOINT_SIMULATE) {
        gm_simulate_options so;
        gm_sweep_simulate_theory(sw, index, &opts, &hint, &req, &so, &p);
    } else if (gm_api_solve(sw->endpoint, sw->base, &opts, &hint, &req, &p) == 0) {
        gm_sweep_remember(sw, req.scene, index[sw->n_axes - 1]);
    }
    sw->stats.hcs_iterations = iterations; /* counted by the shard that writes it */
    gm_request_free(&req);
    gm_problem_free(&p);
}

/* Computes one point into piece.  body is scratch for the response. */
static void gm_sweep_point(gm_sweep *sw, const size_t *index, const double *values, gm_buf *piece,
                           gm_buf *body)
{
    gm_problem p;
    gm_problem_init(&p);
    gm_request req;
    memset(&req, 0, sizeof req);
    gm_dsmc_result res;
    memset(&res, 0, sizeof res);
    int solved = 0;
    gm_buf_reset(body);

    if (sw->too_large) {
        gm_too_large_problem(&p);
        sw->too_large_points++;
    } else if (gm_clock_seconds() > sw->deadline) {
        gm_problem_set(&p, 503, "budget-exceeded", "Compute budget exceeded",
                       "the sweep's compute budget of %g s ran out before this point was "
                       "computed",
                       sw->budget);
        sw->stats.out_of_budget++;
    } else {
        gm_api_options opts;
        memset(&opts, 0, sizeof opts);
        opts.format = GM_FORMAT_JSON;
        opts.compute_seconds = sw->budget;
        gm_api_hint hint;
        gm_sweep_guess(sw, index[sw->n_axes - 1], index[0], &hint);
        hint.deadline = sw->deadline;
        if (sw->endpoint == GM_ENDPOINT_SIMULATE) {
            solved = gm_sweep_simulate(sw, index, &opts, &hint, &req, &res, body, &p);
        } else if (gm_api_solve(sw->endpoint, sw->base, &opts, &hint, &req, &p) == 0) {
            if (sw->format == GM_FORMAT_CSV || gm_api_render(&req, body, &p) == 0)
                solved = 1;
            if (req.scene->start == GM_START_HCS)
                sw->stats.hcs_iterations += req.scene->hcs_iterations;
            gm_sweep_remember(sw, req.scene, index[sw->n_axes - 1]);
        }
    }

    gm_sweep_write(sw, index, values, solved, &req, &res, body, &p, piece);
    if (piece->status == GM_BUF_TOO_BIG ||
        (piece->status == GM_BUF_OK &&
         sw->sent + piece->len > GM_SWEEP_MAX_BYTES - GM_SWEEP_TRAILER_RESERVE)) {
        /* Past the ceiling: this point and every later one say so instead. */
        gm_buf_reset(piece);
        sw->too_large = 1;
        sw->too_large_points++;
        solved = 0;
        gm_too_large_problem(&p);
        gm_sweep_write(sw, index, values, 0, &req, &res, body, &p, piece);
    }
    if (solved)
        sw->stats.succeeded++;
    else
        sw->stats.failed++;
    gm_dsmc_result_free(&res);
    gm_request_free(&req);
    gm_problem_free(&p);
}

int gm_sweep_run(gm_sweep *sw, gm_sweep_emit emit, void *ctx)
{
    double t0 = gm_clock_seconds();
    gm_buf piece, body;
    gm_buf_init(&piece, GM_SWEEP_MAX_BYTES);
    gm_buf_init(&body, GM_API_MAX_RESPONSE);
    int stop = 0;
    int sharded = sw->shard_n > 0;
    size_t end = sharded ? sw->end : sw->stats.points, head_bytes = 0;

    if (sharded) {
        gm_shard_put_header(&piece, sw->shard_k, sw->shard_n, sw->first, sw->end, sw->stats.points,
                            sw->format);
        stop = gm_sweep_send(sw, &piece, emit, ctx);
    }
    size_t sent0 = sw->sent;
    if (sw->format == GM_FORMAT_CSV) {
        gm_csv_header(sw, &piece);
    } else {
        gm_put_axes(sw, &piece);
        gm_buf_puts(&piece, sw->format == GM_FORMAT_JSON ? ",\"points\":[" : "}\n");
    }
    head_bytes = piece.len;
    stop = stop || gm_sweep_send(sw, &piece, emit, ctx);

    size_t n_last = sw->axes[sw->n_axes - 1].n;
    for (size_t q = 0; q < end && !stop; q++) {
        size_t index[GM_SWEEP_MAX_AXES] = {0, 0};
        double values[GM_SWEEP_MAX_AXES];
        if (sw->n_axes == 2) {
            index[0] = q / n_last;
            index[1] = q % n_last;
        } else {
            index[0] = q;
        }
        for (size_t i = 0; i < sw->n_axes; i++) {
            values[i] = sw->axes[i].values[index[i]];
            cJSON_SetNumberValue(sw->axes[i].target, values[i]);
        }
        sw->q = q;
        if (sharded && q < sw->first) {
            gm_sweep_replay(sw, index);
            continue;
        }
        gm_sweep_point(sw, index, values, &piece, &body);
        sw->stats.done++;
        stop = gm_sweep_send(sw, &piece, emit, ctx);
    }

    if (!stop && sharded) {
        gm_sweep_meta m;
        gm_sweep_meta_of(sw, &m);
        gm_shard_put_trailer(&piece, &m, head_bytes, sw->sent - sent0 - head_bytes);
        stop = gm_sweep_send(sw, &piece, emit, ctx);
    } else if (!stop && sw->format != GM_FORMAT_CSV) {
        if (sw->format == GM_FORMAT_JSON) {
            gm_buf_puts(&piece, "],");
        } else {
            gm_buf_putc(&piece, '{');
        }
        gm_put_meta(sw, &piece);
        gm_buf_puts(&piece, "}\n"); /* a complete body ends with a newline */
        stop = gm_sweep_send(sw, &piece, emit, ctx);
    }
    gm_buf_free(&piece);
    gm_buf_free(&body);
    sw->stats.seconds = gm_clock_seconds() - t0;
    return stop ? 1 : 0;
}

/* ---- the buffered reply ---------------------------------------------------- */

typedef struct gm_collect {
    gm_buf buf;
} gm_collect;

static int gm_collect_emit(void *ctx, const char *data, size_t length)
{
    gm_collect *c = ctx;
    return gm_buf_append(&c->buf, data, length) != GM_BUF_OK;
}

void gm_sweep_handle(const char *body, size_t length, const gm_api_options *opts,
                     gm_api_reply *reply)
{
    gm_sweep *sw = gm_sweep_open(body, length, opts, reply);
    if (sw == NULL)
        return;
    gm_collect c;
    gm_buf_init(&c.buf, GM_SWEEP_MAX_BYTES + GM_SWEEP_TRAILER_RESERVE);
    int stopped = gm_sweep_run(sw, gm_collect_emit, &c);
    const char *type = gm_sweep_content_type(sw);
    gm_sweep_free(sw);
    if (stopped) {
        gm_buf_free(&c.buf);
        gm_api_problem_reply(reply, 503, "out-of-memory", "Out of memory",
                             "the server ran out of memory while writing the sweep");
        return;
    }
    reply->status = 200;
    reply->content_type = type;
    reply->body = gm_buf_take(&c.buf, &reply->length);
    if (reply->body == NULL) {
        reply->status = 503;
        reply->content_type = "application/problem+json";
    }
}
