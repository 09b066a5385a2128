/* The dispatch table of the endpoints: each is a gm_endpoint_handler
 * (pipeline.h); a new endpoint is one line here and its module. */
#include "handle.h"

#include <string.h>

#include "pipeline.h"
#include "problem.h"
#include "simulate.h"
#include "sweep.h"

/* The sweep and the simulation read their endpoint from the body. */
static void sweep_entry(gm_endpoint endpoint, const char *body, size_t length,
                        const gm_api_options *opts, gm_api_reply *reply)
{
    (void)endpoint;
    gm_sweep_handle(body, length, opts, reply);
}

static void simulate_entry(gm_endpoint endpoint, const char *body, size_t length,
                           const gm_api_options *opts, gm_api_reply *reply)
{
    (void)endpoint;
    gm_simulate_handle(body, length, opts, reply);
}

static gm_endpoint_handler *const handlers[] = {
    [GM_ENDPOINT_TEMPERATURES] = gm_pipeline_handle, [GM_ENDPOINT_DIFFUSION] = gm_pipeline_handle,
    [GM_ENDPOINT_MSD] = gm_pipeline_handle,          [GM_ENDPOINT_SWEEP] = sweep_entry,
    [GM_ENDPOINT_SIMULATE] = simulate_entry,
};

void gm_api_handle(gm_endpoint endpoint, const char *body, size_t length,
                   const gm_api_options *opts, gm_api_reply *reply)
{
    memset(reply, 0, sizeof *reply);
    if ((int)endpoint < 0 || (size_t)endpoint >= sizeof handlers / sizeof handlers[0] ||
        handlers[endpoint] == NULL) {
        gm_problem p;
        gm_problem_init(&p);
        gm_problem_set(&p, 404, "not-found", "Unknown endpoint", "unknown endpoint %d",
                       (int)endpoint);
        gm_api_reply_problem(reply, &p);
        gm_problem_free(&p);
    } else {
        handlers[endpoint](endpoint, body, length, opts, reply);
    }
    gm_api_end_with_newline(reply);
}
