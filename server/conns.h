/* Open-connection accounting for the soft connection limits.
 *
 * libmicrohttpd's own limits close a connection without a word.  granmixd
 * sets them a little higher (the headroom) and keeps its own count: a
 * connection opened while max_total connections are being served, or
 * max_per_ip from the same address, is marked "over"; its requests are
 * answered 503 (a problem document) and it is closed.  Only connections that
 * are not over count towards the limits. */
#ifndef GM_SRV_CONNS_H
#define GM_SRV_CONNS_H

#include <stddef.h>

struct sockaddr;

typedef struct gm_conn {
    int used;
    int over; /* 0, or 1 (too many in total) or 2 (per address) */
    int family;
    unsigned char addr[16];
    char remote[48];             /* the address as text, for the access log */
    struct gm_guard_slot *guard; /* its request deadline (server/guard.h), or NULL */
    int fd;                      /* its socket (libmicrohttpd's) */
    int linger;                  /* answered before its body was read (server/linger.h) */
} gm_conn;

typedef struct gm_conns gm_conns;

/* Headroom added on top of a soft limit n for libmicrohttpd's hard limit. */
unsigned gm_conns_headroom(unsigned n);

/* A table for up to slots open connections.  NULL when memory runs out. */
gm_conns *gm_conns_alloc(size_t slots, unsigned max_total, unsigned max_per_ip);
void gm_conns_free(gm_conns *conns);

/* Records a new connection from sa (may be NULL) and decides whether it is
 * over a limit.  Returns its slot, or NULL when every slot is taken (the
 * caller treats the connection as over).  Thread-safe. */
gm_conn *gm_conns_open(gm_conns *conns, const struct sockaddr *sa);

/* Forgets a connection; NULL is a no-op.  Thread-safe. */
void gm_conns_close(gm_conns *conns, gm_conn *conn);

#endif
