/* The clock and the sort of the standalone cost benchmarks (bench/extended_cost.c, tracer_cost.c,
 * kinetic_cost.c): a monotonic wall time in seconds, and a comparison of doubles for qsort (the
 * medians of their tables). */
#ifndef GM_BENCH_TIME_H
#define GM_BENCH_TIME_H

#include <time.h>

static inline double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

#endif
