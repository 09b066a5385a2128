/* The cost of the /metrics counters on the request path: nanoseconds per
 * gm_metrics_request + gm_metrics_compute pair, one thread and two threads
 * hammering the same counters (the worst case: every request on the same
 * route and status, so the same cache lines), medians of 7 runs.  Run by
 * `make bench-metrics`; compare with a request's own cost (tens of
 * microseconds for the cheapest, GET /healthz over loopback). */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "server/metrics.h"
#include "core/clock.h"

#define CALLS 2000000

static gm_metrics *m;

static void *hammer(void *arg)
{
    (void)arg;
    int route = gm_metrics_route_index("/v1/msd", 0);
    for (int i = 0; i < CALLS; i++) {
        gm_metrics_request(m, route, 200, 1e-4 + (double)(i & 1023) * 1e-7);
        gm_metrics_compute(m, GM_ENDPOINT_MSD, 5e-5, 0);
    }
    return NULL;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double run(int threads)
{
    double t[7];
    for (int r = 0; r < 7; r++) {
        pthread_t th[2];
        double t0 = gm_clock_seconds();
        for (int k = 0; k < threads; k++)
            pthread_create(&th[k], NULL, hammer, NULL);
        for (int k = 0; k < threads; k++)
            pthread_join(th[k], NULL);
        t[r] = (gm_clock_seconds() - t0) / CALLS * 1e9; /* ns per request per thread */
    }
    qsort(t, 7, sizeof t[0], cmp);
    printf("| %d | %.1f | %.1f | %.1f |\n", threads, t[3], t[0], t[6]);
    return t[3];
}

int main(void)
{
    m = gm_metrics_alloc();
    if (m == NULL)
        return 1;
    printf("| threads | ns per request (median of 7) | min | max |\n|---|---|---|---|\n");
    run(1);
    run(2);
    size_t n = 0;
    char *text = gm_metrics_render(m, 0, 0, &n);
    printf("\nexposition after %d requests: %zu bytes\n", 7 * 3 * CALLS, n);
    free(text);
    gm_metrics_free(m);
    return 0;
}
