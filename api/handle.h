/* The whole request path in one call: JSON request bytes in, HTTP status,
 * content type and body bytes out.  The CLI and the server both call this and
 * nothing else for computing, so they return the same bytes for the same
 * request (the CLI prints the body; the server sends it).
 *
 * gm_api_handle looks the endpoint up in a dispatch table (handle.c): the
 * single-request endpoints run the pipeline (api/pipeline.h), the sweep and
 * the simulation their own modules, which build on the pipeline too.
 * Nothing below includes this header, so the layers go one way:
 *
 *   endpoint.h <- request, render <- pipeline <- sweep, simulate <- handle
 *
 * Thread-safe: no global mutable state; every call owns its objects. */
#ifndef GM_API_HANDLE_H
#define GM_API_HANDLE_H

#include <stddef.h>

#include "endpoint.h"

/* Parses, validates, computes and renders one request.  Always fills reply
 * (a problem document on any failure) unless memory runs out, in which case
 * reply->body is NULL and status is 503.  opts may be NULL. */
void gm_api_handle(gm_endpoint endpoint, const char *body, size_t length,
                   const gm_api_options *opts, gm_api_reply *reply);

#endif
