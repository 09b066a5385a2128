/* The one clock of the program: monotonic seconds, for deadlines, timing
 * and the server's idle and linger limits.  Every layer reads time through
 * this function, so a deadline set in one layer is compared in another on
 * the same scale. */
#ifndef GM_CLOCK_H
#define GM_CLOCK_H

/* CLOCK_MONOTONIC in seconds (about 25 ns a call through the vDSO). */
double gm_clock_seconds(void);

#endif
