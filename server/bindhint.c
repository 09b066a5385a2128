/* Bind failures explained (see bindhint.h). */
#include "server/bindhint.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

void gm_bind_hint(const struct sockaddr *addr, socklen_t len, const char *where, unsigned port,
                  char *err, size_t errlen)
{
    int e = 0;
    int fd = socket(addr->sa_family, SOCK_STREAM, 0);
    if (fd < 0) {
        e = errno;
    } else {
        int one = 1;
        /* As libmicrohttpd does: a port in TIME_WAIT is not "in use". */
        setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        if (bind(fd, addr, len) != 0)
            e = errno;
        close(fd);
    }
    switch (e) {
    case EADDRINUSE:
        snprintf(err, errlen,
                 "cannot listen on %s port %u: the port is in use by another program; stop it "
                 "(ss -ltnp 'sport = :%u' shows which) or choose another port (--port N, "
                 "GRANMIXD_PORT=N, make run PORT=N; --port 0 picks a free one)",
                 where, port, port);
        break;
    case EADDRNOTAVAIL:
        snprintf(err, errlen,
                 "cannot listen on %s port %u: %s is not an address of this machine; use one it "
                 "has (--bind 127.0.0.1 for this machine only, 0.0.0.0 or :: for every "
                 "interface)",
                 where, port, where);
        break;
    case EACCES:
    case EPERM:
        snprintf(err, errlen,
                 "cannot listen on %s port %u: ports below 1024 need privileges; choose a port "
                 "from 1024 up (--port 8080) and let a proxy or the container map the low one",
                 where, port);
        break;
    case EAFNOSUPPORT:
        snprintf(err, errlen,
                 "cannot listen on %s port %u: this machine has no %s; bind an address of "
                 "the other family",
                 where, port, addr->sa_family == AF_INET6 ? "IPv6" : "IPv4");
        break;
    case 0:
        snprintf(err, errlen,
                 "cannot listen on %s port %u (the address binds now: it may have been in use "
                 "a moment ago; retry)",
                 where, port);
        break;
    default:
        snprintf(err, errlen, "cannot listen on %s port %u: %s", where, port, strerror(e));
        break;
    }
}
