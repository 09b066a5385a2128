#include "json_write.h"

#include <stdio.h>
#include <string.h>

#include "numwriter.h"

size_t gm_utf8_sequence(const unsigned char *s, size_t len)
{
    if (len == 0)
        return 0;
    unsigned c = s[0];
    if (c < 0x80)
        return 1;
    size_t n;
    unsigned lo = 0x80, hi = 0xBF; /* allowed range of the second byte */
    if (c >= 0xC2 && c <= 0xDF) {
        n = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
        n = 3;
        if (c == 0xE0)
            lo = 0xA0; /* no overlong forms */
        else if (c == 0xED)
            hi = 0x9F; /* no UTF-16 surrogates */
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4;
        if (c == 0xF0)
            lo = 0x90;
        else if (c == 0xF4)
            hi = 0x8F; /* nothing past U+10FFFF */
    } else {
        return 0;
    }
    if (len < n || s[1] < lo || s[1] > hi)
        return 0;
    for (size_t i = 2; i < n; i++)
        if ((s[i] & 0xC0) != 0x80)
            return 0;
    return n;
}

size_t gm_utf8_prefix(const char *s, size_t len, size_t max)
{
    const unsigned char *u = (const unsigned char *)s;
    size_t i = 0;
    while (i < len) {
        size_t n = gm_utf8_sequence(u + i, len - i);
        if (n == 0)
            n = 1;
        if (i + n > max)
            break;
        i += n;
    }
    return i;
}

int gm_json_put_string_n(gm_buf *b, const char *s, size_t len)
{
    const unsigned char *u = (const unsigned char *)s;
    gm_buf_putc(b, '"');
    size_t run = 0; /* start of the pending run of bytes copied verbatim */
    size_t i = 0;
    while (i < len) {
        unsigned c = u[i];
        const char *esc = NULL;
        char tmp[8];
        size_t n = 1;
        if (c == '"') {
            esc = "\\\"";
        } else if (c == '\\') {
            esc = "\\\\";
        } else if (c < 0x20) {
            switch (c) {
            case '\b':
                esc = "\\b";
                break;
            case '\f':
                esc = "\\f";
                break;
            case '\n':
                esc = "\\n";
                break;
            case '\r':
                esc = "\\r";
                break;
            case '\t':
                esc = "\\t";
                break;
            default:
                snprintf(tmp, sizeof tmp, "\\u%04x", c);
                esc = tmp;
            }
        } else if (c >= 0x80) {
            n = gm_utf8_sequence(u + i, len - i);
            if (n == 0) {
                esc = "\\ufffd";
                n = 1;
            }
        }
        if (esc != NULL) {
            gm_buf_append(b, s + run, i - run);
            gm_buf_puts(b, esc);
            run = i + n;
        }
        i += n;
    }
    gm_buf_append(b, s + run, len - run);
    return gm_buf_putc(b, '"');
}

int gm_json_put_string(gm_buf *b, const char *s)
{
    if (s == NULL)
        return gm_buf_puts(b, "null");
    return gm_json_put_string_n(b, s, strlen(s));
}

int gm_json_put_double(gm_buf *b, double x)
{
    char tmp[GM_DOUBLE_BUF_SIZE];
    size_t n = gm_write_double(tmp, x);
    return gm_buf_append(b, tmp, n);
}

int gm_json_put_long(gm_buf *b, long x)
{
    char tmp[32];
    int n = snprintf(tmp, sizeof tmp, "%ld", x);
    return gm_buf_append(b, tmp, (size_t)n);
}

int gm_json_put_doubles(gm_buf *b, const double *x, size_t n, size_t stride)
{
    if (n == 0)
        return gm_buf_puts(b, "[]");
    if (x == NULL)
        return gm_buf_puts(b, "null");
    gm_buf_putc(b, '[');
    char tmp[GM_DOUBLE_BUF_SIZE + 1];
    for (size_t j = 0; j < n; j++) {
        if (b->status == GM_BUF_OK && b->data != NULL && b->cap - b->len > GM_DOUBLE_BUF_SIZE + 1 &&
            b->max - b->len > GM_DOUBLE_BUF_SIZE + 1) {
            /* room already there (a presized response): the digits go
             * straight into the buffer, not through tmp */
            char *at = b->data + b->len;
            size_t k = 0;
            if (j > 0)
                at[k++] = ',';
            k += gm_write_double(at + k, x[j * stride]);
            b->len += k;
            continue;
        }
        size_t k = 0;
        if (j > 0)
            tmp[k++] = ',';
        k += gm_write_double(tmp + k, x[j * stride]);
        if (gm_buf_append(b, tmp, k) != GM_BUF_OK)
            return b->status;
    }
    return gm_buf_putc(b, ']');
}

int gm_json_put_key(gm_buf *b, const char *key, int first)
{
    if (!first)
        gm_buf_putc(b, ',');
    gm_buf_putc(b, '"');
    gm_buf_puts(b, key);
    gm_buf_putc(b, '"');
    return gm_buf_putc(b, ':');
}
