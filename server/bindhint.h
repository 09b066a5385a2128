/* Why a listening socket could not be opened, in words a user can act on.
 * libmicrohttpd reports only that it failed; this repeats the bind on a
 * scratch socket to learn errno and says what to do about it. */
#ifndef GM_SRV_BINDHINT_H
#define GM_SRV_BINDHINT_H

#include <stddef.h>
#include <sys/socket.h>

/* Writes one sentence into err: the address and port, the reason and the
 * remedy (another --port / PORT=, stop the other listener, an address of
 * this host, a port above 1023 without privileges). */
void gm_bind_hint(const struct sockaddr *addr, socklen_t len, const char *where, unsigned port,
                  char *err, size_t errlen);

#endif
