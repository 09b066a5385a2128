/* stderr logging (see log.h). */
#include "server/log.h"

#include "api/buf.h"
#include "api/json_write.h"

#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

static atomic_int log_access_enabled = 1;

void gm_log_set_access(int enabled) { atomic_store(&log_access_enabled, enabled); }

/* Writes the whole buffer, retrying short writes. */
static void write_all(const char *p, size_t n)
{
    while (n > 0) {
        ssize_t w = write(STDERR_FILENO, p, n);
        if (w <= 0)
            return;
        p += w;
        n -= (size_t)w;
    }
}

void gm_log_info(const char *fmt, ...)
{
    char line[1024];
    int n = snprintf(line, sizeof line, "granmixd: ");
    va_list ap;
    va_start(ap, fmt);
    int m = vsnprintf(line + n, sizeof line - (size_t)n - 1, fmt, ap);
    va_end(ap);
    size_t len = (size_t)n + (m < 0 ? 0 : (size_t)m);
    if (len > sizeof line - 2)
        len = sizeof line - 2;
    line[len++] = '\n';
    write_all(line, len);
}

/* Appends s as a JSON string, cut at max input bytes (never inside a UTF-8
 * sequence), with the api's writer: valid UTF-8 is kept as it is, invalid
 * bytes become U+FFFD, so the line is valid JSON whatever the client sent
 * and "/café" is logged as "/café". */
static void put_string(gm_buf *b, const char *s, size_t max)
{
    if (s == NULL) {
        gm_buf_puts(b, "null");
        return;
    }
    size_t n = strnlen(s, max + 4);
    gm_json_put_string_n(b, s, gm_utf8_prefix(s, n, max));
}

void gm_log_access(const gm_access *a)
{
    if (!atomic_load(&log_access_enabled))
        return;
    char text[160];
    gm_buf b;
    gm_buf_init(&b, 4096);

    struct timeval tv;
    gettimeofday(&tv, NULL);
    struct tm tm;
    gmtime_r(&tv.tv_sec, &tm);
    snprintf(text, sizeof text,
             "{\"ts\":\"%04d-%02d-%02dT%02d:%02d:%02d.%03dZ\",\"method\":", tm.tm_year + 1900,
             tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, (int)(tv.tv_usec / 1000));
    gm_buf_puts(&b, text);
    put_string(&b, a->method, 16);
    gm_buf_puts(&b, ",\"path\":");
    put_string(&b, a->path, 256);
    if (a->status > 0)
        snprintf(text, sizeof text, ",\"status\":%d", a->status);
    else
        snprintf(text, sizeof text, ",\"status\":null");
    gm_buf_puts(&b, text);
    snprintf(text, sizeof text, ",\"bytes\":%zu,\"us\":%lld,\"request_id\":", a->bytes, a->micros);
    gm_buf_puts(&b, text);
    put_string(&b, a->request_id, 128);
    gm_buf_puts(&b, ",\"remote\":");
    put_string(&b, a->remote, 64);
    if (a->outcome != NULL) {
        gm_buf_puts(&b, ",\"outcome\":");
        put_string(&b, a->outcome, 64);
    }
    gm_buf_puts(&b, "}\n");
    if (b.status == GM_BUF_OK)
        write_all(b.data, b.len);
    gm_buf_free(&b);
}
