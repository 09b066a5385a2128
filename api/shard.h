/* Shards of a sweep, for clusters: `granmix sweep --shard K/N FILE` writes
 * one shard (gm_sweep_set_shard), `granmix merge SHARDS...` joins them into
 * exactly the bytes the whole sweep writes, in JSON, CSV or NDJSON.
 *
 * A shard file is three parts:
 *   {"granmix_shard":{"version","shard","of","first","end","points","format"}}\n
 *   the sweep's opening piece (axes, or the CSV header) and the pieces of
 *   points [first, end), byte for byte as the whole sweep writes them;
 *   \n{"granmix_shard_end":{counters of these points, head_bytes,
 *   body_bytes}}\n
 * The merge checks that the shards are the N of one sweep (same version,
 * format, grid, opening piece, endpoint, budget and continuation; every K
 * once; sizes as stated), writes the opening piece once, the points in
 * order, and the closing meta from the summed counters. */
#ifndef GM_API_SHARD_H
#define GM_API_SHARD_H

#include <stddef.h>

#include "buf.h"
#include "endpoint.h"
#include "sweep_meta.h"

/* The header line of shard k of n (points [first, end) of points). */
void gm_shard_put_header(gm_buf *b, size_t k, size_t n, size_t first, size_t end, size_t points,
                         gm_format format);

/* The trailer ("\n" and its line) of a shard whose opening piece took
 * head_bytes and whose points took body_bytes. */
void gm_shard_put_trailer(gm_buf *b, const gm_sweep_meta *meta, size_t head_bytes,
                          size_t body_bytes);

/* Joins the n shard files data[i] (len[i] bytes each, any order) into out.
 * Returns 0, or -1 with a sentence in why (which file, what is wrong). */
int gm_shard_merge(const char *const *data, const size_t *len, size_t n, gm_buf *out, char *why,
                   size_t why_size);

#endif
