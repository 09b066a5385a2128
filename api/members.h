/* Reading a JSON object's members against the names a schema allows: the
 * one loop every part of a request (the request itself, its species,
 * pairs, times, a sweep and its axes, a simulation) goes through, so an
 * unknown field is reported the same way everywhere. */
#ifndef GM_API_MEMBERS_H
#define GM_API_MEMBERS_H

#include <stddef.h>

#include "problem.h"

struct cJSON;

/* Sorts the members of object obj into slots[i] by names[i] (NULL where
 * absent) and reports every member whose key is not among names as an
 * unknown field of path (400, "allowed: a, b, c").  Returns how many were
 * unknown. */
size_t gm_members_collect(const struct cJSON *obj, const char *path, const char *const *names,
                          size_t n, const struct cJSON **slots, gm_problem *p);

/* Lists names as "a, b, c" (each in double quotes when quote) into out,
 * cut at size. */
void gm_members_list(char *out, size_t size, const char *const *names, size_t n, int quote);

/* How much of a user's text a message quotes (UTF-8 characters). */
#define GM_QUOTE_MAX 48

#endif
