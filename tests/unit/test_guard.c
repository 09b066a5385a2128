/* The request deadline (server/guard.c) on socket pairs: a connection
 * WAITING or READING past the limit is shut down, a BUSY one never, a
 * closed one is forgotten, marks restart the clock, and without a limit
 * nothing is timed.
 *
 * They link the server library (libgmserver.a), as granmixd does. */
/* clang-format off: cmocka needs these first, in this order */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
/* clang-format on */

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "server/guard.h"
#include "server/log.h"

/* 1 when the peer of our end sees the end of the stream within ms. */
static int peer_closed(int peer, int ms)
{
    struct pollfd p = {peer, POLLIN, 0};
    if (poll(&p, 1, ms) <= 0)
        return 0;
    char c;
    return read(peer, &c, 1) == 0;
}

static void pair(int sv[2]) { assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0); }

static void test_waiting_and_reading_are_cut(void **state)
{
    (void)state;
    gm_guard *g = gm_guard_start(8, 0.3);
    assert_non_null(g);
    int a[2], b[2], c[2];
    pair(a);
    pair(b);
    pair(c);
    gm_guard_slot *sa = gm_guard_open(g, a[0]);
    gm_guard_slot *sb = gm_guard_open(g, b[0]);
    gm_guard_slot *sc = gm_guard_open(g, c[0]);
    assert_non_null(sa);
    assert_non_null(sb);
    assert_non_null(sc);
    gm_guard_mark(g, sb, GM_GUARD_READING);
    gm_guard_mark(g, sc, GM_GUARD_BUSY);
    assert_false(peer_closed(a[1], 100)); /* not yet */
    assert_true(peer_closed(a[1], 2000));
    assert_true(peer_closed(b[1], 2000));
    assert_false(peer_closed(c[1], 800)); /* busy: never */
    assert_true(gm_guard_closed(g) == 2);
    /* the descriptors are still ours to close */
    assert_int_equal(fcntl(a[0], F_GETFD) >= 0, 1);
    gm_guard_close(g, sa);
    gm_guard_close(g, sb);
    gm_guard_close(g, sc);
    for (int i = 0; i < 2; i++) {
        close(a[i]);
        close(b[i]);
        close(c[i]);
    }
    gm_guard_free(g);
}

static void test_marks_restart_the_clock(void **state)
{
    (void)state;
    gm_guard *g = gm_guard_start(2, 0.6);
    int a[2];
    pair(a);
    gm_guard_slot *s = gm_guard_open(g, a[0]);
    /* a client that sends a request every 0.25 s stays */
    for (int i = 0; i < 5; i++) {
        usleep(250 * 1000);
        gm_guard_mark(g, s, GM_GUARD_BUSY);
        gm_guard_mark(g, s, GM_GUARD_WAITING);
    }
    assert_false(peer_closed(a[1], 0));
    assert_true(gm_guard_closed(g) == 0);
    gm_guard_close(g, s);
    close(a[0]);
    close(a[1]);
    gm_guard_free(g);
}

static void test_closed_slots_are_forgotten_and_reused(void **state)
{
    (void)state;
    gm_guard *g = gm_guard_start(1, 0.2);
    int a[2], b[2];
    pair(a);
    pair(b);
    gm_guard_slot *s = gm_guard_open(g, a[0]);
    assert_non_null(s);
    assert_null(gm_guard_open(g, b[0])); /* full: not timed */
    gm_guard_close(g, s);
    usleep(700 * 1000);
    assert_false(peer_closed(a[1], 0)); /* forgotten before its deadline */
    gm_guard_slot *t = gm_guard_open(g, b[0]);
    assert_ptr_equal(s, t);
    assert_true(peer_closed(b[1], 2000));
    gm_guard_close(g, t);
    for (int i = 0; i < 2; i++) {
        close(a[i]);
        close(b[i]);
    }
    gm_guard_free(g);
}

static void test_off(void **state)
{
    (void)state;
    gm_guard *g = gm_guard_start(8, 0);
    assert_non_null(g);
    int a[2];
    pair(a);
    assert_null(gm_guard_open(g, a[0]));
    gm_guard_mark(g, NULL, GM_GUARD_READING);
    gm_guard_close(g, NULL);
    assert_true(gm_guard_closed(g) == 0);
    gm_guard_free(g);
    gm_guard_free(NULL);
    assert_null(gm_guard_open(NULL, a[0]));
    close(a[0]);
    close(a[1]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_waiting_and_reading_are_cut),
        cmocka_unit_test(test_marks_restart_the_clock),
        cmocka_unit_test(test_closed_slots_are_forgotten_and_reused),
        cmocka_unit_test(test_off),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
