/* The command-line programs' simulation progress line (see simulate_progress.h). */
#include "simulate_progress.h"

#include <math.h>
#include <stdio.h>

int gm_simulate_progress_line(char *out, size_t size, double *last, const char *label,
                              const char *replicas, const gm_dsmc_progress *pr, int tty)
{
    if (pr->seconds < 2 || (!tty && pr->seconds - *last < 10))
        return 0;
    *last = pr->seconds;
    double done =
        pr->estimated_collisions > 0 ? (double)pr->collisions / pr->estimated_collisions : 0;
    snprintf(out, size,
             "%s%s: %zu/%zu %s done, %.3g collisions (~%.0f%% of the estimate), %.3g "
             "collisions/s on %zu threads, %.0f s%s",
             tty ? "\r" : "", label, pr->replicas_done, pr->replicas, replicas,
             (double)pr->collisions, 100 * fmin(done, 1), (double)pr->collisions / pr->seconds,
             pr->threads, pr->seconds, tty ? "\033[K" : "\n");
    return 1;
}
