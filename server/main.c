/* granmixd: the granmix HTTP/JSON service.
 *
 * Reads its configuration, starts the daemon, and waits for SIGINT or
 * SIGTERM; then stops accepting, lets the requests in flight finish (up to
 * --shutdown-seconds; a second signal cuts the wait short) and exits 0. */
#include <gsl/gsl_errno.h>
#include <malloc.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "api/budget.h"
#include "server/config.h"
#include "server/http.h"
#include "server/log.h"
#include "api/buf.h"
#include "core/clock.h"

int main(int argc, char **argv)
{
    gm_buf_keep_memory(); /* response buffers reuse their pages */
    gm_config cfg;
    int rc = gm_config_load(&cfg, argc, argv);
    if (rc != 0) {
        gm_config_free(&cfg);
        return rc > 0 ? 0 : 2;
    }

    /* The bearer token (server/auth.h): a bad one is a bad option. */
    char auth_err[256], auth_warn[256];
    if (gm_auth_load(&cfg.auth, cfg.token_file, getenv("GRANMIXD_TOKEN"), auth_err, sizeof auth_err,
                     auth_warn, sizeof auth_warn) != 0) {
        fprintf(stderr, "granmixd: %s\n", auth_err);
        gm_config_free(&cfg);
        return 2;
    }
    if (auth_warn[0] != '\0')
        gm_log_info("warning: %s", auth_warn);

    /* GSL's default handler aborts the process: one bad request would take
     * the server down.  Off before any thread starts; every status is
     * checked by the callers. */
    gsl_set_error_handler_off();
    /* Parse trees count in --max-memory (api/budget.h). */
    gm_budget_cjson_hooks();
    /* --max-memory bounds what requests hold; for the process's memory to
     * follow, freed blocks must go back to the kernel.  glibc raises its
     * mmap threshold after each large free (up to 32 MiB), and blocks below
     * it stay in the heap once freed: fixed at 256 KiB, every large buffer
     * (bodies, renders, collectors, stream buffers) is mapped and unmapped
     * on its own. */
    mallopt(M_MMAP_THRESHOLD, 256 << 10);
    mallopt(M_TRIM_THRESHOLD, 1 << 20);
    signal(SIGPIPE, SIG_IGN);

    /* Every thread started from here inherits the blocked signals, so they
     * are delivered to sigwait below and nowhere else. */
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, NULL);

    gm_log_set_access(cfg.access_log);
    char err[512];
    gm_server *srv = gm_server_start(&cfg, err, sizeof err);
    if (srv == NULL) {
        gm_log_info("%s", err);
        gm_config_free(&cfg);
        return 1;
    }
    /* The one line tests and scripts parse for the port. */
    fprintf(stderr, "granmixd listening on %s\n", gm_server_address(srv));
    fflush(stderr);
    const char *addr = gm_server_address(srv);
    if (gm_auth_enabled(&cfg.auth))
        gm_log_info("bearer token required on every request but /healthz");
    else if (strncmp(addr, "127.", 4) != 0 && strncmp(addr, "[::1]", 5) != 0)
        gm_log_info("warning: listening beyond loopback without a token (--token-file or "
                    "GRANMIXD_TOKEN); anyone who reaches %s can use it",
                    addr);

    int sig = 0;
    while (sigwait(&stop_signals, &sig) != 0)
        ;
    size_t inflight = gm_server_inflight(srv);
    gm_log_info("%s: stopping; %zu request(s) in flight", sig == SIGINT ? "SIGINT" : "SIGTERM",
                inflight);
    gm_server_quiesce(srv);

    double deadline = gm_clock_seconds() + cfg.shutdown_seconds;
    struct timespec tick = {0, 10 * 1000 * 1000};
    while (gm_server_inflight(srv) > 0 && gm_clock_seconds() < deadline) {
        if (sigtimedwait(&stop_signals, NULL, &tick) > 0) {
            gm_log_info("second signal: not waiting for %zu request(s)", gm_server_inflight(srv));
            break;
        }
    }
    if (gm_server_inflight(srv) > 0 && gm_clock_seconds() >= deadline)
        gm_log_info("shutdown wait over: %zu request(s) still in flight", gm_server_inflight(srv));
    gm_server_stop(srv);
    gm_log_info("stopped");
    gm_config_free(&cfg);
    return 0;
}
