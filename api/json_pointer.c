/* JSON Pointer (RFC 6901) over a cJSON tree (json_pointer.h). */
#include "json_pointer.h"

#include <cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "json_write.h"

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
