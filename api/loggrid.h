/* Log-spaced grids whose decades are exact.
 *
 * A grid from 0.01 to 1e6 in 5 points is 0.01, 1, 100, 1e4, 1e6: a user
 * reads those and compares them with numbers typed by hand.  from * exp(j
 * ln(to/from) / (n-1)) gives 0.9999999999999996 and 99.99999999999991
 * instead, since ln(to/from) and exp each round.  Where the exponent of ten
 * of a point is an integer (to/from a power of ten and j of the right
 * multiple), the point is computed as a power of ten: exactly 10^k (the
 * double nearest it) when from is a power of ten, otherwise from times or
 * divided by 10^k, one rounding.  Every other point keeps the exp form. */
#ifndef GM_API_LOGGRID_H
#define GM_API_LOGGRID_H

#include <stddef.h>

/* Point j (0 < j < last) of the log grid from..to (both > 0, finite) with
 * last + 1 points; the endpoints themselves are from and to. */
double gm_log_grid_point(double from, double to, size_t j, size_t last);

/* The same for every inner point: out[j] = gm_log_grid_point(from, to, j,
 * last) for 0 < j < last, with the decades of to/from found once (the
 * per-point call spends most of its time finding them again). */
void gm_log_grid_fill(double from, double to, size_t last, double *out);

#endif
