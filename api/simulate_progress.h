/* The progress line the command-line programs (granmix simulate, granmix-mpi
 * simulate) write on stderr while a simulation runs: one formatter, so both
 * say the same thing the same way. */
#ifndef GM_API_SIMULATE_PROGRESS_H
#define GM_API_SIMULATE_PROGRESS_H

#include <stddef.h>

#include "core/dsmc.h"

/* Formats the line for pr into out (size bytes) and returns 1, or returns 0
 * when no line is due: nothing for runs that end within a couple of
 * seconds, and when stderr is not a terminal (tty 0) one line every ten
 * seconds at most (*last holds the time of the previous line).  On a
 * terminal the line rewrites itself in place.  label names the program
 * ("granmix simulate"), replicas what the counts are of ("replicas"). */
int gm_simulate_progress_line(char *out, size_t size, double *last, const char *label,
                              const char *replicas, const gm_dsmc_progress *pr, int tty);

#endif
