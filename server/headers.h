/* Request-header checks done on the first call of a request, before any
 * body byte is read: message framing (request smuggling shapes that
 * libmicrohttpd 0.9.75 lets through), Content-Type and Accept. */
#ifndef GM_SRV_HEADERS_H
#define GM_SRV_HEADERS_H

#include <stddef.h>
#include <stdint.h>

struct MHD_Connection;

/* What the framing headers say about the body. */
typedef struct gm_framing {
    int has_length;           /* one Content-Length (or several, all equal) */
    uint64_t length;          /* its value */
    int chunked;              /* Transfer-Encoding: chunked */
    const char *content_type; /* the one Content-Type, or NULL */
} gm_framing;

/* Reads every request header once.  Returns 0 and fills f, or -1 with a
 * sentence in *why (a static string) for a message whose framing is
 * ambiguous or broken: Content-Length values that differ or do not parse,
 * Content-Length together with Transfer-Encoding, Transfer-Encoding given
 * twice or other than "chunked", several Content-Type headers.  Such a
 * request is answered 400 and its connection closed. */
int gm_headers_framing(struct MHD_Connection *conn, gm_framing *f, const char **why);

/* 1 when a POST body of this Content-Type is read as JSON:
 * application/json and application/<anything>+json, parameters
 * (";charset=utf-8") ignored.  Nothing else, not even an absent or empty
 * Content-Type: a web page can make a browser send a cross-site POST
 * without asking the server first (a CORS "simple request") only with
 * text/plain, a form type or none, so refusing those keeps other sites
 * from running computations here.  (`curl -d` sends a form type: add
 * -H 'Content-Type: application/json'.) */
int gm_headers_json_content_type(const char *content_type);

typedef enum {
    GM_ACCEPT_NONE = -1,
    GM_ACCEPT_JSON = 0,
    GM_ACCEPT_CSV = 1,
    GM_ACCEPT_NDJSON = 2
} gm_accept;

/* What a resource offers besides JSON (bits of gm_headers_negotiate's
 * offered). */
enum { GM_OFFER_CSV = 1, GM_OFFER_NDJSON = 2 };

/* Content negotiation on an Accept header (NULL or empty: anything).  Each
 * offered type gets the q-value of the most specific media range matching
 * it (for JSON: application/json, then application/ANY, then ANY/ANY; for
 * CSV: text/csv, text/ANY, ANY/ANY, where ANY is the asterisk; NDJSON:
 * application/x-ndjson, application/ANY, ANY/ANY); the higher q wins, JSON
 * on a tie (then CSV); q = 0 refuses.  offered: GM_OFFER_* bits of what the
 * resource has besides JSON (0: JSON only; 1, as a truth value, is CSV).
 * Returns GM_ACCEPT_NONE when nothing offered is acceptable (406). */
gm_accept gm_headers_negotiate(const char *accept, unsigned offered);

#endif
