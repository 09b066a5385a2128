/* Route table and GET bodies (see routes.h). */
#include "server/routes.h"

#include <cjson/cJSON.h>
#include <gsl/gsl_version.h>
#include <microhttpd.h>
#include <stdlib.h>
#include <string.h>

#include "web/assets.h"

#define GET_ALLOW "GET, HEAD, OPTIONS"
#define POST_ALLOW "POST, OPTIONS"

static const gm_route routes[] = {
    {"/healthz", GM_ROUTE_HEALTHZ, GM_ENDPOINT_TEMPERATURES, GET_ALLOW, "GET, HEAD"},
    {"/v1/version", GM_ROUTE_VERSION, GM_ENDPOINT_TEMPERATURES, GET_ALLOW, "GET, HEAD"},
    {"/openapi.json", GM_ROUTE_OPENAPI, GM_ENDPOINT_TEMPERATURES, GET_ALLOW, "GET, HEAD"},
    {"/v1/example", GM_ROUTE_EXAMPLE, GM_ENDPOINT_TEMPERATURES, GET_ALLOW, "GET, HEAD"},
    {"/metrics", GM_ROUTE_METRICS, GM_ENDPOINT_TEMPERATURES, GET_ALLOW, "GET, HEAD"},
    {"/v1/temperatures", GM_ROUTE_COMPUTE, GM_ENDPOINT_TEMPERATURES, POST_ALLOW, "POST"},
    {"/v1/diffusion", GM_ROUTE_COMPUTE, GM_ENDPOINT_DIFFUSION, POST_ALLOW, "POST"},
    {"/v1/msd", GM_ROUTE_COMPUTE, GM_ENDPOINT_MSD, POST_ALLOW, "POST"},
    {"/v1/sweep", GM_ROUTE_COMPUTE, GM_ENDPOINT_SWEEP, POST_ALLOW, "POST"},
    {"/v1/simulate", GM_ROUTE_COMPUTE, GM_ENDPOINT_SIMULATE, POST_ALLOW, "POST"},
};

static const gm_route static_route = {"/", GM_ROUTE_STATIC, GM_ENDPOINT_TEMPERATURES, GET_ALLOW,
                                      "GET, HEAD"};

const gm_route *gm_route_find(const char *path)
{
    if (path == NULL)
        return NULL;
    for (size_t i = 0; i < sizeof routes / sizeof routes[0]; i++) {
        if (strcmp(routes[i].path, path) == 0)
            return &routes[i];
    }
    if (gm_web_asset_find(path) != NULL)
        return &static_route;
    return NULL;
}

int gm_route_allows(const gm_route *route, const char *method)
{
    if (strcmp(method, MHD_HTTP_METHOD_OPTIONS) == 0)
        return 1;
    if (route->kind == GM_ROUTE_COMPUTE)
        return strcmp(method, MHD_HTTP_METHOD_POST) == 0;
    return strcmp(method, MHD_HTTP_METHOD_GET) == 0 || strcmp(method, MHD_HTTP_METHOD_HEAD) == 0;
}

char *gm_route_version_body(size_t *length)
{
    cJSON *o = cJSON_CreateObject();
    if (o == NULL)
        return NULL;
    int ok = cJSON_AddStringToObject(o, "version", GM_VERSION) != NULL &&
             cJSON_AddStringToObject(o, "api", "v1") != NULL &&
             cJSON_AddStringToObject(o, "microhttpd", MHD_get_version()) != NULL &&
             cJSON_AddStringToObject(o, "gsl", GSL_VERSION) != NULL &&
             cJSON_AddStringToObject(o, "cjson", cJSON_Version()) != NULL;
    char *text = ok ? cJSON_PrintUnformatted(o) : NULL;
    cJSON_Delete(o);
    if (text == NULL)
        return NULL;
    /* One byte more for the newline every body ends with. */
    size_t n = strlen(text);
    char *line = malloc(n + 2);
    if (line != NULL)
        memcpy(line, text, n);
    cJSON_free(text);
    if (line == NULL)
        return NULL;
    line[n] = '\n';
    line[n + 1] = '\0';
    *length = n + 1;
    return line;
}
