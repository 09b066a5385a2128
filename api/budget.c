/* The memory budget (see budget.h). */
#include "budget.h"

#include <cjson/cJSON.h>
#include <stdlib.h>

static _Thread_local gm_budget *bound;
static _Thread_local int refused_here;

void gm_budget_init(gm_budget *b, size_t max)
{
    atomic_init(&b->used, 0);
    atomic_init(&b->high, 0);
    atomic_init(&b->refusals, 0);
    b->max = max;
}

static void note_high(gm_budget *b, size_t now)
{
    size_t high = atomic_load(&b->high);
    while (now > high && !atomic_compare_exchange_weak(&b->high, &high, now))
        ;
}

int gm_budget_take(gm_budget *b, size_t n)
{
    if (b == NULL || n == 0)
        return 0;
    size_t used = atomic_load(&b->used);
    do {
        if (n > b->max || used > b->max - n) {
            atomic_fetch_add(&b->refusals, 1);
            refused_here = 1;
            return -1;
        }
    } while (!atomic_compare_exchange_weak(&b->used, &used, used + n));
    note_high(b, used + n);
    return 0;
}

void gm_budget_force(gm_budget *b, size_t n)
{
    if (b == NULL || n == 0)
        return;
    note_high(b, atomic_fetch_add(&b->used, n) + n);
}

void gm_budget_give(gm_budget *b, size_t n)
{
    if (b != NULL && n > 0)
        atomic_fetch_sub(&b->used, n);
}

size_t gm_budget_used(gm_budget *b) { return b != NULL ? atomic_load(&b->used) : 0; }

void gm_budget_bind(gm_budget *b) { bound = b; }

gm_budget *gm_budget_bound(void) { return bound; }

int gm_budget_refused_here(void)
{
    int r = refused_here;
    refused_here = 0;
    return r;
}

/* cJSON's blocks: a header with the budget and the size, then the data
 * (16 bytes keep the data aligned as malloc's is). */
typedef union block_head {
    struct {
        gm_budget *budget;
        size_t size;
    } h;
    max_align_t align;
} block_head;

static void *budget_malloc(size_t n)
{
    gm_budget *b = bound;
    size_t total = n + sizeof(block_head);
    if (total < n || gm_budget_take(b, total) != 0)
        return NULL;
    block_head *p = malloc(total);
    if (p == NULL) {
        gm_budget_give(b, total);
        return NULL;
    }
    p->h.budget = b;
    p->h.size = total;
    return p + 1;
}

static void budget_free(void *ptr)
{
    if (ptr == NULL)
        return;
    block_head *p = (block_head *)ptr - 1;
    gm_budget_give(p->h.budget, p->h.size);
    free(p);
}

void gm_budget_cjson_hooks(void)
{
    cJSON_Hooks hooks = {budget_malloc, budget_free};
    cJSON_InitHooks(&hooks);
}
