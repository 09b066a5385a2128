/* The inside of a sweep, shared by the files that do its jobs:
 *   sweep.c         opening (the body, the base), running every point, the
 *                   streamed output and the buffered reply
 *   sweep_grid.c    the axes: their paths, values and grids
 *   sweep_csv.c     the CSV table and the JSON pieces of a point
 *   sweep_shard.c   shards and the closing meta
 *   json_pointer.c  the paths into the base (RFC 6901)
 * Not part of the API: only these files include it. */
#ifndef GM_API_SWEEP_IMPL_H
#define GM_API_SWEEP_IMPL_H

#include <cJSON.h>

#include "buf.h"
#include "core/dsmc.h"
#include "problem.h"
#include "request.h"
#include "sweep.h"

#ifndef GM_VERSION
#define GM_VERSION "unknown"
#endif

#define GM_COUNT(a) (sizeof(a) / sizeof((a)[0]))

/* Room kept below GM_SWEEP_MAX_BYTES for the closing piece (meta). */
#define GM_SWEEP_TRAILER_RESERVE 4096

/* Longest axis path accepted, in bytes. */
#define GM_SWEEP_PATH_MAX 256

typedef struct gm_axis {
    char *path;     /* owned copy of the pointer */
    double *values; /* owned */
    size_t n;
    cJSON *target; /* the number in the base that this axis sets (borrowed) */
} gm_axis;

struct gm_sweep {
    cJSON *root; /* the parsed body (owned); base lives inside it */
    cJSON *base;
    gm_endpoint endpoint;
    gm_format format;
    int continuation;
    gm_axis axes[GM_SWEEP_MAX_AXES];
    size_t n_axes;
    double budget;           /* seconds */
    double deadline;         /* gm_clock_seconds() value */
    double simulate_seconds; /* opts->simulate_seconds (the CLI: no limit) */
    size_t simulate_threads;
    unsigned long long *collisions; /* the caller's collision counter (metrics), or NULL */

    /* a shard (gm_sweep_set_shard): points [first, end) of shard k of n;
     * n = 0: the whole sweep */
    size_t shard_k, shard_n, first, end;
    size_t q; /* the point being written */

    /* from the base, for the CSV header and the continuation arrays */
    size_t n_species; /* 0 when base.species is not a usable array */
    int has_times;

    /* continuation: the HCS of the previous point and of the first point of
     * the previous row; one block of 4 * n_species doubles */
    double *prev_T_tr, *prev_T_rot, *row_T_tr, *row_T_rot;
    int have_prev, have_row;

    size_t sent;           /* bytes emitted */
    int too_large;         /* the output ceiling was reached */
    double expected_bytes; /* the output's size by gm_check_size's estimate */
    size_t too_large_points;
    size_t csv_mid; /* CSV cells between "status" and "error" */
    gm_sweep_stats stats;
};

/* sweep_grid.c */
void gm_parse_axis(gm_sweep *sw, const cJSON *obj, size_t i, gm_problem *p);
double gm_base_times(const gm_sweep *sw);
void gm_check_size(gm_sweep *sw, size_t n_points, gm_problem *p);
int gm_base_shape(gm_sweep *sw);

/* sweep_csv.c */
void gm_put_axes(const gm_sweep *sw, gm_buf *b);
void gm_csv_header(gm_sweep *sw, gm_buf *b);
void gm_csv_row_start(const gm_sweep *sw, const double *values, int status, gm_buf *b);
void gm_csv_point(const gm_sweep *sw, const double *values, const gm_request *req,
                  const gm_dsmc_result *res, gm_buf *b);
void gm_csv_failed(const gm_sweep *sw, const double *values, const gm_problem *p, gm_buf *b);
void gm_point_open(const gm_sweep *sw, const size_t *index, const double *values, gm_buf *b);

/* sweep_shard.c */
void gm_put_meta(const gm_sweep *sw, gm_buf *b);

#endif
