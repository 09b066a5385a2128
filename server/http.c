/* The HTTP daemon and the request state machine (see http.h). */
#include "server/http.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <cjson/cJSON.h>
#include <microhttpd.h>
#include <netdb.h>
#include <netinet/in.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "api/budget.h"
#include "api/buf.h"
#include "api/example.h"
#include "api/handle.h"
#include "api/staged.h"
#include "server/auth.h"
#include "server/bindhint.h"
#include "server/compute.h"
#include "server/conns.h"
#include "server/cors.h"
#include "server/guard.h"
#include "server/headers.h"
#include "server/linger.h"
#include "server/log.h"
#include "server/metrics.h"
#include "server/request.h"
#include "server/routes.h"
#include "server/static.h"
#include "server/stream.h"
#include "web/assets.h"
#include "core/clock.h"

struct gm_server {
    const gm_config *cfg;
    struct MHD_Daemon *daemon;
    gm_pool *pool;
    gm_conns *conns;
    gm_guard *guard;        /* the request deadline */
    gm_metrics *metrics;    /* GET /metrics (server/metrics.h) */
    gm_linger *linger;      /* drains connections answered before their body */
    atomic_size_t inflight; /* requests between their head and completion */
    gm_budget budget;       /* memory held by requests (--max-memory; api/budget.h) */
    atomic_int stopping;
    /* the listening socket handed back by MHD_quiesce_daemon: shut down at
     * once (new connections are refused) but closed only after the daemon
     * stopped, since its worker threads may still name it in epoll_ctl */
    MHD_socket quiesced_fd;
    int pooling; /* this server runs the pool of response buffers */
    char address[80];
    char *version_body;
    size_t version_length;
    char *example_body;
    size_t example_length;
};

/* Largest response buffer kept for reuse: the 1e4-point responses (about
 * 1 MB) and less; larger ones are rare and freed. */
#define GM_RESPONSE_POOL_BLOCK ((size_t)4 << 20)

static const gm_header retry_after[] = {{MHD_HTTP_HEADER_RETRY_AFTER, "1"}, {NULL, NULL}};

int gm_server_cors_enabled(const gm_server *srv) { return gm_cors_enabled(&srv->cfg->cors); }

int gm_server_stopping(gm_server *srv) { return atomic_load(&srv->stopping); }

/* ---- memory held by requests ------------------------------------------- */

/* Accounts n more bytes to rq if the server's total stays within
 * --max-memory.  Returns 0, or -1 (nothing accounted) past it. */
static int mem_take(gm_request *rq, size_t n)
{
    if (gm_buf_budget_take(&rq->srv->budget, n) != 0)
        return -1;
    rq->mem += n;
    return 0;
}

/* Gives back everything rq holds in the account. */
static void mem_release(gm_request *rq)
{
    gm_budget_give(&rq->srv->budget, rq->mem);
    rq->mem = 0;
}

/* The api's reply is in and the body gone: the reply is held until sent,
 * and counts from now on - its whole block, even past the limit (it is
 * computed; new requests wait).  The count goes with the body when it is
 * handed to libmicrohttpd (server/respond.c), and from there to the pool of
 * buffers or back to the budget. */
static void reply_hold(gm_request *rq)
{
    gm_body_free(&rq->body);
    mem_release(rq);
    rq->reply_counted = gm_buf_block_size(rq->reply.body);
    gm_budget_force(&rq->srv->budget, rq->reply_counted);
}

static const char mem_detail[] =
    "The server holds as much request and response data as it may (--max-memory); retry later.";

/* ---- compute jobs ------------------------------------------------------ */

/* Runs on a pool thread.  rq must not be touched after the resume: the
 * connection may complete (and rq be freed) at once. */
static void job_run(void *arg)
{
    gm_request *rq = arg;
    gm_server *srv = rq->srv; /* rq may be gone when the stream returns */
    gm_endpoint endpoint = rq->route->endpoint;
    double t0 = gm_clock_seconds();
    unsigned long long collisions = 0;
    gm_api_options opts;
    memset(&opts, 0, sizeof opts);
    opts.format = rq->format;
    opts.compute_seconds = rq->srv->cfg->compute_seconds;
    opts.collisions = &collisions;
    /* Every buffer the api grows for this request draws on the budget. */
    gm_budget *budget = &rq->srv->budget;
    gm_budget_bind(budget);
    if (rq->format == GM_FORMAT_NDJSON) {
        /* A sweep sent point by point as it is computed (server/stream.c);
         * rq is the connection's again once it has started.  Its body is
         * freed there, and the stream's lines are held only until sent. */
        size_t body_charge = rq->mem;
        rq->mem = 0;
        if (gm_stream_sweep(rq, &opts, budget, body_charge)) {
            gm_budget_bind(NULL);
            gm_metrics_compute(srv->metrics, endpoint, gm_clock_seconds() - t0, collisions);
            return;
        }
    } else if (rq->staged != NULL) {
        /* Parsed on the HTTP thread already (compute_here): solve it. */
        gm_staged *st = rq->staged;
        rq->staged = NULL;
        gm_staged_restart_budget(st, opts.compute_seconds);
        gm_staged_finish(st, &rq->reply);
    } else {
        gm_api_handle(rq->route->endpoint, rq->body.data != NULL ? rq->body.data : "", rq->body.len,
                      &opts, &rq->reply);
    }
    gm_metrics_compute(srv->metrics, endpoint, gm_clock_seconds() - t0, collisions);
    gm_budget_bind(NULL);
    reply_hold(rq);
    atomic_store(&rq->phase, GM_RQ_REPLY);
    MHD_resume_connection(rq->conn);
}

/* Largest body parsed on an HTTP thread, before its cost is known: about
 * 10 ns a byte. */
#define GM_INLINE_MAX_BODY (64u << 10)

/* Parses rq on this HTTP thread and, when the api estimates it takes less
 * than --inline-seconds (api/cost.h: a closed-form temperatures, diffusion
 * or msd request of modest size), computes it here too, without the
 * hand-off to the pool (no suspend and resume, no thread woken).  Every
 * limit of the pool holds: it takes a place among the --max-inflight
 * computations (gm_pool_enter; /metrics counts it), its buffers draw on the
 * memory budget, the compute budget bounds it, and the access log and
 * metrics see it as any other.  Only while no other computation is in
 * flight: under load the pool's threads compute while the HTTP threads go
 * on reading and sending (measured: at 16 connections on 2 cores, computing
 * every cheap request here gave 5-20 % fewer requests per second).
 * Returns 1 with rq->reply filled (phase GM_RQ_REPLY: computed here, or the
 * request's problem document), or 0 when it is for the pool: a stream, a
 * sweep, a simulation, a large body, another computation in flight, or too
 * costly by the estimate - then rq->staged holds the parsed request, so
 * that the pool does not parse it again. */
static int compute_here(gm_request *rq)
{
    gm_server *srv = rq->srv;
    const gm_config *cfg = srv->cfg;
    gm_endpoint endpoint = rq->route->endpoint;
    if (cfg->inline_seconds <= 0 || rq->format == GM_FORMAT_NDJSON ||
        (endpoint != GM_ENDPOINT_TEMPERATURES && endpoint != GM_ENDPOINT_DIFFUSION &&
         endpoint != GM_ENDPOINT_MSD) ||
        rq->body.len > GM_INLINE_MAX_BODY || gm_pool_enter(srv->pool, 1) != 0)
        return 0;
    gm_api_options opts;
    memset(&opts, 0, sizeof opts);
    opts.format = rq->format;
    opts.compute_seconds = cfg->compute_seconds;
    double t0 = gm_clock_seconds();
    gm_budget_bind(&srv->budget);
    memset(&rq->reply, 0, sizeof rq->reply);
    gm_staged *st = gm_staged_parse(endpoint, rq->body.data != NULL ? rq->body.data : "",
                                    rq->body.len, &opts, &rq->reply);
    int here = st == NULL || gm_staged_cost(st) <= cfg->inline_seconds;
    if (here && st != NULL)
        gm_staged_finish(st, &rq->reply);
    else if (!here)
        rq->staged = st; /* st NULL: rq->reply is its problem document */
    gm_budget_bind(NULL);
    gm_pool_leave(srv->pool);
    if (!here)
        return 0;
    gm_metrics_compute(srv->metrics, endpoint, gm_clock_seconds() - t0, 0);
    gm_metrics_on_http_thread(srv->metrics);
    reply_hold(rq);
    atomic_store(&rq->phase, GM_RQ_REPLY);
    return 1;
}

/* The pool stopped before the job ran: answer 503. */
static void job_cancel(void *arg)
{
    gm_request *rq = arg;
    gm_body_free(&rq->body);
    gm_staged_free(rq->staged);
    rq->staged = NULL;
    gm_api_problem_reply(&rq->reply, 503, "overloaded", "Server shutting down",
                         "The server stopped before this request was computed; retry later.");
    atomic_store(&rq->phase, GM_RQ_REPLY);
    MHD_resume_connection(rq->conn);
}

/* ---- the request head ---------------------------------------------------- */

static int respond_method_not_allowed(gm_request *rq)
{
    char detail[160];
    snprintf(detail, sizeof detail, "%s accepts %s only.", rq->route->path, rq->route->allow);
    const gm_header extra[] = {{MHD_HTTP_HEADER_ALLOW, rq->route->allow}, {NULL, NULL}};
    return gm_respond_problem(rq, MHD_HTTP_METHOD_NOT_ALLOWED, "method-not-allowed",
                              "Method not allowed", detail, extra);
}

/* OPTIONS: a CORS preflight from an allowed origin, or a plain answer. */
static int respond_options(gm_request *rq)
{
    const char *request_method = MHD_lookup_connection_value(
        rq->conn, MHD_HEADER_KIND, MHD_HTTP_HEADER_ACCESS_CONTROL_REQUEST_METHOD);
    if (rq->allow_origin[0] != '\0' && request_method != NULL) {
        const gm_header extra[] = {
            {MHD_HTTP_HEADER_ALLOW, rq->route->allow},
            {MHD_HTTP_HEADER_ACCESS_CONTROL_ALLOW_METHODS, rq->route->cors_methods},
            {MHD_HTTP_HEADER_ACCESS_CONTROL_ALLOW_HEADERS, GM_CORS_ALLOW_HEADERS},
            {MHD_HTTP_HEADER_ACCESS_CONTROL_MAX_AGE, GM_CORS_MAX_AGE},
            {NULL, NULL}};
        return gm_respond(rq, MHD_HTTP_NO_CONTENT, NULL, (char *)"", 0, 0, extra);
    }
    const gm_header extra[] = {{MHD_HTTP_HEADER_ALLOW, rq->route->allow}, {NULL, NULL}};
    return gm_respond(rq, MHD_HTTP_NO_CONTENT, NULL, (char *)"", 0, 0, extra);
}

static int respond_get(gm_request *rq)
{
    gm_server *srv = rq->srv;
    const char *json = "application/json";
    switch (rq->route->kind) {
    case GM_ROUTE_HEALTHZ:
        return gm_respond(rq, MHD_HTTP_OK, json, (char *)GM_HEALTHZ_BODY,
                          sizeof GM_HEALTHZ_BODY - 1, 0, NULL);
    case GM_ROUTE_VERSION:
        return gm_respond(rq, MHD_HTTP_OK, json, srv->version_body, srv->version_length, 0, NULL);
    case GM_ROUTE_OPENAPI: {
        /* api/openapi.json, embedded at build time with the dashboard */
        const gm_web_asset *doc = gm_web_asset_find("/openapi.json");
        if (doc == NULL)
            break;
        return gm_respond(rq, MHD_HTTP_OK, json, (char *)doc->data, doc->length, 0, NULL);
    }
    case GM_ROUTE_EXAMPLE:
        return gm_respond(rq, MHD_HTTP_OK, json, srv->example_body, srv->example_length, 0, NULL);
    case GM_ROUTE_STATIC:
        return gm_static_respond(rq);
    case GM_ROUTE_METRICS:
    case GM_ROUTE_COMPUTE:
        break;
    }
    return MHD_NO;
}

/* GET /metrics: the Prometheus text format (server/metrics.h). */
static int respond_metrics(gm_request *rq)
{
    gm_server *srv = rq->srv;
    size_t length = 0;
    /* This request is one of those in flight: not counted in its own scrape. */
    size_t inflight = atomic_load(&srv->inflight);
    char *text = gm_metrics_render(srv->metrics, inflight > 0 ? inflight - 1 : 0,
                                   gm_pool_load(srv->pool), &length);
    if (text == NULL)
        return gm_respond_problem(rq, MHD_HTTP_SERVICE_UNAVAILABLE, "overloaded",
                                  "Server overloaded", "Out of memory for the metrics.",
                                  retry_after);
    return gm_respond(rq, MHD_HTTP_OK, "text/plain; version=0.0.4; charset=utf-8", text, length,
                      GM_BODY_OWNED, NULL);
}

/* Copies the request id, or makes one up. */
static void take_request_id(gm_request *rq)
{
    const char *id = MHD_lookup_connection_value(rq->conn, MHD_HEADER_KIND, "X-Request-ID");
    if (gm_reqid_is_sane(id))
        snprintf(rq->request_id, sizeof rq->request_id, "%s", id);
    else
        gm_reqid_generate(rq->request_id);
}

/* Copies the Access-Control-Allow-Origin value for this request, if any. */
static void take_origin(gm_request *rq)
{
    rq->allow_origin[0] = '\0';
    if (!gm_cors_enabled(&rq->srv->cfg->cors))
        return;
    const char *origin =
        MHD_lookup_connection_value(rq->conn, MHD_HEADER_KIND, MHD_HTTP_HEADER_ORIGIN);
    const char *allow = gm_cors_allow(&rq->srv->cfg->cors, origin);
    if (allow != NULL && strlen(allow) < sizeof rq->allow_origin)
        snprintf(rq->allow_origin, sizeof rq->allow_origin, "%s", allow);
}

/* Every check that needs no body, on the head of the request.  Either
 * queues an answer or moves to GM_RQ_BODY.  framing has been checked. */
static int request_head(gm_request *rq, const gm_framing *f)
{
    gm_server *srv = rq->srv;
    const gm_config *cfg = srv->cfg;
    gm_framing framing = *f;

    if (rq->connrec == NULL || rq->connrec->over) {
        rq->close_after = 1;
        const char *detail =
            rq->connrec != NULL && rq->connrec->over == 2
                ? "Too many connections from this address are open; close some or retry later."
                : "The server holds as many connections as it serves; retry later.";
        return gm_respond_problem(rq, MHD_HTTP_SERVICE_UNAVAILABLE, "overloaded",
                                  "Server overloaded", detail, retry_after);
    }
    /* The Host must be one of ours (server/hosts.h): DNS rebinding. */
    const char *host = MHD_lookup_connection_value(rq->conn, MHD_HEADER_KIND, MHD_HTTP_HEADER_HOST);
    if (!gm_hosts_allowed(&cfg->hosts, host)) {
        rq->close_after = 1;
        return gm_respond_problem(
            rq, MHD_HTTP_MISDIRECTED_REQUEST, "misdirected-request", "Misdirected request",
            "This server does not answer to that Host name; it serves loopback names and "
            "addresses and the hosts given with --allowed-host.",
            NULL);
    }
    /* An answer given before a body is read leaves the connection unusable. */
    if (framing.chunked || (framing.has_length && framing.length > 0))
        rq->close_after = 1;

    /* Bearer token, when configured (server/auth.h): before the route, so
     * that an unauthenticated client learns nothing of what is served. */
    rq->route = gm_route_find(rq->path);
    /* The dashboard's own files are the same for everyone and hold no
     * data: served without a token, so that the page can ask for one. */
    int open_page = rq->route != NULL && rq->route->kind == GM_ROUTE_STATIC &&
                    (strcmp(rq->method, MHD_HTTP_METHOD_GET) == 0 ||
                     strcmp(rq->method, MHD_HTTP_METHOD_HEAD) == 0);
    int auth = open_page
                   ? GM_AUTH_OK
                   : gm_auth_check(&cfg->auth, rq->method, rq->path,
                                   MHD_lookup_connection_value(rq->conn, MHD_HEADER_KIND,
                                                               MHD_HTTP_HEADER_AUTHORIZATION));
    if (auth != GM_AUTH_OK)
        return gm_auth_respond(rq, auth);

    if (rq->route == NULL) {
        return gm_respond_problem(rq, MHD_HTTP_NOT_FOUND, "not-found", "Not found",
                                  "No resource at this path; GET /openapi.json lists them.", NULL);
    }
    if (!gm_route_allows(rq->route, rq->method))
        return respond_method_not_allowed(rq);
    if (strcmp(rq->method, MHD_HTTP_METHOD_OPTIONS) == 0)
        return respond_options(rq);

    int compute = rq->route->kind == GM_ROUTE_COMPUTE;
    const char *accept =
        MHD_lookup_connection_value(rq->conn, MHD_HEADER_KIND, MHD_HTTP_HEADER_ACCEPT);
    if (rq->route->kind == GM_ROUTE_STATIC)
        return gm_static_respond(rq); /* the page, whatever the Accept */
    if (rq->route->kind == GM_ROUTE_METRICS)
        return respond_metrics(rq); /* text, whatever the Accept (scrapers vary) */
    int sweep = compute && rq->route->endpoint == GM_ENDPOINT_SWEEP;
    unsigned offered = sweep ? GM_OFFER_CSV | GM_OFFER_NDJSON : compute ? GM_OFFER_CSV : 0;
    gm_accept chosen = gm_headers_negotiate(accept, offered);
    if (chosen == GM_ACCEPT_NONE) {
        return gm_respond_problem(
            rq, MHD_HTTP_NOT_ACCEPTABLE, "not-acceptable", "Not acceptable",
            sweep     ? "This resource is available as application/json, text/csv or "
                        "application/x-ndjson."
            : compute ? "This resource is available as application/json or text/csv."
                      : "This resource is available as application/json only.",
            NULL);
    }
    if (!compute)
        return respond_get(rq);

    rq->format = chosen == GM_ACCEPT_CSV      ? GM_FORMAT_CSV
                 : chosen == GM_ACCEPT_NDJSON ? GM_FORMAT_NDJSON
                                              : GM_FORMAT_JSON;
    /* A body must say it is JSON (server/headers.h: cross-site requests);
     * a POST without one is the API's to refuse (400, empty body). */
    int has_body = framing.chunked || (framing.has_length && framing.length > 0);
    if (has_body && !gm_headers_json_content_type(framing.content_type)) {
        static const gm_header accept_post[] = {{"Accept-Post", "application/json"}, {NULL, NULL}};
        return gm_respond_problem(
            rq, MHD_HTTP_UNSUPPORTED_MEDIA_TYPE, "unsupported-media-type", "Unsupported media type",
            "The body must be JSON, sent with Content-Type application/json (or "
            "application/*+json); with curl add -H 'Content-Type: application/json', since "
            "-d sends a form type.",
            accept_post);
    }
    if (framing.has_length && framing.length > cfg->max_body) {
        char detail[160];
        snprintf(detail, sizeof detail, "The body is %llu bytes; the limit is %zu bytes.",
                 (unsigned long long)framing.length, cfg->max_body);
        return gm_respond_problem(rq, MHD_HTTP_CONTENT_TOO_LARGE, "payload-too-large",
                                  "Payload too large", detail, NULL);
    }
    /* Full already: say so before reading a body that would be refused. */
    if (mem_take(rq, framing.has_length ? (size_t)framing.length : 0) != 0) {
        return gm_respond_problem(rq, MHD_HTTP_SERVICE_UNAVAILABLE, "overloaded",
                                  "Server overloaded", mem_detail, retry_after);
    }
    if (gm_pool_load(srv->pool) >= cfg->max_inflight) {
        return gm_respond_problem(rq, MHD_HTTP_SERVICE_UNAVAILABLE, "overloaded",
                                  "Server overloaded",
                                  "As many computations as the server queues are in flight; "
                                  "retry later.",
                                  retry_after);
    }
    rq->close_after = 0;
    gm_body_init(&rq->body, cfg->max_body);
    if (framing.has_length && gm_body_reserve(&rq->body, (size_t)framing.length) != GM_BODY_OK)
        rq->body_nomem = 1;
    atomic_store(&rq->phase, GM_RQ_BODY);
    return MHD_YES;
}

/* ---- the body and the hand-over -------------------------------------------- */

/* Takes one chunk of body; the ceiling is checked before it is appended. */
static int request_chunk(gm_request *rq, const char *data, size_t size)
{
    if (rq->body_too_big || rq->body_nomem) {
        /* Chunked bodies have no length up front, and libmicrohttpd takes no
         * answer in the middle of a body, so the 413 goes out once the body
         * ends.  Up to GM_LINGER_BYTES more are dropped to get there; past
         * that the connection is closed without an answer. */
        rq->discarded += size;
        return rq->discarded > GM_LINGER_BYTES ? MHD_NO : MHD_YES;
    }
    /* A chunked body is accounted as it comes; a Content-Length was on the
     * head.  A full account drops the body and answers 503 at its end. */
    if (!rq->framing.has_length && size <= rq->body.max - rq->body.len && mem_take(rq, size) != 0) {
        rq->body_nomem = 1;
        rq->discarded = size;
        gm_body_free(&rq->body);
        return MHD_YES;
    }
    int rc = gm_body_append(&rq->body, data, size);
    if (rc == GM_BODY_TOO_BIG) {
        rq->body_too_big = 1;
        rq->discarded = size;
        gm_body_free(&rq->body);
    } else if (rc == GM_BODY_NOMEM) {
        rq->body_nomem = 1;
        gm_body_free(&rq->body);
    }
    return MHD_YES;
}

/* The whole body is in: refuse, or hand the request to the pool. */
static int request_body_done(gm_request *rq)
{
    gm_server *srv = rq->srv;
    if (rq->body_too_big) {
        char detail[128];
        snprintf(detail, sizeof detail, "The body is over the limit of %zu bytes.",
                 srv->cfg->max_body);
        rq->close_after = 1;
        return gm_respond_problem(rq, MHD_HTTP_CONTENT_TOO_LARGE, "payload-too-large",
                                  "Payload too large", detail, NULL);
    }
    if (rq->body_nomem) {
        return gm_respond_problem(rq, MHD_HTTP_SERVICE_UNAVAILABLE, "overloaded",
                                  "Server overloaded", mem_detail, retry_after);
    }
    gm_guard_mark(srv->guard, rq->connrec != NULL ? rq->connrec->guard : NULL, GM_GUARD_BUSY);
    if (compute_here(rq))
        return gm_respond_reply(rq);
    /* Suspend first: the job may finish and resume before submit returns. */
    atomic_store(&rq->phase, GM_RQ_COMPUTE);
    MHD_suspend_connection(rq->conn);
    gm_job job = {job_run, job_cancel, rq};
    if (gm_pool_submit(srv->pool, &job) != 0) {
        gm_body_free(&rq->body);
        gm_staged_free(rq->staged);
        rq->staged = NULL;
        gm_api_problem_reply(&rq->reply, MHD_HTTP_SERVICE_UNAVAILABLE, "overloaded",
                             "Server overloaded",
                             "As many computations as the server queues are in flight; retry "
                             "later.");
        atomic_store(&rq->phase, GM_RQ_REPLY);
        MHD_resume_connection(rq->conn);
    }
    return MHD_YES;
}

/* The first call of a request.  A message with a body is checked now, so
 * that a refusal goes out before the body is read (the connection is then
 * closed).  One without a body is answered on the next call: libmicrohttpd
 * closes the connection after any answer queued on the first call, and
 * keep-alive matters for small requests. */
static int request_first(gm_request *rq)
{
    const char *why = NULL;
    int framing_ok = gm_headers_framing(rq->conn, &rq->framing, &why) == 0;
    /* The head is in: from now on the deadline is the body's, if any. */
    int has_body =
        framing_ok && (rq->framing.chunked || (rq->framing.has_length && rq->framing.length > 0));
    gm_guard_mark(rq->srv->guard, rq->connrec != NULL ? rq->connrec->guard : NULL,
                  has_body ? GM_GUARD_READING : GM_GUARD_BUSY);
    if (!framing_ok) {
        rq->close_after = 1; /* the next request on this connection cannot be found */
        if (rq->connrec != NULL)
            rq->connrec->linger = 1;
        return gm_respond_problem(rq, MHD_HTTP_BAD_REQUEST, "bad-request", "Bad request", why,
                                  NULL);
    }
    if (has_body) {
        int r = request_head(rq, &rq->framing);
        /* Answered before the body: the body is drained after the close
         * so that the client can read the answer (server/linger.h). */
        if (atomic_load(&rq->phase) == GM_RQ_ANSWERED && rq->connrec != NULL)
            rq->connrec->linger = 1;
        return r;
    }
    atomic_store(&rq->phase, GM_RQ_HEAD);
    return MHD_YES;
}

/* ---- libmicrohttpd callbacks --------------------------------------------------- */

static enum MHD_Result on_request(void *cls, struct MHD_Connection *conn, const char *url,
                                  const char *method, const char *version, const char *upload_data,
                                  size_t *upload_data_size, void **con_cls)
{
    gm_server *srv = cls;
    gm_request *rq = *con_cls;
    (void)version;

    if (rq == NULL) {
        rq = calloc(1, sizeof *rq);
        if (rq == NULL)
            return MHD_NO; /* no memory even to say so: close */
        *con_cls = rq;
        atomic_fetch_add(&srv->inflight, 1);
        rq->srv = srv;
        rq->cors_enabled = gm_cors_enabled(&srv->cfg->cors);
        rq->stopping = &srv->stopping;
        rq->conn = conn;
        rq->t0 = gm_clock_seconds();
        snprintf(rq->method, sizeof rq->method, "%s", method);
        snprintf(rq->path, sizeof rq->path, "%s", url);
        const union MHD_ConnectionInfo *info =
            MHD_get_connection_info(conn, MHD_CONNECTION_INFO_SOCKET_CONTEXT);
        rq->connrec = info != NULL ? info->socket_context : NULL;
        take_request_id(rq);
        take_origin(rq);
        return (enum MHD_Result)request_first(rq);
    }

    switch ((gm_rq_phase)atomic_load(&rq->phase)) {
    case GM_RQ_HEAD:
        /* No body: the head's checks, then at once what a body's end does. */
        if (request_head(rq, &rq->framing) != MHD_YES)
            return MHD_NO;
        if (atomic_load(&rq->phase) == GM_RQ_BODY)
            return (enum MHD_Result)request_body_done(rq);
        return MHD_YES;
    case GM_RQ_BODY:
        if (*upload_data_size != 0) {
            size_t n = *upload_data_size;
            *upload_data_size = 0;
            return (enum MHD_Result)request_chunk(rq, upload_data, n);
        }
        return (enum MHD_Result)request_body_done(rq);
    case GM_RQ_REPLY:
        return (enum MHD_Result)gm_respond_reply(rq);
    case GM_RQ_STREAM:
        return (enum MHD_Result)gm_stream_respond(rq);
    case GM_RQ_COMPUTE:
        return MHD_YES; /* a spurious call while suspended: wait */
    case GM_RQ_ANSWERED:
        /* Body data after an early answer: drop it. */
        *upload_data_size = 0;
        return MHD_YES;
    }
    return MHD_NO;
}

static const char *termination_name(enum MHD_RequestTerminationCode toe)
{
    switch (toe) {
    case MHD_REQUEST_TERMINATED_COMPLETED_OK:
        return NULL;
    case MHD_REQUEST_TERMINATED_WITH_ERROR:
        return "error";
    case MHD_REQUEST_TERMINATED_TIMEOUT_REACHED:
        return "timeout";
    case MHD_REQUEST_TERMINATED_DAEMON_SHUTDOWN:
        return "shutdown";
    case MHD_REQUEST_TERMINATED_READ_ERROR:
        return "read-error";
    case MHD_REQUEST_TERMINATED_CLIENT_ABORT:
        return "client-abort";
    }
    return "unknown";
}

static void on_completed(void *cls, struct MHD_Connection *conn, void **con_cls,
                         enum MHD_RequestTerminationCode toe)
{
    gm_server *srv = cls;
    gm_request *rq = *con_cls;
    (void)conn;
    if (rq == NULL)
        return;
    *con_cls = NULL;
    /* By path: a request refused before its route was looked up (401)
     * still counts under the route it asked for. */
    gm_metrics_request(
        srv->metrics,
        gm_metrics_route_index(rq->path, rq->route != NULL && rq->route->kind == GM_ROUTE_STATIC),
        rq->status, gm_clock_seconds() - rq->t0);
    gm_access a;
    a.method = rq->method;
    a.path = rq->path;
    a.status = rq->status;
    a.bytes = rq->bytes;
    a.micros = (long long)((gm_clock_seconds() - rq->t0) * 1e6);
    a.request_id = rq->request_id;
    a.remote = rq->connrec != NULL && rq->connrec->remote[0] != '\0' ? rq->connrec->remote : NULL;
    a.outcome = termination_name(toe);
    gm_log_access(&a);
    mem_release(rq);
    gm_body_free(&rq->body);
    if (rq->reply.body != NULL) /* computed, never sent */
        gm_budget_give(&srv->budget, rq->reply_counted);
    gm_api_reply_free(&rq->reply);
    gm_stream_abandon(rq->stream); /* only set when the stream never started */
    gm_staged_free(rq->staged);    /* parsed, and the pool never ran it */
    /* Waiting for the next request head on this connection, if any. */
    gm_guard_mark(srv->guard, rq->connrec != NULL ? rq->connrec->guard : NULL, GM_GUARD_WAITING);
    free(rq);
    atomic_fetch_sub(&srv->inflight, 1);
}

static void on_connection(void *cls, struct MHD_Connection *conn, void **socket_context,
                          enum MHD_ConnectionNotificationCode toe)
{
    gm_server *srv = cls;
    if (toe == MHD_CONNECTION_NOTIFY_STARTED) {
        const union MHD_ConnectionInfo *info =
            MHD_get_connection_info(conn, MHD_CONNECTION_INFO_CLIENT_ADDRESS);
        gm_conn *slot = gm_conns_open(srv->conns, info != NULL ? info->client_addr : NULL);
        const union MHD_ConnectionInfo *fd =
            MHD_get_connection_info(conn, MHD_CONNECTION_INFO_CONNECTION_FD);
        if (slot != NULL) {
            slot->fd = fd != NULL ? (int)fd->connect_fd : -1;
            slot->linger = 0;
            slot->guard = gm_guard_open(srv->guard, slot->fd);
        }
        *socket_context = slot;
    } else {
        /* Before libmicrohttpd closes the socket (see guard.h). */
        gm_conn *slot = *socket_context;
        if (slot != NULL)
            gm_guard_close(srv->guard, slot->guard);
        /* libmicrohttpd closes its descriptor; a duplicate keeps the
         * socket open while what the client still sends is drained. */
        if (slot != NULL && slot->linger && slot->fd >= 0)
            gm_linger_add(srv->linger, fcntl(slot->fd, F_DUPFD_CLOEXEC, 0));
        gm_conns_close(srv->conns, *socket_context);
        *socket_context = NULL;
    }
}

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
/* libmicrohttpd's own messages, as life-cycle lines. */
static void on_mhd_log(void *cls, const char *fmt, va_list ap)
{
    char text[512];
    (void)cls;
    vsnprintf(text, sizeof text, fmt, ap);
    size_t n = strlen(text);
    while (n > 0 && (text[n - 1] == '\n' || text[n - 1] == '\r'))
        text[--n] = '\0';
    gm_log_info("microhttpd: %s", text);
}
#pragma GCC diagnostic pop

/* ---- start and stop ------------------------------------------------------------ */

/* Resolves cfg->bind (numeric or a name, "[::1]" allowed) into ss. */
static int resolve_bind(const gm_config *cfg, struct sockaddr_storage *ss, socklen_t *len,
                        char *err, size_t errlen)
{
    char host[256];
    snprintf(host, sizeof host, "%s", cfg->bind);
    size_t n = strlen(host);
    if (n >= 2 && host[0] == '[' && host[n - 1] == ']') {
        memmove(host, host + 1, n - 2);
        host[n - 2] = '\0';
    }
    struct addrinfo hints, *res = NULL;
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE;
    int rc = getaddrinfo(host, NULL, &hints, &res);
    if (rc != 0 || res == NULL) {
        snprintf(err, errlen, "cannot resolve --bind %s: %s", cfg->bind, gai_strerror(rc));
        return -1;
    }
    memcpy(ss, res->ai_addr, res->ai_addrlen);
    *len = res->ai_addrlen;
    freeaddrinfo(res);
    if (ss->ss_family == AF_INET)
        ((struct sockaddr_in *)(void *)ss)->sin_port = htons((uint16_t)cfg->port);
    else if (ss->ss_family == AF_INET6)
        ((struct sockaddr_in6 *)(void *)ss)->sin6_port = htons((uint16_t)cfg->port);
    else {
        snprintf(err, errlen, "--bind %s is neither IPv4 nor IPv6", cfg->bind);
        return -1;
    }
    return 0;
}

gm_server *gm_server_start(const gm_config *cfg, char *err, size_t errlen)
{
    gm_server *srv = calloc(1, sizeof *srv);
    if (srv != NULL)
        srv->quiesced_fd = MHD_INVALID_SOCKET;
    if (srv == NULL) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    srv->cfg = cfg;
    atomic_init(&srv->inflight, 0);
    gm_budget_init(&srv->budget, cfg->max_memory);
    atomic_init(&srv->stopping, 0);

    struct sockaddr_storage ss;
    socklen_t sslen = 0;
    if (resolve_bind(cfg, &ss, &sslen, err, errlen) != 0) {
        free(srv);
        return NULL;
    }

    unsigned hard_total = cfg->max_connections + gm_conns_headroom(cfg->max_connections);
    unsigned hard_ip = cfg->per_ip_connections + gm_conns_headroom(cfg->per_ip_connections);
    if (hard_ip > hard_total)
        hard_ip = hard_total;
    if (hard_total < cfg->threads)
        hard_total = cfg->threads;
    srv->version_body = gm_route_version_body(&srv->version_length);
    srv->example_body = gm_example_request(&srv->example_length);
    srv->conns = gm_conns_alloc(hard_total, cfg->max_connections, cfg->per_ip_connections);
    srv->pool = gm_pool_start(cfg->workers, cfg->max_inflight);
    srv->guard = gm_guard_start(hard_total, cfg->request_seconds);
    srv->metrics = gm_metrics_alloc();
    srv->linger = gm_linger_start(hard_total);
    /* Response buffers reused through libmicrohttpd's free callback, counted
     * in the budget (api/buf.h): a few per thread that renders or sends. */
    if (gm_buf_pool_start(&srv->budget, 2 * ((size_t)cfg->threads + cfg->workers),
                          GM_RESPONSE_POOL_BLOCK) != 0) {
        snprintf(err, errlen, "a server already runs in this process");
        gm_server_stop(srv);
        return NULL;
    }
    srv->pooling = 1;
    if (srv->metrics == NULL || srv->version_body == NULL || srv->example_body == NULL ||
        srv->conns == NULL || srv->pool == NULL || srv->guard == NULL || srv->linger == NULL) {
        snprintf(err, errlen, "out of memory or threads at start-up");
        gm_server_stop(srv);
        return NULL;
    }

    unsigned flags = MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_EPOLL | MHD_ALLOW_SUSPEND_RESUME |
                     MHD_USE_ERROR_LOG;
    if (ss.ss_family == AF_INET6)
        flags |= MHD_USE_IPv6;
    srv->daemon = MHD_start_daemon(
        flags, (uint16_t)cfg->port, NULL, NULL, on_request, srv, MHD_OPTION_EXTERNAL_LOGGER,
        on_mhd_log, NULL, MHD_OPTION_SOCK_ADDR, (struct sockaddr *)&ss, MHD_OPTION_THREAD_POOL_SIZE,
        (unsigned)cfg->threads, MHD_OPTION_CONNECTION_LIMIT, hard_total,
        MHD_OPTION_PER_IP_CONNECTION_LIMIT, hard_ip, MHD_OPTION_CONNECTION_TIMEOUT,
        (unsigned)cfg->timeout, MHD_OPTION_CONNECTION_MEMORY_LIMIT, cfg->memory_limit,
        MHD_OPTION_NOTIFY_COMPLETED, on_completed, srv, MHD_OPTION_NOTIFY_CONNECTION, on_connection,
        srv, MHD_OPTION_END);
    if (srv->daemon == NULL) {
        gm_bind_hint((const struct sockaddr *)&ss, sslen, cfg->bind, cfg->port, err, errlen);
        gm_server_stop(srv);
        return NULL;
    }

    const union MHD_DaemonInfo *info = MHD_get_daemon_info(srv->daemon, MHD_DAEMON_INFO_BIND_PORT);
    unsigned port = info != NULL && info->port != 0 ? info->port : cfg->port;
    char host[INET6_ADDRSTRLEN] = "?";
    if (ss.ss_family == AF_INET)
        inet_ntop(AF_INET, &((struct sockaddr_in *)(void *)&ss)->sin_addr, host, sizeof host);
    else
        inet_ntop(AF_INET6, &((struct sockaddr_in6 *)(void *)&ss)->sin6_addr, host, sizeof host);
    snprintf(srv->address, sizeof srv->address, ss.ss_family == AF_INET6 ? "[%s]:%u" : "%s:%u",
             host, port);
    return srv;
}

const char *gm_server_address(const gm_server *srv) { return srv->address; }

void gm_server_quiesce(gm_server *srv)
{
    atomic_store(&srv->stopping, 1);
    if (srv->daemon != NULL) {
        MHD_socket fd = MHD_quiesce_daemon(srv->daemon);
        if (fd != MHD_INVALID_SOCKET) {
            shutdown(fd, SHUT_RDWR); /* stops listening: new connections are refused */
            srv->quiesced_fd = fd;
        }
    }
}

size_t gm_server_inflight(gm_server *srv) { return atomic_load(&srv->inflight); }

void gm_server_stop(gm_server *srv)
{
    if (srv == NULL)
        return;
    atomic_store(&srv->stopping, 1);
    /* In this order: the caller has stopped accepting and waited for the
     * requests in flight (gm_server_quiesce, gm_server_inflight).  The pool
     * is drained: running jobs finish and resume their connections, queued
     * ones are answered 503, and a request arriving now on a kept-alive
     * connection is refused by a pool that still exists - so no connection
     * is left suspended when the daemon stops (libmicrohttpd aborts on
     * that).  Then the daemon stops (every connection closed, every
     * request completed), and only then is the pool freed. */
    gm_pool_drain(srv->pool);
    if (srv->daemon != NULL)
        MHD_stop_daemon(srv->daemon);
    if (srv->quiesced_fd != MHD_INVALID_SOCKET)
        close(srv->quiesced_fd);
    gm_pool_free(srv->pool);
    if (srv->pooling)
        gm_buf_pool_stop(); /* every response has been destroyed */
    gm_guard_free(srv->guard);
    gm_linger_free(srv->linger);
    gm_conns_free(srv->conns);
    gm_metrics_free(srv->metrics);
    free(srv->version_body);
    free(srv->example_body);
    free(srv);
}
