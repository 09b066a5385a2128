#include "json_strict.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cJSON.h>

#include "json_number.h"
#include "json_write.h"

/* One key of an open object, decoded, for the duplicate-key check. */
typedef struct gm_key {
    size_t arena_off, len;    /* decoded bytes in the arena */
    size_t src;               /* offset of the key's opening quote */
    const unsigned char *ptr; /* arena + arena_off, set just before sorting */
} gm_key;

typedef struct gm_checker {
    const unsigned char *s;
    size_t n, pos;
    gm_key *keys; /* keys of every open object, innermost last */
    size_t n_keys, cap_keys;
    unsigned char *arena; /* their decoded bytes */
    size_t arena_len, arena_cap;
    size_t n_values;
    gm_json_error *err;
    int status;
    int build; /* gm_json_parse: build the tree as well */
    /* gm_json_parse_packed: the top-level member whose array of numbers
     * goes into packed instead of the tree, and its state */
    const char *pack_member;
    int pack_next; /* the value about to be read is that member's */
    gm_json_numbers *packed;
} gm_checker;

static void gm_check_fail(gm_checker *c, size_t offset, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Records the first failure (later ones are consequences and are dropped). */
static void gm_check_fail(gm_checker *c, size_t offset, const char *fmt, ...)
{
    if (c->status != GM_JSON_OK)
        return;
    c->status = GM_JSON_ESYNTAX;
    if (c->err == NULL)
        return;
    c->err->offset = offset;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->err->message, sizeof c->err->message, fmt, ap);
    va_end(ap);
}

static void gm_check_nomem(gm_checker *c)
{
    if (c->status != GM_JSON_OK)
        return;
    c->status = GM_JSON_ENOMEM;
    if (c->err != NULL) {
        c->err->offset = c->pos;
        snprintf(c->err->message, sizeof c->err->message, "out of memory");
    }
}

/* Describes the byte at pos for a message: 'x' when printable, else hex. */
static void gm_describe_byte(const gm_checker *c, char *out, size_t size)
{
    if (c->pos >= c->n) {
        snprintf(out, size, "end of input");
        return;
    }
    unsigned b = c->s[c->pos];
    if (b > 0x20 && b < 0x7F)
        snprintf(out, size, "'%c'", (char)b);
    else
        snprintf(out, size, "byte 0x%02X", b);
}

static void gm_skip_ws(gm_checker *c)
{
    while (c->pos < c->n) {
        unsigned char b = c->s[c->pos];
        if (b != ' ' && b != '\t' && b != '\n' && b != '\r')
            break;
        c->pos++;
    }
}

static void gm_arena_append(gm_checker *c, const void *p, size_t len)
{
    if (c->status != GM_JSON_OK || len == 0)
        return;
    if (len > c->arena_cap - c->arena_len) {
        size_t cap = c->arena_cap ? c->arena_cap : 256;
        while (cap - c->arena_len < len)
            cap *= 2;
        unsigned char *a = realloc(c->arena, cap);
        if (a == NULL) {
            gm_check_nomem(c);
            return;
        }
        c->arena = a;
        c->arena_cap = cap;
    }
    memcpy(c->arena + c->arena_len, p, len);
    c->arena_len += len;
}

/* Reads 4 hex digits at pos into *cp; 0 on failure. */
static int gm_read_hex4(gm_checker *c, unsigned *cp)
{
    if (c->n - c->pos < 4)
        return 0;
    unsigned v = 0;
    for (int i = 0; i < 4; i++) {
        unsigned char h = c->s[c->pos + (size_t)i];
        v <<= 4;
        if (h >= '0' && h <= '9')
            v |= (unsigned)(h - '0');
        else if (h >= 'a' && h <= 'f')
            v |= (unsigned)(h - 'a' + 10);
        else if (h >= 'A' && h <= 'F')
            v |= (unsigned)(h - 'A' + 10);
        else
            return 0;
    }
    c->pos += 4;
    *cp = v;
    return 1;
}

static size_t gm_encode_utf8(unsigned cp, unsigned char *out)
{
    if (cp < 0x80) {
        out[0] = (unsigned char)cp;
        return 1;
    }
    if (cp < 0x800) {
        out[0] = (unsigned char)(0xC0 | (cp >> 6));
        out[1] = (unsigned char)(0x80 | (cp & 0x3F));
        return 2;
    }
    if (cp < 0x10000) {
        out[0] = (unsigned char)(0xE0 | (cp >> 12));
        out[1] = (unsigned char)(0x80 | ((cp >> 6) & 0x3F));
        out[2] = (unsigned char)(0x80 | (cp & 0x3F));
        return 3;
    }
    out[0] = (unsigned char)(0xF0 | (cp >> 18));
    out[1] = (unsigned char)(0x80 | ((cp >> 12) & 0x3F));
    out[2] = (unsigned char)(0x80 | ((cp >> 6) & 0x3F));
    out[3] = (unsigned char)(0x80 | (cp & 0x3F));
    return 4;
}

/* Parses the \u escape whose 'u' is at pos, with its surrogate pair. */
static void gm_check_unicode_escape(gm_checker *c, size_t esc, int decode)
{
    c->pos++; /* the 'u' */
    unsigned cp;
    if (!gm_read_hex4(c, &cp)) {
        gm_check_fail(c, esc, "\\u must be followed by 4 hex digits");
        return;
    }
    if (cp == 0) {
        gm_check_fail(c, esc, "\\u0000 is not accepted in strings");
        return;
    }
    if (cp >= 0xDC00 && cp <= 0xDFFF) {
        gm_check_fail(c, esc, "lone low surrogate \\u%04X", cp);
        return;
    }
    if (cp >= 0xD800 && cp <= 0xDBFF) {
        unsigned lo;
        if (c->n - c->pos < 2 || c->s[c->pos] != '\\' || c->s[c->pos + 1] != 'u') {
            gm_check_fail(c, esc, "lone high surrogate \\u%04X", cp);
            return;
        }
        c->pos += 2;
        if (!gm_read_hex4(c, &lo) || lo < 0xDC00 || lo > 0xDFFF) {
            gm_check_fail(c, esc, "high surrogate \\u%04X not followed by a low surrogate", cp);
            return;
        }
        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
    }
    if (decode) {
        unsigned char out[4];
        gm_arena_append(c, out, gm_encode_utf8(cp, out));
    }
}

/* Checks the string whose opening quote is at pos and moves past it; with
 * decode, appends its unescaped bytes to the arena. */
static void gm_check_string(gm_checker *c, int decode)
{
    size_t start = c->pos;
    c->pos++;
    size_t run = c->pos; /* start of bytes not yet copied to the arena */
    for (;;) {
        if (c->pos >= c->n) {
            gm_check_fail(c, start, "unterminated string");
            return;
        }
        unsigned b = c->s[c->pos];
        if (b == '"') {
            if (decode)
                gm_arena_append(c, c->s + run, c->pos - run);
            c->pos++;
            return;
        }
        if (b == '\\') {
            size_t esc = c->pos;
            if (decode)
                gm_arena_append(c, c->s + run, c->pos - run);
            c->pos++;
            if (c->pos >= c->n) {
                gm_check_fail(c, start, "unterminated string");
                return;
            }
            const char *simple = "\"\\/bfnrt";
            const char *value = "\"\\/\b\f\n\r\t";
            const char *hit = strchr(simple, c->s[c->pos]);
            if (c->s[c->pos] == 'u') {
                gm_check_unicode_escape(c, esc, decode);
            } else if (hit != NULL && *hit != '\0') {
                if (decode)
                    gm_arena_append(c, value + (hit - simple), 1);
                c->pos++;
            } else {
                char what[24];
                gm_describe_byte(c, what, sizeof what);
                gm_check_fail(c, esc, "invalid escape: backslash followed by %s", what);
            }
            if (c->status != GM_JSON_OK)
                return;
            run = c->pos;
            continue;
        }
        if (b < 0x20) {
            gm_check_fail(c, c->pos, "control character 0x%02X in a string (must be escaped)", b);
            return;
        }
        if (b >= 0x80) {
            size_t len = gm_utf8_sequence(c->s + c->pos, c->n - c->pos);
            if (len == 0) {
                gm_check_fail(c, c->pos, "invalid UTF-8 (byte 0x%02X)", b);
                return;
            }
            c->pos += len;
            continue;
        }
        c->pos++;
    }
}

static int gm_is_digit(const gm_checker *c)
{
    return c->pos < c->n && c->s[c->pos] >= '0' && c->s[c->pos] <= '9';
}

/* Checks the number at pos against the RFC 8259 grammar
 * -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)? and moves past it. */
/* Checks the number at pos and moves past it; with build, *value is its
 * value (a NaN when the fallback ran out of memory).  Returns 1 when it is
 * a number. */
static int gm_scan_number(gm_checker *c, double *value)
{
    size_t start = c->pos;
    if (c->s[c->pos] == '-')
        c->pos++;
    if (!gm_is_digit(c)) {
        gm_check_fail(c, start, "a number needs a digit after '-'");
        return 0;
    }
    if (c->s[c->pos] == '0') {
        c->pos++;
        if (gm_is_digit(c)) {
            gm_check_fail(c, start, "leading zeros are not allowed in numbers");
            return 0;
        }
    } else {
        while (gm_is_digit(c))
            c->pos++;
    }
    if (c->pos < c->n && c->s[c->pos] == '.') {
        c->pos++;
        if (!gm_is_digit(c)) {
            gm_check_fail(c, start, "a digit must follow the decimal point");
            return 0;
        }
        while (gm_is_digit(c))
            c->pos++;
    }
    if (c->pos < c->n && (c->s[c->pos] == 'e' || c->s[c->pos] == 'E')) {
        c->pos++;
        if (c->pos < c->n && (c->s[c->pos] == '+' || c->s[c->pos] == '-'))
            c->pos++;
        if (!gm_is_digit(c)) {
            gm_check_fail(c, start, "the exponent of a number needs digits");
            return 0;
        }
        while (gm_is_digit(c))
            c->pos++;
    }
    if (c->build)
        *value = gm_json_number_value((const char *)c->s + start, c->pos - start);
    return 1;
}

static cJSON *gm_check_number(gm_checker *c)
{
    double v = 0;
    if (!gm_scan_number(c, &v) || !c->build)
        return NULL;
    cJSON *item = isnan(v) ? NULL : cJSON_CreateNumber(v);
    if (item == NULL)
        gm_check_nomem(c);
    return item;
}

static cJSON *gm_check_literal(gm_checker *c, const char *word)
{
    size_t len = strlen(word);
    if (c->n - c->pos < len || memcmp(c->s + c->pos, word, len) != 0) {
        gm_check_fail(c, c->pos, "invalid literal (expected %s)", word);
        return NULL;
    }
    c->pos += len;
    if (!c->build)
        return NULL;
    cJSON *item = word[0] == 't'   ? cJSON_CreateTrue()
                  : word[0] == 'f' ? cJSON_CreateFalse()
                                   : cJSON_CreateNull();
    if (item == NULL)
        gm_check_nomem(c);
    return item;
}

/* A string value: checked, and with build its decoded bytes (NUL-terminated
 * in the arena for the moment) made a cJSON string. */
static cJSON *gm_check_string_value(gm_checker *c)
{
    if (!c->build) {
        gm_check_string(c, 0);
        return NULL;
    }
    size_t mark = c->arena_len;
    gm_check_string(c, 1);
    gm_arena_append(c, "", 1);
    if (c->status != GM_JSON_OK)
        return NULL;
    cJSON *item = cJSON_CreateString((const char *)c->arena + mark);
    c->arena_len = mark;
    if (item == NULL)
        gm_check_nomem(c);
    return item;
}

static int gm_key_compare(const void *pa, const void *pb)
{
    const gm_key *a = pa, *b = pb;
    size_t m = a->len < b->len ? a->len : b->len;
    int r = m ? memcmp(a->ptr, b->ptr, m) : 0;
    if (r != 0)
        return r;
    if (a->len != b->len)
        return a->len < b->len ? -1 : 1;
    return a->src < b->src ? -1 : a->src > b->src;
}

/* Fails on the earliest repeated key among keys[first..n_keys) (sorting
 * them, O(m log m), so a huge object cannot make this quadratic). */
static void gm_check_duplicates(gm_checker *c, size_t first)
{
    size_t m = c->n_keys - first;
    if (m < 2)
        return;
    gm_key *k = c->keys + first;
    for (size_t i = 0; i < m; i++)
        k[i].ptr = c->arena ? c->arena + k[i].arena_off : (const unsigned char *)"";
    qsort(k, m, sizeof *k, gm_key_compare);
    const gm_key *dup = NULL;
    for (size_t i = 1; i < m; i++) {
        if (k[i].len != k[i - 1].len || memcmp(k[i].ptr, k[i - 1].ptr, k[i].len) != 0)
            continue;
        /* sorted by src within a group: k[i] with i the first of its group
         * after the head is that key's second occurrence */
        if (i >= 2 && k[i - 2].len == k[i].len && memcmp(k[i - 2].ptr, k[i].ptr, k[i].len) == 0)
            continue;
        if (dup == NULL || k[i].src < dup->src)
            dup = &k[i];
    }
    if (dup != NULL) {
        size_t shown = gm_utf8_prefix((const char *)dup->ptr, dup->len, 48);
        gm_check_fail(c, dup->src, "duplicate key \"%.*s\"%s in one object", (int)shown,
                      (const char *)dup->ptr, shown < dup->len ? "..." : "");
    }
}

static cJSON *gm_check_value(gm_checker *c, int depth);

/* Attaches item to the container being built (a no-op when checking only);
 * takes item, which is freed with the container. */
static void gm_attach(gm_checker *c, cJSON *container, const char *key, cJSON *item)
{
    if (container == NULL || item == NULL)
        return;
    cJSON_bool ok = key != NULL ? cJSON_AddItemToObject(container, key, item)
                                : cJSON_AddItemToArray(container, item);
    if (!ok) { /* the key's copy failed: item is not attached */
        cJSON_Delete(item);
        gm_check_nomem(c);
    }
}

static cJSON *gm_new_container(gm_checker *c, int object)
{
    if (!c->build)
        return NULL;
    cJSON *item = object ? cJSON_CreateObject() : cJSON_CreateArray();
    if (item == NULL)
        gm_check_nomem(c);
    return item;
}

/* After an object's member or an array's element: a ',' (another one
 * follows: 1), the closing byte (0), or anything else, which fails naming
 * what was found (-1). */
static int gm_after_member(gm_checker *c, char close, const char *container)
{
    gm_skip_ws(c);
    if (c->pos < c->n && c->s[c->pos] == ',') {
        c->pos++;
        return 1;
    }
    if (c->pos < c->n && c->s[c->pos] == close) {
        c->pos++;
        return 0;
    }
    char what[24];
    gm_describe_byte(c, what, sizeof what);
    gm_check_fail(c, c->pos, "expected ',' or '%c' in %s, got %s", close, container, what);
    return -1;
}

static void gm_check_object(gm_checker *c, int depth, cJSON *obj)
{
    size_t first_key = c->n_keys, arena_mark = c->arena_len;
    c->pos++;
    gm_skip_ws(c);
    if (c->pos < c->n && c->s[c->pos] == '}') {
        c->pos++;
        return;
    }
    for (;;) {
        gm_skip_ws(c);
        if (c->pos >= c->n || c->s[c->pos] != '"') {
            char what[24];
            gm_describe_byte(c, what, sizeof what);
            gm_check_fail(c, c->pos, "expected a string key, got %s", what);
            return;
        }
        if (c->n_keys == c->cap_keys) {
            size_t cap = c->cap_keys ? 2 * c->cap_keys : 64;
            gm_key *keys = realloc(c->keys, cap * sizeof *keys);
            if (keys == NULL) {
                gm_check_nomem(c);
                return;
            }
            c->keys = keys;
            c->cap_keys = cap;
        }
        gm_key *key = &c->keys[c->n_keys++];
        key->src = c->pos;
        key->arena_off = c->arena_len;
        gm_check_string(c, 1);
        if (c->status != GM_JSON_OK)
            return;
        key->len = c->arena_len - key->arena_off;
        if (c->build)
            gm_arena_append(c, "", 1); /* for the tree's copy of the key (keys hold no NUL) */
        size_t key_off = key->arena_off;
        gm_skip_ws(c);
        if (c->pos >= c->n || c->s[c->pos] != ':') {
            char what[24];
            gm_describe_byte(c, what, sizeof what);
            gm_check_fail(c, c->pos, "expected ':' after an object key, got %s", what);
            return;
        }
        c->pos++;
        c->pack_next = c->packed != NULL && depth == 1 && key->len == strlen(c->pack_member) &&
                       memcmp(c->arena + key_off, c->pack_member, key->len) == 0;
        cJSON *item = gm_check_value(c, depth + 1);
        if (c->status != GM_JSON_OK) {
            cJSON_Delete(item);
            return;
        }
        if (obj != NULL) {
            gm_attach(c, obj, (const char *)c->arena + key_off, item);
            if (c->status != GM_JSON_OK)
                return;
        }
        int more = gm_after_member(c, '}', "an object");
        if (more < 0)
            return;
        if (more == 0)
            break;
    }
    gm_check_duplicates(c, first_key);
    c->n_keys = first_key;
    c->arena_len = arena_mark;
}

/* Appends v to the packed numbers, doubling their room. */
static void gm_pack(gm_checker *c, double v)
{
    gm_json_numbers *pk = c->packed;
    if (pk->n == pk->cap) {
        size_t cap = pk->cap ? 2 * pk->cap : 256;
        double *values = cJSON_malloc(cap * sizeof *values);
        if (values == NULL) {
            gm_check_nomem(c);
            return;
        }
        if (pk->n > 0)
            memcpy(values, pk->values, pk->n * sizeof *values);
        cJSON_free(pk->values);
        pk->values = values;
        pk->cap = cap;
    }
    pk->values[pk->n++] = v;
}

/* The packed member's array, from its first element: numbers go to
 * c->packed while every element so far is one.  Returns 0 when the array
 * is done (all numbers: arr stays empty) or failed; 1 at the first element
 * that is not a number, after turning the numbers so far into nodes of
 * arr, for gm_check_array to read the rest as any array. */
static int gm_check_array_packed(gm_checker *c, cJSON *arr)
{
    gm_json_numbers *pk = c->packed;
    pk->present = 1;
    for (;;) {
        gm_skip_ws(c);
        if (c->pos >= c->n ||
            !(c->s[c->pos] == '-' || (c->s[c->pos] >= '0' && c->s[c->pos] <= '9')))
            break;
        if (++c->n_values > GM_JSON_MAX_VALUES) {
            gm_check_fail(c, c->pos, "more than %d values in one document", GM_JSON_MAX_VALUES);
            c->status = GM_JSON_ETOOBIG;
            return 0;
        }
        double v = 0;
        if (!gm_scan_number(c, &v))
            return 0;
        if (isnan(v)) {
            gm_check_nomem(c);
            return 0;
        }
        gm_pack(c, v);
        if (c->status != GM_JSON_OK)
            return 0;
        gm_skip_ws(c);
        if (c->pos < c->n && c->s[c->pos] == ',') {
            c->pos++;
            continue;
        }
        if (c->pos < c->n && c->s[c->pos] == ']') {
            c->pos++;
            return 0;
        }
        char what[24];
        gm_describe_byte(c, what, sizeof what);
        gm_check_fail(c, c->pos, "expected ',' or ']' in an array, got %s", what);
        return 0;
    }
    /* an element that is not a number: the tree holds the array after all */
    pk->present = 0;
    for (size_t i = 0; i < pk->n && c->status == GM_JSON_OK; i++) {
        cJSON *item = cJSON_CreateNumber(pk->values[i]);
        if (item == NULL)
            gm_check_nomem(c);
        gm_attach(c, arr, NULL, item);
    }
    pk->n = 0;
    return c->status == GM_JSON_OK;
}

static void gm_check_array(gm_checker *c, int depth, cJSON *arr)
{
    int packing = c->pack_next;
    c->pack_next = 0;
    c->pos++;
    gm_skip_ws(c);
    if (c->pos < c->n && c->s[c->pos] == ']') {
        if (packing)
            c->packed->present = 1;
        c->pos++;
        return;
    }
    if (packing && !gm_check_array_packed(c, arr))
        return;
    for (;;) {

        cJSON *item = gm_check_value(c, depth + 1);
        if (c->status != GM_JSON_OK) {
            cJSON_Delete(item);
            return;
        }
        gm_attach(c, arr, NULL, item);
        if (gm_after_member(c, ']', "an array") <= 0)
            return;
    }
}

/* Checks one value at pos (after whitespace); depth is the nesting level a
 * container starting here would have.  With build, returns the value's
 * tree (possibly partial when the status is no longer GM_JSON_OK: the
 * caller deletes it); NULL otherwise. */
static cJSON *gm_check_value(gm_checker *c, int depth)
{
    gm_skip_ws(c);
    if (c->pos >= c->n) {
        gm_check_fail(c, c->pos, "unexpected end of input, expected a value");
        return NULL;
    }
    c->n_values++;
    if (c->n_values > GM_JSON_MAX_VALUES) {
        gm_check_fail(c, c->pos, "more than %d values in one document", GM_JSON_MAX_VALUES);
        c->status = GM_JSON_ETOOBIG;
        return NULL;
    }
    unsigned char b = c->s[c->pos];
    if ((b == '{' || b == '[') && depth > GM_JSON_MAX_DEPTH) {
        gm_check_fail(c, c->pos, "nesting deeper than %d levels", GM_JSON_MAX_DEPTH);
        return NULL;
    }
    if (b != '[')
        c->pack_next = 0;
    cJSON *item;
    switch (b) {
    case '{':
        item = gm_new_container(c, 1);
        if (c->status == GM_JSON_OK)
            gm_check_object(c, depth, item);
        return item;
    case '[':
        item = gm_new_container(c, 0);
        if (c->status == GM_JSON_OK)
            gm_check_array(c, depth, item);
        return item;
    case '"':
        return gm_check_string_value(c);
    case 't':
        return gm_check_literal(c, "true");
    case 'f':
        return gm_check_literal(c, "false");
    case 'n':
        return gm_check_literal(c, "null");
    default:
        break;
    }
    if (b == '-' || (b >= '0' && b <= '9'))
        return gm_check_number(c);
    char what[24];
    gm_describe_byte(c, what, sizeof what);
    gm_check_fail(c, c->pos, "unexpected %s, expected a value", what);
    return NULL;
}

/* The checker's one pass; with build, *root receives the tree (NULL on
 * any failure). */
static int gm_json_run(const char *text, size_t length, int build, const char *pack_member,
                       gm_json_numbers *packed, cJSON **root, gm_json_error *err)
{
    gm_checker c;
    memset(&c, 0, sizeof c);
    c.s = (const unsigned char *)text;
    c.n = length;
    c.err = err;
    c.build = build;
    c.pack_member = pack_member;
    c.packed = packed;
    if (packed != NULL)
        memset(packed, 0, sizeof *packed);
    cJSON *tree = NULL;
    if (root != NULL)
        *root = NULL;
    if (length >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0) {
        gm_check_fail(&c, 0, "a byte-order mark is not allowed");
        return c.status;
    }
    gm_skip_ws(&c);
    if (c.pos >= c.n) {
        gm_check_fail(&c, c.pos, "the body is empty, expected a JSON value");
        return c.status;
    }
    tree = gm_check_value(&c, 1);
    if (c.status == GM_JSON_OK) {
        gm_skip_ws(&c);
        if (c.pos < c.n) {
            char what[24];
            gm_describe_byte(&c, what, sizeof what);
            gm_check_fail(&c, c.pos, "unexpected %s after the JSON value", what);
        }
    }
    free(c.keys);
    free(c.arena);
    if (c.status != GM_JSON_OK) {
        cJSON_Delete(tree);
        tree = NULL;
        gm_json_numbers_free(packed);
    }
    if (root != NULL)
        *root = tree;
    return c.status;
}

int gm_json_check(const char *text, size_t length, gm_json_error *err)
{
    return gm_json_run(text, length, 0, NULL, NULL, NULL, err);
}

int gm_json_parse(const char *text, size_t length, cJSON **root, gm_json_error *err)
{
    return gm_json_run(text, length, 1, NULL, NULL, root, err);
}

int gm_json_parse_packed(const char *text, size_t length, const char *member, cJSON **root,
                         gm_json_numbers *packed, gm_json_error *err)
{
    return gm_json_run(text, length, 1, member, packed, root, err);
}

void gm_json_numbers_free(gm_json_numbers *packed)
{
    if (packed == NULL)
        return;
    cJSON_free(packed->values);
    memset(packed, 0, sizeof *packed);
}
