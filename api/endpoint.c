/* The endpoints' names and the reply's content types (endpoint.h). */
#include "endpoint.h"

#include <stdlib.h>
#include <string.h>

const char gm_type_json[] = "application/json";
const char gm_type_csv[] = "text/csv; charset=utf-8";
const char gm_type_problem[] = "application/problem+json";

static const char *const gm_endpoint_names[] = {
    [GM_ENDPOINT_TEMPERATURES] = "temperatures",
    [GM_ENDPOINT_DIFFUSION] = "diffusion",
    [GM_ENDPOINT_MSD] = "msd",
    [GM_ENDPOINT_SWEEP] = "sweep",
    [GM_ENDPOINT_SIMULATE] = "simulate",
};
#define GM_N_ENDPOINTS ((int)(sizeof gm_endpoint_names / sizeof gm_endpoint_names[0]))

int gm_endpoint_from_name(const char *name)
{
    if (name == NULL)
        return -1;
    for (int i = 0; i < GM_N_ENDPOINTS; i++)
        if (gm_endpoint_names[i] != NULL && strcmp(name, gm_endpoint_names[i]) == 0)
            return i;
    return -1;
}

const char *gm_endpoint_name(gm_endpoint endpoint)
{
    if ((int)endpoint < 0 || (int)endpoint >= GM_N_ENDPOINTS || !gm_endpoint_names[endpoint])
        return "unknown";
    return gm_endpoint_names[endpoint];
}

void gm_api_reply_free(gm_api_reply *reply)
{
    if (reply == NULL)
        return;
    free(reply->body);
    reply->body = NULL;
    reply->length = 0;
}

/* Every complete body ends with one newline, so that the CLI can print
 * exactly the body the server sends and a terminal shows it cleanly. */
