/* The resources granmixd serves: one table from path to what answers it,
 * and the fixed bodies of the GET resources. */
#ifndef GM_SRV_ROUTES_H
#define GM_SRV_ROUTES_H

#include <stddef.h>

#include "api/handle.h"

typedef enum {
    GM_ROUTE_HEALTHZ,
    GM_ROUTE_VERSION,
    GM_ROUTE_OPENAPI,
    GM_ROUTE_EXAMPLE,
    GM_ROUTE_METRICS, /* GET /metrics (server/metrics.h) */
    GM_ROUTE_COMPUTE, /* POST, answered by gm_api_handle */
    GM_ROUTE_STATIC   /* GET / and the dashboard's files (server/static.h) */
} gm_route_kind;

typedef struct gm_route {
    const char *path;
    gm_route_kind kind;
    gm_endpoint endpoint;     /* GM_ROUTE_COMPUTE only */
    const char *allow;        /* the Allow header: methods accepted */
    const char *cors_methods; /* Access-Control-Allow-Methods */
} gm_route;

/* The route of an exact path (no query string, no trailing slash), or NULL.
 * The path of a dashboard file (web/assets.h) gives the GM_ROUTE_STATIC
 * route. */
const gm_route *gm_route_find(const char *path);

/* 1 when method is one of route->allow (HEAD goes with GET). */
int gm_route_allows(const gm_route *route, const char *method);

/* The GET /v1/version body:
 *   {"version":"0.1.0","api":"v1","microhttpd":"0.9.75","gsl":"2.7.1","cjson":"1.7.15"}\n
 * malloc'ed (free it) and NUL-terminated, length in *length; NULL out of memory. */
char *gm_route_version_body(size_t *length);

/* Like every body granmixd sends, it ends with a newline. */
#define GM_HEALTHZ_BODY "{\"status\":\"ok\"}\n"

#endif
