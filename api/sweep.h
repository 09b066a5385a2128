/* Sweeps: one endpoint (temperatures, diffusion or msd) over a grid of one
 * or two request parameters.  POST /v1/sweep and `granmix sweep`.
 *
 *   {"endpoint": "diffusion",
 *    "base": { ...a request... },
 *    "axes": [{"path": "/restitution/normal", "values": [0.1, 0.5, 0.9]},
 *             {"path": "/species/1/mass", "from": 1, "to": 1000, "points": 7,
 *              "spacing": "log"}],
 *    "continuation": true}
 *
 * Each axis names a number in the base request by a JSON Pointer (RFC 6901)
 * and lists its values, explicitly or as a grid (spacing "linear", the
 * default, or "log"; from > to runs downwards).  Every grid point is the
 * base with those numbers replaced, run through the very path of a single
 * request (api/run.h): it gets the endpoint's response or its own problem
 * document, and one bad point never fails the sweep.  Points run in
 * row-major order, the last axis fastest.
 *
 * Continuation (default on): a point with an HCS start begins its HCS
 * search at the solution of its neighbour (the previous point of its row;
 * the first point of a row starts from the first point of the previous
 * row).  Same answers to round-off, fewer iterations, and the hard regions
 * (beta -> -1, heavy tracers) become a walk along the solution branch.
 * With "continuation": false every point is solved from scratch, and each
 * response is byte for byte the endpoint's.
 *
 * Bounds: at most GM_SWEEP_MAX_POINTS points and GM_SWEEP_MAX_BYTES of
 * output (refused up front, 422 at /axes, when the base says it would be
 * more; a point past the ceiling gets a 422 sweep-too-large document).
 * The compute budget (gm_api_options.compute_seconds) covers the whole
 * sweep: once it has run out, every remaining point gets a 503
 * budget-exceeded problem document without being computed, and the sweep
 * still ends normally (status 200, all points listed).
 *
 * "endpoint": "simulate" sweeps simulations: each point is the response of
 * POST /v1/simulate for that request (the base holds "simulation"; axes
 * may vary /simulation/seed or /simulation/particles too), its theory
 * continued like the others; each point's simulation is checked against
 * what is left of the sweep's budget (422 simulation-too-large for that
 * point) and stopped at its deadline (503).  In CSV, after each species'
 * msd come the simulated series sim_T_tr, sim_T_tr_err, sim_T_rot,
 * sim_T_rot_err, sim_msd, sim_msd_err, sim_vacf, sim_vacf_err.
 *
 * Output, by format:
 *   JSON    {"axes":[{"path","values"}...],"points":[{"index","values",
 *           "response"|"error"}...],"meta":{...}}
 *   NDJSON  the same pieces one per line: {"axes":[...]}, then one line per
 *           point as it is computed, then {"meta":{...}}
 *   CSV     a flat table: the axis values, status, then the t = 0 values
 *           (no "times" in the base) or one row per time with the series
 *           (with "times"); a failed point is one row with its status and
 *           the problem's detail in the last column.
 *
 * Thread-safe: a sweep owns everything it uses. */
#ifndef GM_API_SWEEP_H
#define GM_API_SWEEP_H

#include <stddef.h>

#include "endpoint.h"
#include "sweep_meta.h"

struct cJSON;

#define GM_SWEEP_MAX_AXES 2

/* Most grid points in one sweep: 10 000 points of a 3-species diffusion
 * request take about a second. */
#define GM_SWEEP_MAX_POINTS 10000

typedef struct gm_sweep gm_sweep;

/* Receives the output, piece by piece, in order.  Returns 0 to go on, or
 * nonzero to stop the sweep (its reader has gone away). */
typedef int (*gm_sweep_emit)(void *ctx, const char *data, size_t length);

/* Parses and checks a sweep request body (the strict JSON rules of any
 * request; the axes are resolved in the base).  Returns the sweep, ready
 * to run, or NULL with reply holding the problem document (400, 413, 422
 * or 503).  opts may be NULL; opts->format picks JSON, CSV or NDJSON, and
 * the compute budget starts now. */
gm_sweep *gm_sweep_open(const char *body, size_t length, const gm_api_options *opts,
                        gm_api_reply *reply);

/* The Content-Type of the sweep's output (a static string). */
const char *gm_sweep_content_type(const gm_sweep *sw);

/* Computes every point and hands the output to emit as it goes.  Returns
 * 0 when the whole output was emitted, 1 when emit asked to stop.  Call it
 * once per sweep. */
int gm_sweep_run(gm_sweep *sw, gm_sweep_emit emit, void *ctx);

/* Counters of the sweep so far. */
void gm_sweep_get_stats(const gm_sweep *sw, gm_sweep_stats *stats);

/* Makes sw compute shard k of n (1 <= k <= n) when it runs: the points
 * [P (k-1)/n, P k/n) of the P in row-major order (a shard may be empty).
 * Its output (api/shard.h) is a header line, the part of the sweep's
 * output that these points make, and a trailer line with its counters;
 * gm_shard_merge joins the n shards into the bytes of the whole sweep.
 * With continuation, the points before the shard are solved again (theory
 * only, not written) so that every point starts from the same guess as in
 * the whole sweep.  Call before gm_sweep_run.  Returns 0, or -1 when k, n
 * are out of range. */
int gm_sweep_set_shard(gm_sweep *sw, size_t k, size_t n);

/* The meta of sw so far, and its JSON ("meta":{...}) as the sweep writes
 * it. */
void gm_sweep_meta_of(const gm_sweep *sw, gm_sweep_meta *meta);

/* Frees the sweep; NULL is a no-op. */
void gm_sweep_free(gm_sweep *sw);

/* open + run into one buffer + free: the whole reply of POST /v1/sweep
 * (gm_api_handle with GM_ENDPOINT_SWEEP calls this). */
void gm_sweep_handle(const char *body, size_t length, const gm_api_options *opts,
                     gm_api_reply *reply);

#endif
