/* A request: the JSON body of POST /v1/{temperatures,diffusion,msd} checked
 * field by field and turned into a gm_scene ready for gm_scene_solve.
 *
 * Validation collects every error in one pass (see problem.h): wrong type,
 * missing or unknown field -> 400; value out of range or not computable ->
 * 422; the body not being JSON at all -> 400 invalid-json with the byte
 * offset.  The request format is the contract's "Request" section; where the
 * contract is silent: counts (species, times) and enum values ("py", "hcs",
 * ...) are values (422), times is required for msd (400) and for CSV output
 * (422), and a time grid object must have from, to and points. */
#ifndef GM_API_REQUEST_H
#define GM_API_REQUEST_H

#include <stddef.h>

#include "core/scene.h"
#include "endpoint.h"
#include "problem.h"

struct cJSON;

/* Longest species name, in bytes of UTF-8. */
#define GM_API_NAME_MAX 64

/* Warnings of the api layer itself (unused fields); more are summarised. */
#define GM_API_MAX_WARNINGS 16

typedef struct gm_request {
    gm_endpoint endpoint;
    gm_format format;
    gm_scene *scene; /* owned; inputs filled, mixture prepared */
    char *names;     /* owned; species k's name at names + k * (GM_API_NAME_MAX + 1) */
    int has_times;   /* "times" was given (possibly empty) */
    size_t n_warnings;
    char warnings[GM_API_MAX_WARNINGS][GM_WARNING_SIZE];
} gm_request;

/* Parses and validates body[0..length) for endpoint, and builds the scene.
 * Returns 0 with req filled (free it with gm_request_free), or -1 with prob
 * concluded (a problem document to send; req is then empty, but freeing it
 * is harmless).  opts may be NULL (JSON, default compute budget); the
 * budget sets scene->deadline from now. */
int gm_request_parse(gm_request *req, gm_endpoint endpoint, const char *body, size_t length,
                     const gm_api_options *opts, gm_problem *prob);

/* The same from a parsed tree (borrowed: nothing in req points into it once
 * this returns).  gm_request_parse is gm_request_read_json followed by this;
 * a sweep calls it once per grid point on its edited copy of the base. */
int gm_request_from_json(gm_request *req, gm_endpoint endpoint, const struct cJSON *root,
                         const gm_api_options *opts, gm_problem *prob);

/* Checks body[0..length) (no NUL byte, strict RFC 8259, at most
 * GM_JSON_MAX_VALUES values) and parses it.  Returns the tree (free it with
 * cJSON_Delete), or NULL with prob set: 400 invalid-json, 413 past the value
 * bound, 503 out of memory. */
struct cJSON *gm_request_read_json(const char *body, size_t length, gm_problem *prob);

/* Species k's name (NUL-terminated). */
const char *gm_request_name(const gm_request *req, size_t k);

/* "a number", "a string", "an array", "an object", "true", "false" or
 * "null": the type of a JSON value, for "got ..." in error details. */
const char *gm_json_type_name(const struct cJSON *v);

/* Reads a number item: a wrong type is a shape error (what describes the
 * expected value), a non-finite one (1e999) a value error, both added to p
 * at ptr.  Returns 1 and sets *out when item holds a finite number. */
int gm_json_number(const struct cJSON *item, const char *ptr, const char *what, gm_problem *p,
                   double *out);

/* Frees what the request owns and empties it; an empty request is a no-op. */
void gm_request_free(gm_request *req);

#endif
