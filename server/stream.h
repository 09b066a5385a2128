/* Streaming a sweep as NDJSON (POST /v1/sweep, Accept: application/x-ndjson):
 * each grid point's line goes out as soon as it is computed.
 *
 * The compute thread (producer) appends the sweep's output to a stream; the
 * connection's response reads from it through libmicrohttpd's content
 * reader (chunked encoding).  When the reader finds nothing to send it
 * suspends the connection, and the producer resumes it with the next
 * line, so nobody busy-waits.  When the client goes away the response is
 * freed, the producer's next write fails and the sweep stops: an
 * abandoned sweep costs at most one more point.
 *
 * The stream is shared by the two sides (reference counted under a mutex);
 * the request itself is never touched by the producer once the response
 * exists. */
#ifndef GM_SRV_STREAM_H
#define GM_SRV_STREAM_H

#include "api/handle.h"

struct gm_request;
struct gm_stream;

/* Runs on a pool thread for a sweep that asked for NDJSON.  When the sweep
 * request is refused (or memory runs out) it fills rq->reply and returns
 * 0: the caller answers it like any reply.  Otherwise it hands the
 * connection to the stream (phase GM_RQ_STREAM, connection resumed),
 * computes the sweep into it and returns 1; the caller must not touch rq
 * after that. */
struct gm_budget;
/* The stream's buffer draws on budget (the server's --max-memory account):
 * when it refuses, the stream ends there (the producer's write fails, as
 * when the client goes away).  body_charge: what rq's body holds in the
 * budget, given back once the body is freed. */
int gm_stream_sweep(struct gm_request *rq, const gm_api_options *opts, struct gm_budget *budget,
                    size_t body_charge);

/* Called by the request handler in phase GM_RQ_STREAM: queues the
 * streaming response (200, application/x-ndjson).  Returns the result of
 * queueing. */
int gm_stream_respond(struct gm_request *rq);

/* Releases a stream whose response was never queued (the request ended
 * first); the producer stops at its next write.  NULL is a no-op. */
void gm_stream_abandon(struct gm_stream *st);

#endif
