/* Preloaded into granmixd by tests/scripts/test_shutdown_firing.sh: holds
 * MHD_stop_daemon back 300 ms, so that the moment between draining the
 * compute pool and stopping the daemon is long enough for kept-alive
 * clients to send requests in it - the moment a wrong shutdown order
 * (the pool freed before the daemon stops) turns into a use after free. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <time.h>

struct MHD_Daemon;

void MHD_stop_daemon(struct MHD_Daemon *daemon);

void MHD_stop_daemon(struct MHD_Daemon *daemon)
{
    void (*real)(struct MHD_Daemon *) =
        (void (*)(struct MHD_Daemon *))dlsym(RTLD_NEXT, "MHD_stop_daemon");
    struct timespec ts = {0, 300 * 1000 * 1000};
    nanosleep(&ts, NULL);
    real(daemon);
}
