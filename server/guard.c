/* The request deadline (see guard.h): a flat table under one mutex, like
 * the connection accounting, and a thread that scans it twice a second. */
#include "server/guard.h"

#include <pthread.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <time.h>

#include "server/log.h"
#include "core/clock.h"

struct gm_guard_slot {
    int used;
    int fd;
    gm_guard_state state;
    double since; /* monotonic seconds when the state began */
};

struct gm_guard {
    pthread_mutex_t lock;
    pthread_cond_t wake; /* signalled to stop the thread */
    int stopping;
    int has_thread;
    pthread_t thread;
    double seconds;
    size_t slots;
    unsigned long closed;
    gm_guard_slot *table;
};

/* Shuts down every connection past its deadline; returns how many. */
static unsigned guard_sweep(gm_guard *g, double now)
{
    unsigned n = 0;
    for (size_t i = 0; i < g->slots; i++) {
        gm_guard_slot *s = &g->table[i];
        if (!s->used || s->state == GM_GUARD_BUSY || now - s->since <= g->seconds)
            continue;
        shutdown(s->fd, SHUT_RDWR);
        s->state = GM_GUARD_BUSY; /* once is enough: libmicrohttpd closes it */
        n++;
    }
    g->closed += n;
    return n;
}

static void *guard_main(void *arg)
{
    gm_guard *g = arg;
    pthread_mutex_lock(&g->lock);
    while (!g->stopping) {
        struct timespec until;
        clock_gettime(CLOCK_REALTIME, &until);
        until.tv_nsec += 500 * 1000 * 1000;
        if (until.tv_nsec >= 1000 * 1000 * 1000) {
            until.tv_sec++;
            until.tv_nsec -= 1000 * 1000 * 1000;
        }
        pthread_cond_timedwait(&g->wake, &g->lock, &until);
        if (g->stopping)
            break;
        unsigned n = guard_sweep(g, gm_clock_seconds());
        if (n > 0) {
            pthread_mutex_unlock(&g->lock);
            gm_log_info("closed %u connection(s) that took longer than --request-seconds %g to "
                        "send a request",
                        n, g->seconds);
            pthread_mutex_lock(&g->lock);
        }
    }
    pthread_mutex_unlock(&g->lock);
    return NULL;
}

gm_guard *gm_guard_start(size_t slots, double seconds)
{
    gm_guard *g = calloc(1, sizeof *g);
    if (g == NULL)
        return NULL;
    g->seconds = seconds;
    g->slots = seconds > 0 ? slots : 0;
    if (g->slots > 0 && (g->table = calloc(g->slots, sizeof *g->table)) == NULL) {
        free(g);
        return NULL;
    }
    pthread_mutex_init(&g->lock, NULL);
    pthread_cond_init(&g->wake, NULL);
    if (g->slots > 0) {
        if (pthread_create(&g->thread, NULL, guard_main, g) != 0) {
            gm_guard_free(g);
            return NULL;
        }
        g->has_thread = 1;
    }
    return g;
}

void gm_guard_free(gm_guard *g)
{
    if (g == NULL)
        return;
    if (g->has_thread) {
        pthread_mutex_lock(&g->lock);
        g->stopping = 1;
        pthread_cond_signal(&g->wake);
        pthread_mutex_unlock(&g->lock);
        pthread_join(g->thread, NULL);
    }
    pthread_cond_destroy(&g->wake);
    pthread_mutex_destroy(&g->lock);
    free(g->table);
    free(g);
}

gm_guard_slot *gm_guard_open(gm_guard *g, int fd)
{
    if (g == NULL || g->slots == 0 || fd < 0)
        return NULL;
    gm_guard_slot *slot = NULL;
    pthread_mutex_lock(&g->lock);
    for (size_t i = 0; i < g->slots; i++) {
        if (!g->table[i].used) {
            slot = &g->table[i];
            slot->used = 1;
            slot->fd = fd;
            slot->state = GM_GUARD_WAITING;
            slot->since = gm_clock_seconds();
            break;
        }
    }
    pthread_mutex_unlock(&g->lock);
    return slot;
}

void gm_guard_mark(gm_guard *g, gm_guard_slot *slot, gm_guard_state state)
{
    if (g == NULL || slot == NULL)
        return;
    double now = gm_clock_seconds();
    pthread_mutex_lock(&g->lock);
    slot->state = state;
    slot->since = now;
    pthread_mutex_unlock(&g->lock);
}

void gm_guard_close(gm_guard *g, gm_guard_slot *slot)
{
    if (g == NULL || slot == NULL)
        return;
    pthread_mutex_lock(&g->lock);
    slot->used = 0;
    slot->fd = -1;
    pthread_mutex_unlock(&g->lock);
}

unsigned long gm_guard_closed(gm_guard *g)
{
    if (g == NULL)
        return 0;
    pthread_mutex_lock(&g->lock);
    unsigned long n = g->closed;
    pthread_mutex_unlock(&g->lock);
    return n;
}
