/* Rendering a solved request: the JSON response (the contract's "Response")
 * and the CSV table of its series.
 *
 * Never cJSON printing: numbers go through gm_write_double, so they
 * round-trip, and absent values (NAN) are written as null (JSON) or an empty
 * cell (CSV). */
#ifndef GM_API_RENDER_H
#define GM_API_RENDER_H

#include "buf.h"
#include "request.h"
#include "response_limits.h" /* GM_API_MAX_RESPONSE, GM_API_MAX_VALUES */

/* Writes the JSON response of req (its scene solved successfully), compact,
 * keys in the documented order, no trailing newline.  Returns out's status. */
int gm_render_json(const gm_request *req, gm_buf *out);

/* Writes the series of req as CSV: a header row (t, then one column per
 * series, names quoted per RFC 4180 when needed), then one row per time,
 * rows separated by "\n" with no newline after the last.  Returns out's
 * status. */
int gm_render_csv(const gm_request *req, gm_buf *out);

#endif
