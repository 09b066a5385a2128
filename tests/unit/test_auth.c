/* Bearer-token authentication (server/auth.c) without sockets: loading
 * the token from the environment and from a file, its alphabet and length,
 * what is open without it, the header's syntax, the constant-time
 * comparison, and the 401 answers.
 *
 * It links the server library, with the responder auth.c calls replaced by
 * a recorder: the definition here wins over the library's (the archive's
 * respond.o is never pulled in). */
/* clang-format off: cmocka needs these first, in this order */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
/* clang-format on */

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <microhttpd.h>

#include "server/auth.h"
#include "server/request.h"

static int last_status;
static char last_www[256], last_slug[64];

int gm_respond_problem(gm_request *rq, int status, const char *slug, const char *title,
                       const char *detail, const gm_header *extra)
{
    (void)rq;
    (void)title;
    (void)detail;
    last_status = status;
    snprintf(last_slug, sizeof last_slug, "%s", slug);
    last_www[0] = '\0';
    for (const gm_header *h = extra; h != NULL && h->name != NULL; h++)
        if (strcmp(h->name, MHD_HTTP_HEADER_WWW_AUTHENTICATE) == 0)
            snprintf(last_www, sizeof last_www, "%s", h->value);
    return 1;
}

#define TOKEN "abcDEF0123456789-._~+/=="

static int load_env(gm_auth *a, const char *token)
{
    char err[256], warn[256];
    return gm_auth_load(a, NULL, token, err, sizeof err, warn, sizeof warn);
}

static void test_load_from_environment(void **state)
{
    (void)state;
    gm_auth a;
    assert_int_equal(load_env(&a, NULL), 0);
    assert_false(gm_auth_enabled(&a));
    assert_int_equal(load_env(&a, ""), 0);
    assert_false(gm_auth_enabled(&a));
    assert_int_equal(load_env(&a, TOKEN), 0);
    assert_true(gm_auth_enabled(&a));
    assert_string_equal(a.token, TOKEN);
    assert_int_equal(load_env(&a, "  " TOKEN "\n"), 0); /* surrounding blanks */
    assert_string_equal(a.token, TOKEN);
    /* length and alphabet */
    assert_int_equal(load_env(&a, "0123456789abcde"), -1); /* 15 */
    assert_int_equal(load_env(&a, "0123456789abcdef"), 0); /* 16 */
    char longest[GM_AUTH_TOKEN_MAX + 2];
    memset(longest, 'x', sizeof longest);
    longest[GM_AUTH_TOKEN_MAX] = '\0';
    assert_int_equal(load_env(&a, longest), 0);
    longest[GM_AUTH_TOKEN_MAX] = 'x';
    longest[GM_AUTH_TOKEN_MAX + 1] = '\0';
    assert_int_equal(load_env(&a, longest), -1);
    assert_false(gm_auth_enabled(&a));
    assert_int_equal(load_env(&a, "0123456789 abcdef"), -1);
    assert_int_equal(load_env(&a, "0123456789abcdef\"x"), -1);
    assert_int_equal(load_env(&a, "==0123456789abcdef"), -1); /* padding only at the end */
    assert_int_equal(load_env(&a, "0123456789abcdef=x"), -1);
}

static void test_load_from_file(void **state)
{
    (void)state;
    char path[] = "/tmp/gm_test_auth_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, TOKEN "\r\n", strlen(TOKEN) + 2), (ssize_t)strlen(TOKEN) + 2);
    close(fd);
    chmod(path, 0600);
    gm_auth a;
    char err[256], warn[256];
    /* the file wins over the environment */
    assert_int_equal(
        gm_auth_load(&a, path, "other-token-0123456789", err, sizeof err, warn, sizeof warn), 0);
    assert_string_equal(a.token, TOKEN);
    assert_string_equal(warn, "");
    chmod(path, 0644);
    assert_int_equal(gm_auth_load(&a, path, NULL, err, sizeof err, warn, sizeof warn), 0);
    assert_non_null(strstr(warn, "readable by others"));
    /* a second line is not part of a token */
    fd = open(path, O_WRONLY | O_TRUNC);
    assert_int_equal(write(fd, TOKEN "\nmore\n", strlen(TOKEN) + 6), (ssize_t)strlen(TOKEN) + 6);
    close(fd);
    assert_int_equal(gm_auth_load(&a, path, NULL, err, sizeof err, warn, sizeof warn), -1);
    /* too long a file is refused, not cut */
    fd = open(path, O_WRONLY | O_TRUNC);
    char big[4096];
    memset(big, 'a', sizeof big);
    assert_int_equal(write(fd, big, sizeof big), (ssize_t)sizeof big);
    close(fd);
    assert_int_equal(gm_auth_load(&a, path, NULL, err, sizeof err, warn, sizeof warn), -1);
    assert_non_null(strstr(err, "16 to 512"));
    unlink(path);
    assert_int_equal(gm_auth_load(&a, path, NULL, err, sizeof err, warn, sizeof warn), -1);
    assert_non_null(strstr(err, "No such file"));
    assert_int_equal(gm_auth_load(&a, "/tmp", NULL, err, sizeof err, warn, sizeof warn), -1);
}

static void test_check(void **state)
{
    (void)state;
    gm_auth off, on;
    assert_int_equal(load_env(&off, NULL), 0);
    assert_int_equal(load_env(&on, TOKEN), 0);
    assert_int_equal(gm_auth_check(&off, "POST", "/v1/msd", NULL), GM_AUTH_OK);
    /* open resources */
    assert_int_equal(gm_auth_check(&on, "GET", "/healthz", NULL), GM_AUTH_OK);
    assert_int_equal(gm_auth_check(&on, "HEAD", "/healthz", NULL), GM_AUTH_OK);
    assert_int_equal(gm_auth_check(&on, "OPTIONS", "/v1/msd", NULL), GM_AUTH_OK);
    assert_int_equal(gm_auth_check(&on, "POST", "/healthz", NULL), GM_AUTH_MISSING);
    assert_int_equal(gm_auth_check(&on, "GET", "/healthz/", NULL), GM_AUTH_MISSING);
    assert_int_equal(gm_auth_check(&on, "GET", "/", NULL), GM_AUTH_MISSING);
    assert_int_equal(gm_auth_check(&on, "GET", "/openapi.json", NULL), GM_AUTH_MISSING);
    /* the header */
    assert_int_equal(gm_auth_check(&on, "GET", "/v1/version", "Bearer " TOKEN), GM_AUTH_OK);
    assert_int_equal(gm_auth_check(&on, "GET", "/v1/version", "bEaReR \t " TOKEN " "), GM_AUTH_OK);
    assert_int_equal(gm_auth_check(&on, "GET", "/v1/version", " Bearer " TOKEN), GM_AUTH_OK);
    assert_int_equal(gm_auth_check(&on, "GET", "/v1/version", "Bearer" TOKEN), GM_AUTH_MISSING);
    assert_int_equal(gm_auth_check(&on, "GET", "/v1/version", "Basic " TOKEN), GM_AUTH_MISSING);
    assert_int_equal(gm_auth_check(&on, "GET", "/v1/version", "Bearer"), GM_AUTH_MISSING);
    assert_int_equal(gm_auth_check(&on, "GET", "/v1/version", ""), GM_AUTH_MISSING);
    assert_int_equal(gm_auth_check(&on, "GET", "/v1/version", "Bearer "), GM_AUTH_INVALID);
    assert_int_equal(gm_auth_check(&on, "GET", "/v1/version", "Bearer " TOKEN "x"),
                     GM_AUTH_INVALID);
    assert_int_equal(gm_auth_check(&on, "GET", "/v1/version", "Bearer abcDEF0123456789"),
                     GM_AUTH_INVALID);
    assert_int_equal(gm_auth_check(&on, "GET", "/v1/version", "Bearer " TOKEN " " TOKEN),
                     GM_AUTH_INVALID);
}

static void test_equal(void **state)
{
    (void)state;
    assert_true(gm_auth_equal("abc", 3, "abc", 3));
    assert_false(gm_auth_equal("abd", 3, "abc", 3));
    assert_false(gm_auth_equal("ab", 2, "abc", 3));
    assert_false(gm_auth_equal("abcd", 4, "abc", 3));
    assert_false(gm_auth_equal("", 0, "abc", 3));
    /* a NUL in the given bytes is a difference, not an end */
    assert_false(gm_auth_equal("ab\0", 3, "abc", 3));
    /* every position matters */
    char a[40], b[40];
    memset(b, 'q', sizeof b);
    for (size_t i = 0; i < sizeof a; i++) {
        memcpy(a, b, sizeof a);
        a[i] ^= 0x20;
        assert_false(gm_auth_equal(a, sizeof a, b, sizeof b));
    }
    assert_true(gm_auth_equal(b, sizeof b, b, sizeof b));
}

static void test_respond(void **state)
{
    (void)state;
    gm_request rq;
    memset(&rq, 0, sizeof rq);
    assert_int_equal(gm_auth_respond(&rq, GM_AUTH_MISSING), 1);
    assert_int_equal(last_status, 401);
    assert_string_equal(last_slug, "unauthorized");
    assert_string_equal(last_www, "Bearer realm=\"granmixd\"");
    assert_int_equal(gm_auth_respond(&rq, GM_AUTH_INVALID), 1);
    assert_int_equal(last_status, 401);
    assert_string_equal(last_www, "Bearer realm=\"granmixd\", error=\"invalid_token\"");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_load_from_environment),
        cmocka_unit_test(test_load_from_file),
        cmocka_unit_test(test_check),
        cmocka_unit_test(test_equal),
        cmocka_unit_test(test_respond),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
