/* Lingering close: reading and dropping what a client still sends after an
 * early answer, so that the answer can be read (nginx's lingering_close).
 *
 * A refusal decided on the request head (413, 401, 415, 421, 503...) is
 * sent before the body is read, and the connection is then closed.  Closing
 * a TCP socket with unread bytes in its receive queue, or receiving more
 * after the close, makes the kernel send a reset; a client that writes its
 * whole body before reading (Python's http.client, urllib, requests; most
 * clients without Expect: 100-continue) then sees "connection reset" or
 * "broken pipe" instead of the problem document already on its way.
 *
 * So when libmicrohttpd is about to close such a connection (it has sent
 * the answer and shut down its side for writing), granmixd keeps a
 * duplicate of the socket and hands it here: one thread reads and discards
 * until the client closes its side, then closes the socket.  Bounded: at
 * most GM_LINGER_BYTES are read and GM_LINGER_SECONDS spent per
 * connection, GM_LINGER_IDLE_SECONDS without a byte, and at most `slots`
 * sockets linger at once (more are closed at once, as before). */
#ifndef GM_SRV_LINGER_H
#define GM_SRV_LINGER_H

#include <stddef.h>

#define GM_LINGER_BYTES ((size_t)256 << 20)
#define GM_LINGER_SECONDS 10.0
#define GM_LINGER_IDLE_SECONDS 2.0

typedef struct gm_linger gm_linger;

/* Starts the thread, with room for `slots` sockets.  NULL on failure. */
gm_linger *gm_linger_start(size_t slots);

/* Takes over fd (a duplicate the caller made of a connection's socket):
 * it is drained and closed here, or closed at once when full.  Thread-safe;
 * l NULL closes fd. */
void gm_linger_add(gm_linger *l, int fd);

/* Sockets lingering now, and handed over so far. */
size_t gm_linger_active(gm_linger *l);
unsigned long gm_linger_total(gm_linger *l);

/* Closes every socket still lingering, stops the thread, frees l. */
void gm_linger_free(gm_linger *l);

#endif
