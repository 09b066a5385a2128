/* What a sweep reports about itself: its counters and the closing "meta"
 * object.  Its own header because the sweep writes it and the shard merge
 * (api/shard.h) reads it back, and the sweep uses the shard writer: with
 * the types here neither of the two includes the other. */
#ifndef GM_API_SWEEP_META_H
#define GM_API_SWEEP_META_H

#include <stddef.h>

#include "endpoint.h"

/* Ceiling of the whole output, as of any single response (64 MiB). */
#define GM_SWEEP_MAX_BYTES ((size_t)64 << 20)

/* What a finished sweep did (for meta, tests and benchmarks). */
typedef struct gm_sweep_stats {
    size_t points;        /* grid points */
    size_t done;          /* points emitted so far */
    size_t succeeded;     /* with a response */
    size_t failed;        /* with a problem document */
    size_t out_of_budget; /* of the failed: not computed, the budget had run out */
    long hcs_iterations;  /* HCS iterations over all points */
    double seconds;       /* wall time of gm_sweep_run */
} gm_sweep_stats;

/* Everything the closing "meta" of a sweep says, for merging shards. */
typedef struct gm_sweep_meta {
    gm_endpoint endpoint;
    gm_format format;
    int continuation;
    double budget;
    gm_sweep_stats stats; /* points: the whole grid; the others: the points written */
    int too_large;
    size_t too_large_points;
} gm_sweep_meta;

/* Writes meta's JSON ("meta":{...}) as the sweep writes it. */
struct gm_buf;
void gm_sweep_put_meta(struct gm_buf *b, const gm_sweep_meta *meta);

#endif
