/* The Host allowlist: which names a request may address this server by.
 *
 * A page on any web site can make the user's browser send requests to a
 * server on loopback.  The browser's same-origin policy keeps the answers
 * from the page only while the page's origin differs from the server's; DNS
 * rebinding removes that (evil.example first resolves to the attacker, then
 * to 127.0.0.1, and the page reads what "its own" server answers).  The Host
 * header is then the attacker's name, so refusing every Host the server does
 * not know closes the hole.
 *
 * Allowed by default: the loopback names and addresses - localhost and
 * *.localhost (RFC 6761 keeps them on loopback), 127.0.0.0/8 and [::1] -
 * each with any port.  Added with --allowed-host (GRANMIXD_ALLOWED_HOSTS, a
 * comma list): a name or address ("granmix.example", "10.0.0.5",
 * "[fd00::5]") allows it with any port, "name:port" with that port only,
 * ".example.org" every name under example.org, and "*" any Host at all (for
 * a reverse proxy that checks it itself).  A request without a Host header
 * (HTTP/1.0; browsers always send one) is allowed.  Others: 421. */
#ifndef GM_SRV_HOSTS_H
#define GM_SRV_HOSTS_H

#include <stddef.h>

#define GM_HOSTS_MAX 64
#define GM_HOST_MAX 255

typedef struct gm_hosts {
    int any;  /* "*" was configured */
    size_t n; /* configured entries, lower case */
    char *names[GM_HOSTS_MAX];
} gm_hosts;

/* Adds the entries of a comma-separated list.  Returns 0, or -1 with a
 * sentence in *why (a static string): an empty or over-long entry, a bad
 * port, characters not allowed in a host name, or one entry too many. */
int gm_hosts_add(gm_hosts *hosts, const char *list, const char **why);

/* 1 when a request with this Host header value (NULL: none) is served. */
int gm_hosts_allowed(const gm_hosts *hosts, const char *host);

/* 1 when host (a name or address without port, brackets allowed) is a
 * loopback one. */
int gm_hosts_is_loopback(const char *host, size_t n);

void gm_hosts_free(gm_hosts *hosts);

#endif
