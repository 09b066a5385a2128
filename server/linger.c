/* Lingering close (see linger.h): an epoll loop over the sockets handed
 * over, each with its byte count and deadlines. */
#include "server/linger.h"

#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "core/clock.h"

typedef struct linger_slot {
    int fd; /* -1: free */
    size_t bytes;
    double start, last; /* monotonic seconds: handed over, last byte */
} linger_slot;

struct gm_linger {
    pthread_mutex_t lock;
    int epfd, wakefd;
    pthread_t thread;
    int stopping;
    size_t slots, active;
    unsigned long total;
    linger_slot *table;
};

/* Closes slot s (lock held). */
static void slot_close(gm_linger *l, linger_slot *s)
{
    epoll_ctl(l->epfd, EPOLL_CTL_DEL, s->fd, NULL);
    close(s->fd);
    s->fd = -1;
    l->active--;
}

/* Reads what is there; closes at the end of the stream or past a bound
 * (lock held). */
static void slot_drain(gm_linger *l, linger_slot *s, double now)
{
    char buf[16384];
    /* At most 1 MiB per wake-up (epoll is level-triggered: the rest comes
     * on the next), so that one fast sender does not hold the lock that
     * gm_linger_add, on libmicrohttpd's threads, waits for. */
    for (int round = 0; round < 64; round++) {
        ssize_t n = recv(s->fd, buf, sizeof buf, MSG_DONTWAIT);
        if (n > 0) {
            s->bytes += (size_t)n;
            s->last = now;
            if (s->bytes > GM_LINGER_BYTES) {
                slot_close(l, s);
                return;
            }
            continue;
        }
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR))
            return;
        slot_close(l, s); /* 0: the client closed its side; or an error */
        return;
    }
}

static void *linger_main(void *arg)
{
    gm_linger *l = arg;
    struct epoll_event ev[64];
    for (;;) {
        int n = epoll_wait(l->epfd, ev, 64, 250);
        double now = gm_clock_seconds();
        pthread_mutex_lock(&l->lock);
        if (l->stopping) {
            pthread_mutex_unlock(&l->lock);
            break;
        }
        for (int i = 0; i < n; i++) {
            if (ev[i].data.ptr == NULL)
                continue; /* the wake-up descriptor */
            linger_slot *s = ev[i].data.ptr;
            if (s->fd >= 0)
                slot_drain(l, s, now);
        }
        for (size_t i = 0; i < l->slots; i++) {
            linger_slot *s = &l->table[i];
            if (s->fd >= 0 &&
                (now - s->start > GM_LINGER_SECONDS || now - s->last > GM_LINGER_IDLE_SECONDS))
                slot_close(l, s);
        }
        pthread_mutex_unlock(&l->lock);
    }
    return NULL;
}

gm_linger *gm_linger_start(size_t slots)
{
    gm_linger *l = calloc(1, sizeof *l);
    if (l == NULL)
        return NULL;
    l->slots = slots;
    l->table = calloc(slots > 0 ? slots : 1, sizeof *l->table);
    l->epfd = epoll_create1(EPOLL_CLOEXEC);
    l->wakefd = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    if (l->table == NULL || l->epfd < 0 || l->wakefd < 0) {
        if (l->epfd >= 0)
            close(l->epfd);
        if (l->wakefd >= 0)
            close(l->wakefd);
        free(l->table);
        free(l);
        return NULL;
    }
    for (size_t i = 0; i < slots; i++)
        l->table[i].fd = -1;
    struct epoll_event ev = {.events = EPOLLIN, .data.ptr = NULL};
    epoll_ctl(l->epfd, EPOLL_CTL_ADD, l->wakefd, &ev);
    pthread_mutex_init(&l->lock, NULL);
    if (pthread_create(&l->thread, NULL, linger_main, l) != 0) {
        pthread_mutex_destroy(&l->lock);
        close(l->epfd);
        close(l->wakefd);
        free(l->table);
        free(l);
        return NULL;
    }
    return l;
}

void gm_linger_add(gm_linger *l, int fd)
{
    if (fd < 0)
        return;
    if (l == NULL) {
        close(fd);
        return;
    }
    double now = gm_clock_seconds();
    pthread_mutex_lock(&l->lock);
    linger_slot *s = NULL;
    for (size_t i = 0; i < l->slots && !l->stopping; i++) {
        if (l->table[i].fd < 0) {
            s = &l->table[i];
            break;
        }
    }
    if (s != NULL) {
        /* Our side is done: say so (FIN) in case it was not yet. */
        shutdown(fd, SHUT_WR);
        s->fd = fd;
        s->bytes = 0;
        s->start = s->last = now;
        struct epoll_event ev = {.events = EPOLLIN | EPOLLRDHUP, .data.ptr = s};
        if (epoll_ctl(l->epfd, EPOLL_CTL_ADD, fd, &ev) != 0) {
            close(fd);
            s->fd = -1;
        } else {
            l->active++;
            l->total++;
        }
    } else {
        close(fd);
    }
    pthread_mutex_unlock(&l->lock);
}

size_t gm_linger_active(gm_linger *l)
{
    if (l == NULL)
        return 0;
    pthread_mutex_lock(&l->lock);
    size_t n = l->active;
    pthread_mutex_unlock(&l->lock);
    return n;
}

unsigned long gm_linger_total(gm_linger *l)
{
    if (l == NULL)
        return 0;
    pthread_mutex_lock(&l->lock);
    unsigned long n = l->total;
    pthread_mutex_unlock(&l->lock);
    return n;
}

void gm_linger_free(gm_linger *l)
{
    if (l == NULL)
        return;
    pthread_mutex_lock(&l->lock);
    l->stopping = 1;
    pthread_mutex_unlock(&l->lock);
    uint64_t one = 1;
    if (write(l->wakefd, &one, sizeof one) < 0) {
        /* the 250 ms poll wakes the thread anyway */
    }
    pthread_join(l->thread, NULL);
    for (size_t i = 0; i < l->slots; i++) {
        if (l->table[i].fd >= 0)
            close(l->table[i].fd);
    }
    close(l->epfd);
    close(l->wakefd);
    pthread_mutex_destroy(&l->lock);
    free(l->table);
    free(l);
}
