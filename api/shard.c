/* Shards of a sweep (see shard.h): the header and trailer lines, and the
 * merge. */
#include "shard.h"

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "json_write.h"

#ifndef GM_VERSION
#define GM_VERSION "unknown"
#endif

static const char *const gm_format_names[] = {"json", "csv", "ndjson"};

void gm_shard_put_header(gm_buf *b, size_t k, size_t n, size_t first, size_t end, size_t points,
                         gm_format format)
{
    gm_buf_puts(b, "{\"granmix_shard\":{\"version\":");
    gm_json_put_string(b, GM_VERSION);
    gm_json_put_key(b, "shard", 0);
    gm_json_put_long(b, (long)k);
    gm_json_put_key(b, "of", 0);
    gm_json_put_long(b, (long)n);
    gm_json_put_key(b, "first", 0);
    gm_json_put_long(b, (long)first);
    gm_json_put_key(b, "end", 0);
    gm_json_put_long(b, (long)end);
    gm_json_put_key(b, "points", 0);
    gm_json_put_long(b, (long)points);
    gm_json_put_key(b, "format", 0);
    gm_json_put_string(b, gm_format_names[format]);
    gm_buf_puts(b, "}}\n");
}

void gm_shard_put_trailer(gm_buf *b, const gm_sweep_meta *m, size_t head_bytes, size_t body_bytes)
{
    const gm_sweep_stats *st = &m->stats;
    gm_buf_puts(b, "\n{\"granmix_shard_end\":{\"endpoint\":");
    gm_json_put_string(b, gm_endpoint_name(m->endpoint));
    gm_json_put_key(b, "continuation", 0);
    gm_buf_puts(b, m->continuation ? "true" : "false");
    gm_json_put_key(b, "budget", 0);
    gm_json_put_double(b, m->budget);
    const char *keys[] = {"done",       "succeeded", "failed", "out_of_budget", "too_large_points",
                          "head_bytes", "body_bytes"};
    size_t vals[] = {st->done,   st->succeeded, st->failed, st->out_of_budget, m->too_large_points,
                     head_bytes, body_bytes};
    for (size_t i = 0; i < sizeof vals / sizeof vals[0]; i++) {
        gm_json_put_key(b, keys[i], 0);
        gm_json_put_long(b, (long)vals[i]);
    }
    gm_json_put_key(b, "hcs_iterations", 0);
    gm_json_put_long(b, st->hcs_iterations);
    gm_json_put_key(b, "too_large", 0);
    gm_buf_puts(b, m->too_large ? "true" : "false");
    gm_buf_puts(b, "}}\n");
}

/* One shard file, read. */
typedef struct gm_shard {
    cJSON *head, *tail; /* the two lines, parsed (owned) */
    const cJSON *h, *t; /* their inner objects */
    const char *opening, *body;
    size_t opening_len, body_len;
    size_t k, n, first, end, points;
} gm_shard;

/* A non-negative integer member of obj, or -1. */
static double gm_member_count(const cJSON *obj, const char *name)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, name);
    if (!cJSON_IsNumber(v) || !(v->valuedouble >= 0) || v->valuedouble != floor(v->valuedouble) ||
        v->valuedouble > 9e15)
        return -1;
    return v->valuedouble;
}

static const char *gm_member_string(const cJSON *obj, const char *name)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, name);
    return cJSON_IsString(v) ? v->valuestring : NULL;
}

/* Splits and parses shard file i.  Returns 0, or -1 with why set. */
static int gm_shard_read(const char *data, size_t len, size_t i, gm_shard *s, char *why,
                         size_t why_size)
{
    memset(s, 0, sizeof *s);
    const char *nl = memchr(data, '\n', len);
    if (nl != NULL) {
        s->head = cJSON_ParseWithLength(data, (size_t)(nl - data));
        s->h = cJSON_GetObjectItemCaseSensitive(s->head, "granmix_shard");
    }
    if (!cJSON_IsObject(s->h)) {
        snprintf(why, why_size, "file %zu is not a shard (no granmix_shard header line)", i + 1);
        return -1;
    }
    if (data[len - 1] != '\n') {
        snprintf(why, why_size, "file %zu is cut short: it does not end with its trailer", i + 1);
        return -1;
    }
    /* the trailer is the last line; the byte before it is the separator */
    size_t t = len - 1;
    while (t > 0 && data[t - 1] != '\n')
        t--;
    if (!cJSON_IsObject(s->h) || t == 0 || data + t - 1 <= nl) {
        snprintf(why, why_size, "file %zu is not a shard (no granmix_shard header)", i + 1);
        return -1;
    }
    s->tail = cJSON_ParseWithLength(data + t, len - 1 - t);
    s->t = cJSON_GetObjectItemCaseSensitive(s->tail, "granmix_shard_end");
    if (!cJSON_IsObject(s->t)) {
        snprintf(why, why_size, "file %zu is cut short: it has no granmix_shard_end trailer",
                 i + 1);
        return -1;
    }
    double k = gm_member_count(s->h, "shard"), n = gm_member_count(s->h, "of");
    double first = gm_member_count(s->h, "first"), end = gm_member_count(s->h, "end");
    double points = gm_member_count(s->h, "points");
    double hb = gm_member_count(s->t, "head_bytes"), bb = gm_member_count(s->t, "body_bytes");
    size_t inner = (size_t)(data + t - 1 - (nl + 1));
    if (k < 1 || n < k || first < 0 || end < first || points < end || hb < 0 || bb < 0 ||
        hb + bb != (double)inner || gm_member_string(s->h, "format") == NULL ||
        gm_member_string(s->h, "version") == NULL) {
        snprintf(why, why_size,
                 "file %zu is a damaged shard (its header, trailer and size disagree)", i + 1);
        return -1;
    }
    s->k = (size_t)k;
    s->n = (size_t)n;
    s->first = (size_t)first;
    s->end = (size_t)end;
    s->points = (size_t)points;
    s->opening = nl + 1;
    s->opening_len = (size_t)hb;
    s->body = s->opening + s->opening_len;
    s->body_len = (size_t)bb;
    return 0;
}

static int gm_same_string(const cJSON *a, const cJSON *b, const char *name)
{
    const char *x = gm_member_string(a, name), *y = gm_member_string(b, name);
    return x != NULL && y != NULL && strcmp(x, y) == 0;
}

int gm_shard_merge(const char *const *data, const size_t *len, size_t n, gm_buf *out, char *why,
                   size_t why_size)
{
    if (n == 0) {
        snprintf(why, why_size, "no shards to merge");
        return -1;
    }
    gm_shard *sh = calloc(n, sizeof *sh);
    gm_shard **by_k = calloc(n, sizeof *by_k);
    int rc = -1;
    if (sh == NULL || by_k == NULL) {
        snprintf(why, why_size, "out of memory");
        goto done;
    }
    for (size_t i = 0; i < n; i++)
        if (gm_shard_read(data[i], len[i], i, &sh[i], why, why_size) != 0)
            goto done;
    for (size_t i = 0; i < n; i++) {
        gm_shard *s = &sh[i];
        if (s->n != n) {
            snprintf(why, why_size, "file %zu is shard %zu of %zu, but %zu files were given", i + 1,
                     s->k, s->n, n);
            goto done;
        }
        if (by_k[s->k - 1] != NULL) {
            snprintf(why, why_size, "shard %zu of %zu is given twice", s->k, n);
            goto done;
        }
        by_k[s->k - 1] = s;
        int same =
            i == 0 ||
            (s->points == sh[0].points && gm_same_string(s->h, sh[0].h, "format") &&
             gm_same_string(s->h, sh[0].h, "version") &&
             gm_same_string(s->t, sh[0].t, "endpoint") && s->opening_len == sh[0].opening_len &&
             memcmp(s->opening, sh[0].opening, s->opening_len) == 0 &&
             cJSON_Compare(cJSON_GetObjectItemCaseSensitive(s->t, "budget"),
                           cJSON_GetObjectItemCaseSensitive(sh[0].t, "budget"), 1) &&
             cJSON_Compare(cJSON_GetObjectItemCaseSensitive(s->t, "continuation"),
                           cJSON_GetObjectItemCaseSensitive(sh[0].t, "continuation"), 1));
        if (!same) {
            snprintf(why, why_size,
                     "file %zu is not a shard of the same sweep as file 1 (another grid, "
                     "format, endpoint, budget or version)",
                     i + 1);
            goto done;
        }
    }
    size_t at = 0;
    for (size_t k = 0; k < n; k++) {
        if (by_k[k]->first != at) {
            snprintf(why, why_size, "shard %zu of %zu starts at point %zu, not %zu", k + 1, n,
                     by_k[k]->first, at);
            goto done;
        }
        if (gm_member_count(by_k[k]->t, "done") != (double)(by_k[k]->end - by_k[k]->first)) {
            snprintf(why, why_size, "shard %zu of %zu did not write all its points", k + 1, n);
            goto done;
        }
        at = by_k[k]->end;
    }
    if (at != sh[0].points) {
        snprintf(why, why_size, "the shards end at point %zu of %zu", at, sh[0].points);
        goto done;
    }

    gm_sweep_meta m;
    memset(&m, 0, sizeof m);
    const char *format = gm_member_string(sh[0].h, "format");
    m.format = strcmp(format, "csv") == 0      ? GM_FORMAT_CSV
               : strcmp(format, "ndjson") == 0 ? GM_FORMAT_NDJSON
                                               : GM_FORMAT_JSON;
    int e = gm_endpoint_from_name(
        gm_member_string(sh[0].t, "endpoint") != NULL ? gm_member_string(sh[0].t, "endpoint") : "");
    if (e < 0) {
        snprintf(why, why_size, "file 1 names no endpoint the sweep knows");
        goto done;
    }
    m.endpoint = (gm_endpoint)e;
    m.continuation = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(sh[0].t, "continuation"));
    const cJSON *budget = cJSON_GetObjectItemCaseSensitive(sh[0].t, "budget");
    m.budget = cJSON_IsNumber(budget) ? budget->valuedouble : 0;
    m.stats.points = sh[0].points;
    for (size_t i = 0; i < n; i++) {
        const cJSON *t = sh[i].t;
        m.stats.done += (size_t)gm_member_count(t, "done");
        m.stats.succeeded += (size_t)fmax(0, gm_member_count(t, "succeeded"));
        m.stats.failed += (size_t)fmax(0, gm_member_count(t, "failed"));
        m.stats.out_of_budget += (size_t)fmax(0, gm_member_count(t, "out_of_budget"));
        m.stats.hcs_iterations += (long)fmax(0, gm_member_count(t, "hcs_iterations"));
        m.too_large_points += (size_t)fmax(0, gm_member_count(t, "too_large_points"));
        m.too_large |= cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(t, "too_large"));
    }

    gm_buf_append(out, sh[0].opening, sh[0].opening_len);
    for (size_t k = 0; k < n; k++)
        gm_buf_append(out, by_k[k]->body, by_k[k]->body_len);
    if (m.format != GM_FORMAT_CSV) {
        gm_buf_puts(out, m.format == GM_FORMAT_JSON ? "]," : "{");
        gm_sweep_put_meta(out, &m);
        gm_buf_puts(out, "}\n");
    }
    if (out->status != GM_BUF_OK) {
        snprintf(why, why_size, "out of memory for the merged output");
        goto done;
    }
    rc = 0;
done:
    for (size_t i = 0; sh != NULL && i < n; i++) {
        cJSON_Delete(sh[i].head);
        cJSON_Delete(sh[i].tail);
    }
    free(sh);
    free(by_k);
    return rc;
}
