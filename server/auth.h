/* Optional bearer-token authentication (RFC 6750), for a granmixd exposed
 * beyond loopback.
 *
 * Off unless a token is configured: from the file named by --token-file
 * (GRANMIXD_TOKEN_FILE), else from the variable GRANMIXD_TOKEN.  With a
 * token, every request but GET/HEAD /healthz (for health checks), OPTIONS
 * (CORS preflights carry no credentials) and GET/HEAD of the dashboard's
 * own files (the same for everyone, no data; the page then asks for the
 * token: server/http.c) needs the header
 *
 *     Authorization: Bearer <token>
 *
 * and is otherwise answered 401 with a problem document and
 * WWW-Authenticate: Bearer realm="granmixd" (plus error="invalid_token"
 * when a wrong token was sent), before its body is read.  Tokens are
 * compared in constant time. */
#ifndef GM_SRV_AUTH_H
#define GM_SRV_AUTH_H

#include <stddef.h>

/* Shortest and longest token accepted: 16 characters is about 96 bits
 * from a base64 generator (openssl rand -base64 24 gives 32). */
#define GM_AUTH_TOKEN_MIN 16
#define GM_AUTH_TOKEN_MAX 512

typedef struct gm_auth {
    size_t len; /* 0: authentication off */
    char token[GM_AUTH_TOKEN_MAX + 1];
} gm_auth;

enum { GM_AUTH_OK = 0, GM_AUTH_MISSING = 1, GM_AUTH_INVALID = 2 };

/* Sets auth from the file at path (when path is non-empty; one line, a
 * trailing newline and surrounding blanks ignored), else from env_token
 * (may be NULL or empty: authentication off).  A token must be 16 to 512
 * characters of RFC 6750's token68 alphabet (A-Z a-z 0-9 - . _ ~ + /,
 * then '=' padding).  Returns 0, or -1 with a sentence in err.  A token
 * file readable by group or others is accepted with a warning in warn
 * (warn[0] is '\0' otherwise). */
int gm_auth_load(gm_auth *auth, const char *path, const char *env_token, char *err, size_t errlen,
                 char *warn, size_t warnlen);

/* 1 when a token is configured. */
int gm_auth_enabled(const gm_auth *auth);

/* Decides one request: GM_AUTH_OK (authentication off, an open resource,
 * or the right token), GM_AUTH_MISSING (no Authorization header, or not a
 * Bearer one), GM_AUTH_INVALID (a Bearer token that is not the one).
 * authorization is the header's value or NULL. */
int gm_auth_check(const gm_auth *auth, const char *method, const char *path,
                  const char *authorization);

/* Compares a[0..alen) with b[0..blen) in time that depends only on blen
 * (the configured token's length): 1 when equal. */
int gm_auth_equal(const char *a, size_t alen, const char *b, size_t blen);

struct gm_request;

/* Queues the 401 answer for a gm_auth_check result (MISSING or INVALID);
 * returns what gm_respond does. */
int gm_auth_respond(struct gm_request *rq, int result);

#endif
