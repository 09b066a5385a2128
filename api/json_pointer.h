/* JSON Pointer (RFC 6901): the paths a sweep's axes name in its base. */
#ifndef GM_API_JSON_POINTER_H
#define GM_API_JSON_POINTER_H

#include <stddef.h>

struct cJSON;

/* Resolves the RFC 6901 pointer in root.  Returns the value (borrowed), or
 * NULL with a phrase in why (what is wrong at which token). */
struct cJSON *gm_json_pointer_get(struct cJSON *root, const char *pointer, char *why,
                                  size_t why_size);

#endif
