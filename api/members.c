/* Members of a JSON object against the allowed names (members.h). */
#include "members.h"

#include <cJSON.h>
#include <stdio.h>
#include <string.h>

#include "json_write.h"

void gm_members_list(char *out, size_t size, const char *const *names, size_t n, int quote)
{
    size_t used = 0;
    out[0] = '\0';
    for (size_t i = 0; i < n && used < size; i++) {
        int w =
            snprintf(out + used, size - used, quote ? "%s\"%s\"" : "%s%s", i ? ", " : "", names[i]);
        if (w < 0)
            break;
        used += (size_t)w;
    }
}

size_t gm_members_collect(const cJSON *obj, const char *path, const char *const *names, size_t n,
                          const cJSON **slots, gm_problem *p)
{
    size_t unknown = 0;
    for (size_t i = 0; i < n; i++)
        slots[i] = NULL;
    const cJSON *m;
    cJSON_ArrayForEach (m, obj) {
        size_t i = 0;
        while (i < n && strcmp(m->string, names[i]) != 0)
            i++;
        if (i < n) {
            slots[i] = m; /* keys are unique: the strict checker saw to it */
            continue;
        }
        char allowed[256];
        gm_members_list(allowed, sizeof allowed, names, n, 0);
        size_t len = strlen(m->string);
        size_t shown = gm_utf8_prefix(m->string, len, GM_QUOTE_MAX);
        gm_problem_add_key(p, GM_PROBLEM_SHAPE, path, m->string,
                           "unknown field \"%.*s\"%s; allowed: %s", (int)shown, m->string,
                           shown < len ? "..." : "", allowed);
        unknown++;
    }
    return unknown;
}
