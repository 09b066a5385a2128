#include "problem.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "json_write.h"

void gm_problem_init(gm_problem *p) { memset(p, 0, sizeof *p); }

void gm_problem_free(gm_problem *p)
{
    for (size_t i = 0; i < p->n_errors; i++) {
        free(p->errors[i].pointer);
        free(p->errors[i].detail);
    }
    p->n_errors = 0;
}

/* Formats into a malloc'ed string; NULL when memory runs out. */
static char *gm_vformat(const char *fmt, va_list ap)
{
    va_list copy;
    va_copy(copy, ap);
    int n = vsnprintf(NULL, 0, fmt, copy);
    va_end(copy);
    if (n < 0)
        return NULL;
    char *s = malloc((size_t)n + 1);
    if (s != NULL)
        vsnprintf(s, (size_t)n + 1, fmt, ap);
    return s;
}

/* Stores one error, taking ownership of pointer (which may be NULL when its
 * allocation failed). */
static void gm_problem_store(gm_problem *p, int kind, char *pointer, const char *fmt, va_list ap)
{
    if (kind == GM_PROBLEM_SHAPE)
        p->n_shape++;
    if (p->n_errors == GM_PROBLEM_MAX_ERRORS) {
        p->n_dropped++;
        free(pointer);
        return;
    }
    char *detail = gm_vformat(fmt, ap);
    if (pointer == NULL || detail == NULL) {
        p->nomem = 1;
        free(pointer);
        free(detail);
        return;
    }
    p->errors[p->n_errors].pointer = pointer;
    p->errors[p->n_errors].detail = detail;
    p->n_errors++;
}

void gm_problem_add(gm_problem *p, int kind, const char *pointer, const char *fmt, ...)
{
    char *ptr = NULL;
    if (p->n_errors < GM_PROBLEM_MAX_ERRORS) {
        ptr = malloc(strlen(pointer) + 1);
        if (ptr != NULL)
            strcpy(ptr, pointer);
    }
    va_list ap;
    va_start(ap, fmt);
    gm_problem_store(p, kind, ptr, fmt, ap);
    va_end(ap);
}

void gm_problem_add_key(gm_problem *p, int kind, const char *parent, const char *key,
                        const char *fmt, ...)
{
    char *ptr = NULL;
    if (p->n_errors < GM_PROBLEM_MAX_ERRORS) {
        size_t plen = strlen(parent), extra = 0;
        for (const char *k = key; *k; k++)
            extra += (*k == '~' || *k == '/') ? 2 : 1;
        ptr = malloc(plen + 1 + extra + 1);
        if (ptr != NULL) {
            char *w = ptr;
            memcpy(w, parent, plen);
            w += plen;
            *w++ = '/';
            for (const char *k = key; *k; k++) {
                if (*k == '~' || *k == '/') {
                    *w++ = '~';
                    *w++ = *k == '~' ? '0' : '1';
                } else {
                    *w++ = *k;
                }
            }
            *w = '\0';
        }
    }
    va_list ap;
    va_start(ap, fmt);
    gm_problem_store(p, kind, ptr, fmt, ap);
    va_end(ap);
}

size_t gm_problem_count(const gm_problem *p) { return p->n_errors + p->n_dropped; }

void gm_problem_set(gm_problem *p, int status, const char *slug, const char *title, const char *fmt,
                    ...)
{
    p->status = status;
    p->slug = slug;
    p->title = title;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(p->detail, sizeof p->detail, fmt, ap);
    va_end(ap);
}

int gm_problem_conclude(gm_problem *p)
{
    if (p->nomem) {
        gm_problem_set(p, 503, "out-of-memory", "Out of memory",
                       "the server ran out of memory while checking the request");
        return 1;
    }
    if (p->status != 0)
        return 1;
    size_t n = gm_problem_count(p);
    if (n == 0)
        return 0;
    if (p->n_shape > 0)
        gm_problem_set(p, 400, "invalid-request", "The request has the wrong shape", "%s", "");
    else
        gm_problem_set(p, 422, "unprocessable", "The request cannot be computed as given", "%s",
                       "");
    if (n == 1 && p->n_errors == 1) {
        const gm_field_error *e = &p->errors[0];
        snprintf(p->detail, sizeof p->detail, "%s: %s", e->pointer[0] ? e->pointer : "the request",
                 e->detail);
    } else if (p->n_dropped == 0) {
        snprintf(p->detail, sizeof p->detail, "the request has %zu errors, each listed in errors",
                 n);
    } else {
        snprintf(p->detail, sizeof p->detail,
                 "the request has %zu errors; the first %zu are listed in errors", n, p->n_errors);
    }
    return 1;
}

int gm_problem_render(const gm_problem *p, gm_buf *out)
{
    gm_buf_puts(out, "{\"type\":\"/problems/");
    gm_buf_puts(out, p->slug ? p->slug : "error");
    gm_buf_puts(out, "\",\"title\":");
    gm_json_put_string(out, p->title ? p->title : "");
    gm_buf_puts(out, ",\"status\":");
    gm_json_put_long(out, p->status);
    gm_buf_puts(out, ",\"detail\":");
    gm_json_put_string(out, p->detail);
    gm_buf_puts(out, ",\"errors\":[");
    for (size_t i = 0; i < p->n_errors; i++) {
        if (i > 0)
            gm_buf_putc(out, ',');
        gm_buf_puts(out, "{\"pointer\":");
        gm_json_put_string(out, p->errors[i].pointer);
        gm_buf_puts(out, ",\"detail\":");
        gm_json_put_string(out, p->errors[i].detail);
        gm_buf_putc(out, '}');
    }
    return gm_buf_puts(out, "]}");
}
