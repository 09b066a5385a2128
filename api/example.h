/* The example request served by GET /v1/example: the paper's Fig. 1
 * ternary mixture, ready to POST to any of the three endpoints
 *
 *   curl -s localhost:8080/v1/example |
 *     curl -s -H 'Content-Type: application/json' -d @- localhost:8080/v1/msd
 *
 * Masses 1, 100, 500; diameters 1, 100^(1/3), 500^(1/3) (equal material
 * density); number density 0.001 each; q = 0.4; epsilon = beta = 0.5; the
 * homogeneous cooling state with the Percus-Yevick contact values; 50 times
 * spaced logarithmically from 0.01 to 1e6. */
#ifndef GM_API_EXAMPLE_H
#define GM_API_EXAMPLE_H

#include <stddef.h>

/* Returns the request as a malloc'ed, NUL-terminated JSON text (the caller
 * frees it) and its length in *length; NULL when memory runs out. */
char *gm_example_request(size_t *length);

#endif
