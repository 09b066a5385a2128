/* The size limits of a response, which the request's validation checks
 * before any computing and the renderer enforces while writing. */
#ifndef GM_API_RESPONSE_LIMITS_H
#define GM_API_RESPONSE_LIMITS_H

#include <stddef.h>

/* Ceiling of one response body: past it rendering fails with
 * GM_BUF_TOO_BIG, never a truncated document. */
#define GM_API_MAX_RESPONSE ((size_t)64 << 20)

/* Most numbers (series values and times) one response may hold; a number
 * takes at most 25 bytes with its comma, so this keeps within the ceiling.
 * Requests past it are refused before any computing (422 at /times). */
#define GM_API_MAX_VALUES 2000000

#endif
