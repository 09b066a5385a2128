/* Shards of a sweep and its closing meta (sweep_impl.h). */
#include "sweep_impl.h"

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "buf.h"
#include "core/dsmc.h"
#include "core/limits.h"
#include "core/scene.h"
#include "csv.h"
#include "json_pointer.h"
#include "json_write.h"
#include "loggrid.h"
#include "members.h"
#include "numwriter.h"
#include "pipeline.h"
#include "problem.h"
#include "render.h"
#include "request.h"
#include "shard.h"
#include "simulate.h"

void gm_sweep_meta_of(const gm_sweep *sw, gm_sweep_meta *m)
{
    memset(m, 0, sizeof *m);
    m->endpoint = sw->endpoint;
    m->format = sw->format;
    m->continuation = sw->continuation;
    m->budget = sw->budget;
    m->stats = sw->stats;
    m->too_large = sw->too_large;
    m->too_large_points = sw->too_large_points;
}

void gm_put_meta(const gm_sweep *sw, gm_buf *b)
{
    gm_sweep_meta m;
    gm_sweep_meta_of(sw, &m);
    gm_sweep_put_meta(b, &m);
}

int gm_sweep_set_shard(gm_sweep *sw, size_t k, size_t n)
{
    if (n < 1 || k < 1 || k > n)
        return -1;
    sw->shard_k = k;
    sw->shard_n = n;
    sw->first = (size_t)((unsigned long long)sw->stats.points * (k - 1) / n);
    sw->end = (size_t)((unsigned long long)sw->stats.points * k / n);
    return 0;
}
