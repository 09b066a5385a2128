/* libFuzzer target: the handling of an HTTP request head, over raw bytes.
 *
 * The input is what a client sends: a request line, header lines, CRLF or
 * LF endings, anything at all.  It is split the way an HTTP/1.1 parser
 * would (the first line's method, target and version; "Name: value"
 * lines until an empty one) into a fake libmicrohttpd connection - the
 * two lookups granmixd's head checks use, MHD_get_connection_values and
 * MHD_lookup_connection_value, are defined here over that list - and run
 * through every check granmixd makes on a head, in the order it makes
 * them (server/http.c request_first and request_head):
 *   framing (server/headers.c: Content-Length, Transfer-Encoding,
 *   Content-Type, the smuggling shapes), the Host allowlist
 *   (server/hosts.c, with an allowlist also read from the input), the
 *   bearer token (server/auth.c), the route and its methods
 *   (server/routes.c, the dashboard's files included), Accept negotiation,
 *   the JSON Content-Type rule, CORS (server/cors.c) and the request id
 *   (server/reqid.c).
 * Beyond the sanitizers, invariants abort: the allowlist's loopback and
 * exact-match answers, a framing that says "chunked" or a length only as
 * the headers do, a route whose path is the request's, a negotiation
 * result among those offered, a request id that is sane only in its
 * alphabet and length, no resource but the open ones served without the
 * token, a CORS answer that is the request's origin. */
#define _GNU_SOURCE /* strcasestr */
#include <ctype.h>
#include <microhttpd.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "server/auth.h"
#include "server/cors.h"
#include "server/headers.h"
#include "server/hosts.h"
#include "server/reqid.h"
#include "server/request.h"
#include "server/routes.h"

#define MAX_HEADERS 64

typedef struct fake_header {
    char *key, *value;
} fake_header;

static fake_header headers[MAX_HEADERS];
static size_t n_headers;

/* The two lookups the head checks use, over the parsed list. */
int MHD_get_connection_values(struct MHD_Connection *connection, enum MHD_ValueKind kind,
                              MHD_KeyValueIterator iterator, void *iterator_cls)
{
    (void)connection;
    if (kind != MHD_HEADER_KIND)
        return 0;
    for (size_t i = 0; i < n_headers; i++) {
        if (iterator != NULL &&
            iterator(iterator_cls, kind, headers[i].key, headers[i].value) != MHD_YES)
            return (int)i + 1;
    }
    return (int)n_headers;
}

const char *MHD_lookup_connection_value(struct MHD_Connection *connection, enum MHD_ValueKind kind,
                                        const char *key)
{
    (void)connection;
    if (kind != MHD_HEADER_KIND)
        return NULL;
    for (size_t i = 0; i < n_headers; i++) {
        if (strcasecmp(headers[i].key, key) == 0)
            return headers[i].value;
    }
    return NULL;
}

/* auth.c's responder is not exercised here (it queues a response). */
int gm_respond_problem(gm_request *rq, int status, const char *slug, const char *title,
                       const char *detail, const gm_header *extra)
{
    (void)rq, (void)status, (void)slug, (void)title, (void)detail, (void)extra;
    return MHD_NO;
}

static char *dup_span(const char *s, size_t n)
{
    char *p = malloc(n + 1);
    if (p == NULL)
        abort();
    memcpy(p, s, n);
    p[n] = '\0';
    return p;
}

/* The next line of data[*pos..size), without its CRLF or LF. */
static const char *next_line(const char *data, size_t size, size_t *pos, size_t *len)
{
    if (*pos >= size)
        return NULL;
    const char *s = data + *pos;
    const char *nl = memchr(s, '\n', size - *pos);
    size_t n = nl != NULL ? (size_t)(nl - s) : size - *pos;
    *pos += n + (nl != NULL);
    if (n > 0 && s[n - 1] == '\r')
        n--;
    *len = n;
    return s;
}

static int has_nul(const char *s, size_t n) { return memchr(s, '\0', n) != NULL; }

static void check_hosts(const char *host, const char *allow)
{
    gm_hosts none, some;
    memset(&none, 0, sizeof none);
    memset(&some, 0, sizeof some);
    int loop = gm_hosts_allowed(&none, host);
    /* with nothing configured only loopback names pass */
    if (host != NULL && loop) {
        size_t n = strlen(host);
        const char *colon = host[0] == '[' ? strchr(host, ']') : strchr(host, ':');
        size_t nn = colon == NULL ? n : (size_t)(colon - host) + (host[0] == '[');
        while (nn > 0 && (host[nn - 1] == ' ' || host[nn - 1] == '\t'))
            nn--;
        const char *h = host;
        while (*h == ' ' || *h == '\t') {
            h++;
            nn--;
        }
        if (!gm_hosts_is_loopback(h, nn))
            abort();
    }
    const char *why = NULL;
    if (allow != NULL && gm_hosts_add(&some, allow, &why) == 0) {
        /* adding only ever allows more */
        if (loop && !gm_hosts_allowed(&some, host))
            abort();
        /* every entry allows itself (a name without port, or name:port) */
        for (size_t i = 0; i < some.n; i++) {
            const char *e = some.names[i][0] == '.' ? some.names[i] + 1 : some.names[i];
            if (!gm_hosts_allowed(&some, e))
                abort();
        }
    } else if (allow != NULL && why == NULL) {
        abort(); /* a refusal says why */
    }
    gm_hosts_free(&some);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *in = (const char *)data;
    size_t pos = 0, len = 0;
    const char *line = next_line(in, size, &pos, &len);
    if (line == NULL || has_nul(line, len))
        return 0;
    /* request line: METHOD SP TARGET SP VERSION */
    const char *sp1 = memchr(line, ' ', len);
    if (sp1 == NULL)
        return 0;
    const char *rest = sp1 + 1;
    size_t rest_n = len - (size_t)(rest - line);
    const char *sp2 = memchr(rest, ' ', rest_n);
    size_t target_n = sp2 != NULL ? (size_t)(sp2 - rest) : rest_n;
    char method[16], path[257];
    size_t mn = (size_t)(sp1 - line);
    if (mn == 0 || mn >= sizeof method)
        return 0;
    memcpy(method, line, mn);
    method[mn] = '\0';
    size_t pn = target_n;
    const char *q = memchr(rest, '?', target_n); /* the path, without its query */
    if (q != NULL)
        pn = (size_t)(q - rest);
    if (pn >= sizeof path)
        pn = sizeof path - 1;
    memcpy(path, rest, pn);
    path[pn] = '\0';

    n_headers = 0;
    while ((line = next_line(in, size, &pos, &len)) != NULL && len > 0 && n_headers < MAX_HEADERS) {
        if (has_nul(line, len))
            break;
        const char *colon = memchr(line, ':', len);
        if (colon == NULL || colon == line)
            continue; /* libmicrohttpd refuses such a line; skip it here */
        size_t vn = len - (size_t)(colon + 1 - line);
        const char *v = colon + 1;
        while (vn > 0 && (*v == ' ' || *v == '\t')) {
            v++;
            vn--;
        }
        headers[n_headers].key = dup_span(line, (size_t)(colon - line));
        headers[n_headers].value = dup_span(v, vn);
        n_headers++;
    }

    /* framing, as request_first does */
    gm_framing f;
    const char *why = NULL;
    int framing_ok = gm_headers_framing(NULL, &f, &why) == 0;
    if (!framing_ok && why == NULL)
        abort();
    if (framing_ok) {
        const char *te = MHD_lookup_connection_value(NULL, MHD_HEADER_KIND, "Transfer-Encoding");
        const char *cl = MHD_lookup_connection_value(NULL, MHD_HEADER_KIND, "Content-Length");
        if ((f.chunked != 0) != (te != NULL) || (f.has_length != 0) != (cl != NULL))
            abort();
        if (f.chunked && f.has_length)
            abort(); /* the smuggling shape must have been refused */
    }

    /* the head, as request_head does */
    const char *host = MHD_lookup_connection_value(NULL, MHD_HEADER_KIND, "Host");
    check_hosts(host, MHD_lookup_connection_value(NULL, MHD_HEADER_KIND, "X-Allow"));

    const gm_route *route = gm_route_find(path);
    if (route != NULL && route->kind != GM_ROUTE_STATIC && strcmp(route->path, path) != 0)
        abort();
    if (route != NULL) {
        int allowed = gm_route_allows(route, method);
        if (allowed && strcmp(method, "DELETE") == 0)
            abort();
    }

    static gm_auth auth;
    if (auth.len == 0) {
        auth.len = 24;
        memcpy(auth.token, "fuzz-token-0123456789abc", 24);
    }
    const char *authorization = MHD_lookup_connection_value(NULL, MHD_HEADER_KIND, "Authorization");
    int a = gm_auth_check(&auth, method, path, authorization);
    if (a != GM_AUTH_OK && a != GM_AUTH_MISSING && a != GM_AUTH_INVALID)
        abort();
    if (a == GM_AUTH_OK && strcmp(path, "/healthz") != 0 && strcmp(method, "OPTIONS") != 0 &&
        (authorization == NULL || strstr(authorization, "fuzz-token-0123456789abc") == NULL))
        abort(); /* served without the token */

    const char *accept = MHD_lookup_connection_value(NULL, MHD_HEADER_KIND, "Accept");
    for (unsigned offered = 0; offered < 4; offered++) {
        gm_accept c = gm_headers_negotiate(accept, offered);
        if (c == GM_ACCEPT_CSV && !(offered & GM_OFFER_CSV))
            abort();
        if (c == GM_ACCEPT_NDJSON && !(offered & GM_OFFER_NDJSON))
            abort();
        if (c < GM_ACCEPT_NONE || c > GM_ACCEPT_NDJSON)
            abort();
    }
    if (framing_ok) {
        int json = gm_headers_json_content_type(f.content_type);
        if (json && (f.content_type == NULL || strcasestr(f.content_type, "json") == NULL))
            abort();
    }

    static gm_cors cors;
    static int cors_ready;
    if (!cors_ready) {
        const char *cwhy;
        gm_cors_add(&cors, "https://app.example, http://localhost:3000", &cwhy);
        cors_ready = 1;
    }
    const char *origin = MHD_lookup_connection_value(NULL, MHD_HEADER_KIND, "Origin");
    const char *allow = gm_cors_allow(&cors, origin);
    if (allow != NULL && (origin == NULL || strcmp(allow, origin) != 0))
        abort();

    const char *id = MHD_lookup_connection_value(NULL, MHD_HEADER_KIND, "X-Request-ID");
    if (gm_reqid_is_sane(id)) {
        size_t n = strlen(id);
        if (n == 0 || n > GM_REQID_MAX)
            abort();
        for (size_t i = 0; i < n; i++)
            if ((unsigned char)id[i] < 0x21 || (unsigned char)id[i] > 0x7e)
                abort();
    }

    for (size_t i = 0; i < n_headers; i++) {
        free(headers[i].key);
        free(headers[i].value);
    }
    n_headers = 0;
    return 0;
}
