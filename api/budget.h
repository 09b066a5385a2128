/* A memory budget shared by the requests a server holds (--max-memory),
 * and the hook through which the api's buffers draw on it.
 *
 * One account, reserve before allocate: whoever is about to hold request
 * memory takes the bytes from the budget first, and does not allocate when
 * the budget refuses (the request is then answered 503); the bytes are
 * given back when freed.  The server takes for request bodies (and the
 * bound on their parse tree), stream buffers and replies; the api's gm_buf
 * (api/buf.h) takes for every buffer it grows - renders, sweep collectors,
 * problem documents - on a thread bound to a budget with gm_budget_bind.
 * With no budget bound (the CLI), nothing is counted. */
#ifndef GM_API_BUDGET_H
#define GM_API_BUDGET_H

#include <stdatomic.h>
#include <stddef.h>

typedef struct gm_budget {
    atomic_size_t used;
    size_t max;
    atomic_size_t high;    /* the most ever used at once */
    atomic_ulong refusals; /* takes refused */
} gm_budget;

void gm_budget_init(gm_budget *b, size_t max);

/* Takes n bytes if the total stays within max: 0, or -1 (nothing taken).
 * b NULL: 0.  Thread-safe. */
int gm_budget_take(gm_budget *b, size_t n);

/* Counts n bytes even past max (memory already held, e.g. a finished
 * reply that must still be sent).  b NULL: no-op. */
void gm_budget_force(gm_budget *b, size_t n);

/* Gives back n bytes taken or forced before.  b NULL: no-op. */
void gm_budget_give(gm_budget *b, size_t n);

size_t gm_budget_used(gm_budget *b);

/* The budget the api's buffers created on this thread draw on (NULL:
 * none).  A buffer keeps the budget it was created under. */
void gm_budget_bind(gm_budget *b);
gm_budget *gm_budget_bound(void);

/* Makes cJSON allocate through the budget bound to the calling thread, so
 * that a request's parse tree is counted as it is built (each block carries
 * its size and budget in a 16-byte header).  Call once, before any cJSON
 * allocation and before threads start. */
void gm_budget_cjson_hooks(void);

/* 1 when a take on this thread was refused since the last call (which
 * clears it): a parse that failed for that is a 503, not a 400. */
int gm_budget_refused_here(void);

#endif
