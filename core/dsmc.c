/* The simulation (see dsmc.h): the collision rule, one replica's event
 * loop, and the threaded driver over the replicas. */
#include "dsmc.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cooling.h"
#include "dsmc_moments.h"
#include "limits.h"
#include "clock.h"

/* Candidates between two checks of the deadline and the stop flag (about a
 * millisecond of work). */
#define GM_DSMC_CHUNK ((uint64_t)1 << 15)

/* The majorant bound of a speed is inflated by this much, so that the
 * rounding of |v_a - v_b| can never exceed vmax_a + vmax_b. */
#define GM_DSMC_VMAX_SLACK (1.0 + 1e-12)

/* Speed bins of the binned majorant, per species: bin j < B-1 holds the
 * speeds in [vtop 2^((j-B)/4), vtop 2^((j-B+1)/4)) (bin 0 everything
 * below), the top bin the speeds above vtop 2^(-1/4); vtop is the largest
 * speed at the last layout.  32 quarter-octaves span a factor 256 in speed:
 * a bound overshoots a speed by at most 2^(1/4) (9 % on average). */
#define GM_DSMC_BINS_PER_OCTAVE 2
#define GM_DSMC_BINS 16

/* The binned layout is renewed every this many x N candidates (the bins
 * follow a cooling gas on their own; the layout only recentres them). */
#define GM_DSMC_RELAYOUT 8

/* Candidates drawn ahead of their use (species majorant), so that their
 * velocities and states arrive from memory in the meantime.  With the two
 * speed levels a candidate is short (2.6 per collision), and one ahead
 * left the loads of a replica that does not fit in L2 waiting: measured
 * at 60 000 particles x 4 replicas on one thread (CPU s, medians of 7),
 * 1 ahead 0.72 s, 2: 0.68, 3: 0.64-0.66, 4: 0.64-0.65, 6: 0.64, 8: 0.65. */
#ifndef GM_DSMC_AHEAD
#define GM_DSMC_AHEAD 4
#endif

/* The hot loops are compiled twice, for the x86-64 baseline and for AVX2
 * (GCC's function multiversioning: the loader picks the one the processor
 * runs, so the build stays portable).  The AVX2 copy runs the same
 * floating-point operations in the same order -- its gain is the VEX
 * encoding's three operands, which save the register copies of SSE2 (5-6 %
 * of the instructions a collision) -- and no fused multiply-add (not in
 * that target, and ISO C mode does not contract): the bytes of a
 * simulation are the same on either, so ranks on different nodes agree. */
#ifndef GM_DSMC_CLONES /* -DGM_DSMC_CLONES= builds the baseline copy only */
/* Not in sanitizer builds: the clones are chosen by an ifunc resolver that
 * the loader runs before ThreadSanitizer's runtime is up, and the
 * instrumented resolver crashes there; those builds check correctness, for
 * which the baseline copy is the same code. */
#if defined(__x86_64__) && defined(__linux__) && defined(__has_attribute) &&                       \
    !defined(__SANITIZE_THREAD__) && !defined(__SANITIZE_ADDRESS__)
#if __has_attribute(target_clones)
#define GM_DSMC_CLONES __attribute__((target_clones("avx2", "default")))
#endif
#endif
#endif
#ifndef GM_DSMC_CLONES
#define GM_DSMC_CLONES
#endif

/* ---- the collision rule ------------------------------------------------ */

void gm_dsmc_pair_init(const gm_mixture *mix, size_t k, size_t i, gm_dsmc_pair *pair)
{
    size_t p = k * mix->n + i;
    pair->inv_m_k = 1.0 / mix->mass[k];
    pair->inv_m_i = 1.0 / mix->mass[i];
    pair->alpha = mix->alpha[p];
    pair->eta = mix->eta[p];
    pair->half_sigma_k = 0.5 * mix->diameter[k];
    pair->half_sigma_i = 0.5 * mix->diameter[i];
    pair->rough = mix->eta[p] > 0;
    /* sigma/(2I) with I = q m sigma^2/4; eta > 0 implies q_k, q_i > 0 */
    pair->spin_k = pair->rough ? 2.0 / (mix->inertia[k] * mix->mass[k] * mix->diameter[k]) : 0.0;
    pair->spin_i = pair->rough ? 2.0 / (mix->inertia[i] * mix->mass[i] * mix->diameter[i]) : 0.0;
}

static inline void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* The rule itself, inlined into the event loop (gm_dsmc_collide is its
 * exported face). */
static inline __attribute__((always_inline)) void collide(const gm_dsmc_pair *pair,
                                                          const double e[3], double v1[3],
                                                          double w1[3], double v2[3], double w2[3],
                                                          int update2)
{
    double g[3] = {v1[0] - v2[0], v1[1] - v2[1], v1[2] - v2[2]};
    if (pair->rough) {
        /* g = v_ki - e x (sigma_k/2 w_k + sigma_i/2 w_i), e from k to i */
        double s[3], exs[3];
        for (int c = 0; c < 3; c++)
            s[c] = pair->half_sigma_k * w1[c] + pair->half_sigma_i * w2[c];
        cross(e, s, exs);
        for (int c = 0; c < 3; c++)
            g[c] -= exs[c];
    }
    double gn = g[0] * e[0] + g[1] * e[1] + g[2] * e[2];
    double d[3];
    for (int c = 0; c < 3; c++) {
        double g_n = gn * e[c];
        d[c] = pair->alpha * g_n + pair->eta * (g[c] - g_n); /* eq. v1v2 */
    }
    for (int c = 0; c < 3; c++)
        v1[c] -= d[c] * pair->inv_m_k;
    if (update2)
        for (int c = 0; c < 3; c++)
            v2[c] += d[c] * pair->inv_m_i;
    if (pair->rough) {
        /* the w' update: e x D = eta e x g_t (e x g_n = 0) */
        double exd[3];
        cross(e, d, exd);
        for (int c = 0; c < 3; c++)
            w1[c] -= pair->spin_k * exd[c];
        if (update2)
            for (int c = 0; c < 3; c++)
                w2[c] -= pair->spin_i * exd[c];
    }
}

void gm_dsmc_collide(const gm_dsmc_pair *pair, const double e[3], double v1[3], double w1[3],
                     double v2[3], double w2[3], int update2)
{
    collide(pair, e, v1, w1, v2, w2, update2);
}

/* Inlined into the event loop, so that the generator's state stays in
 * registers (gm_dsmc_sample_contact is its exported face).
 *
 * e = w / |w|, w = z + n with z = u/|u| and n uniform on the unit sphere:
 * z + n is then uniform on the unit sphere centred at z, which passes
 * through the origin, and the direction of a uniform point of that sphere
 * seen from the origin has the density cos(theta)/pi on the half sphere
 * around z (a point in direction e lies at distance 2 cos(theta), where
 * the sphere's normal makes the angle theta with e, so the solid angle
 * dOmega holds the area 4 cos(theta) dOmega of the sphere's 4 pi): the
 * density proportional to u.e that is wanted, with no basis around z and
 * no trigonometry.  n by Marsaglia's method ("Choosing a point from the
 * surface of a sphere", 1972): (p, q) uniform in the unit disc, s = p^2 +
 * q^2, n = (2 p sqrt(1-s), 2 q sqrt(1-s), 1 - 2 s).  w vanishes only for n =
 * -z, which has probability 0; it is drawn again if rounding ever gets it
 * there. */
static inline __attribute__((always_inline)) void sample_contact(gm_rng *rng, const double u[3],
                                                                 double e[3])
{
    double su = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    double w[3], ww;
    do {
        double p, q, s;
        do {
            uint64_t x = gm_rng_next(rng); /* p and q from its halves */
            p = gm_rng_sym32((uint32_t)x);
            q = gm_rng_sym32((uint32_t)(x >> 32));
            s = p * p + q * q;
        } while (s >= 1.0);
        double h = 2.0 * sqrt(1.0 - s) * su; /* |u| n = (h p, h q, |u| (1 - 2s)) */
        w[0] = u[0] + h * p;
        w[1] = u[1] + h * q;
        w[2] = u[2] + su * (1.0 - 2.0 * s);
        ww = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    } while (!(ww > 0x1p-900 * su * su));
    double inv = 1.0 / sqrt(ww);
    for (int c = 0; c < 3; c++)
        e[c] = w[c] * inv;
}

void gm_dsmc_sample_contact(gm_rng *rng, const double u[3], double e[3])
{
    sample_contact(rng, u, e);
}

/* ---- one replica ------------------------------------------------------- */

/* Particles are stored in three arrays (112 bytes per particle in all): a
 * candidate reads two velocities only, so the array it draws from at random
 * is the smallest (24 bytes a particle); an accepted collision also needs
 * the spin and the displacement, which share one cache line; v(0) is read
 * by the observations only.  Cache misses are what the speed of a large
 * simulation depends on. */
typedef struct gm_vec3 {
    double c[3];
} gm_vec3;

/* Two doubles in one SSE2/NEON register (a GCC and Clang extension);
 * for the observations. */
typedef double gm_v2d __attribute__((vector_size(16)));

/* Four doubles (two SSE2 registers, or one AVX register in the AVX2 copy
 * of the loops), for the observations. */
typedef double gm_v4d __attribute__((vector_size(32)));

/* p[0], p[1] as a vector (an unaligned load). */
static inline gm_v2d load2(const double *p)
{
    gm_v2d r;
    memcpy(&r, p, sizeof r);
    return r;
}

typedef struct gm_state {
    double w[3]; /* angular velocity */
    double R[3]; /* displacement at time t */
    double t;    /* time of the last velocity change */
    double pad;
} gm_state;

/* A species pair that collides: particles a in [base_a, base_a + n_a) of
 * species k, b in [base_b, base_b + n_b) of species i (the same block for a
 * self pair).  For a tracer pair, k is the tracer and i a host that does
 * not change. */
typedef struct gm_dsmc_class {
    size_t k, i;
    size_t base_a, n_a, base_b, n_b;
    int self, one_sided;
    double weight;   /* pairs x pi sigma_ki^2 g2_ki / V (x N/(N-1) for a self pair) */
    double per_pair; /* weight / pairs */
    gm_dsmc_pair pair;
} gm_dsmc_class;

/* What a candidate of the species majorant reads of its sub-class (a
 * species pair and a speed level of each side), packed in one small
 * record: the alias table's entry (cut, alias: Walker's method, one
 * uniform picks a sub-class in proportion to its majorant rate; see
 * sub_of32), the bound U_a + U_b times 2^-32 (vsum32, so that a 32-bit
 * uniform's integer times it is the uniform times the bound), the two
 * blocks, the species pair (cls); for a pair
 * within one block the second draw is among n - 1 and skips the first
 * (adj = 1).  thr_a, thr_b: the squared speed up to which a particle of
 * the side's block, after a collision, needs neither a new vmax nor a move
 * to a faster block (min(c_l^2, vmax^2) for a block of bound c_l, vmax^2
 * for the top one, infinite for a tracer pair's host): the blocks and bounds stay
 * fixed until the table is rebuilt, so one comparison a side replaces the
 * per-species look-ups of raise_vmax and settle_level. */
typedef struct gm_dsmc_hot {
    uint64_t cut;
    double vsum32;
    uint32_t base_a, n_a, base_b, n_b, adj, alias, cls, pad;
    double thr_a, thr_b;
} gm_dsmc_hot;

/* The species majorant's speed levels: species k's particles sit in
 * GM_DSMC_LEVELS blocks, block l in [start_l, start_(l+1)) with the speed
 * bound c_l (c_0 < c_1 < ...; the top block's bound is vmax_k).  Every
 * block above the lowest has more room than the particles of its speed
 * class need, the slack filled with particles of the class below, so that
 * a particle that becomes too fast for its block swaps places with one of
 * those and the blocks (hence the majorant rates) stay as they are until
 * the next rescan.  Three levels: 42-43 % of the candidates collide at
 * 60 000 particles, against 37-38 % with two (docs/scale.md). */
#ifndef GM_DSMC_LEVELS
#define GM_DSMC_LEVELS 3
#endif
#define GM_DSMC_LEVEL_BINS 64
#define GM_DSMC_SEARCH_TRIES 16
/* The levels are re-sorted at every rescan, every RESCAN x N candidates
 * (measured at 60 000 particles, three levels, Fig. 1 / binary: 2: 846 /
 * 885 instructions a collision, 3: 835 / 866, 4: 837 / 866; in time 3 was
 * 3-4 % faster than 2, 4 within the noise of 3 -- staler bounds cost
 * candidates, rescans cost passes). */
#ifndef GM_DSMC_LEVEL_RESCAN
#define GM_DSMC_LEVEL_RESCAN 3
#endif

struct gm_dsmc_replica {
    const gm_mixture *mix;
    size_t n, total;
    size_t *base, *count;
    int *tracer;
    double *inertia; /* I_k; 0 for species that do not rotate */
    double *vmax;    /* per species: >= every speed of the species */
    gm_vec3 *v;      /* velocity */
    gm_state *st;    /* spin, displacement */
    gm_vec3 *v0;     /* velocity at time 0 */
    gm_dsmc_class *cls;
    size_t n_cls;
    double *cum;      /* cumulative majorant rates of the classes */
    double *vsum;     /* per class: vmax_k + vmax_i (the species majorant's bound) */
    gm_dsmc_hot *hot; /* per sub-class: what the species loop reads */
    double *aprob;    /* per sub-class: its alias cell's own share (Vose) */
    size_t n_sub;     /* sub-classes in hot */
    double *lv_c;     /* species k: lv_c[k (L-1) + l], the bound of block l < L-1 */
    size_t *lv_start; /* species k: lv_start[k (L+1) + l], l = 0..L, block l's start */
    size_t *lv_cur;   /* species k: lv_cur[k L + l], where the search of block l
                       * for a slower particle resumes (offset in the block) */
    double rate;      /* total majorant rate */
    int dirty;        /* cum out of date */
    double time;
    uint64_t collisions, candidates, since_rescan, rescan_every;
    gm_rng rng;

    /* The candidate clock (the burst loops): E is the sum of the
     * exponential waiting times (in units of 1/rate) since t0; the target
     * is reached when E >= thr = rate (target - t0). */
    double t0, E, thr, target, inv_rate;
    int armed, capped;
    gm_rng_exp_table zexp; /* the exponential ziggurat's table */

    /* The species majorant's pending candidates (species_burst), oldest
     * first; has_next = 0: none (a new table). */
    int has_next;
    size_t next_c[GM_DSMC_AHEAD], next_a[GM_DSMC_AHEAD], next_b[GM_DSMC_AHEAD];

    /* The binned majorant (gm_dsmc_majorant): per particle a bound U_a >=
     * |v_a|, the upper edge of its speed bin; particles of species k sit in
     * perm[base_k, base_k + N_k) sorted by bin, bin j of species k in
     * [bstart[kB + j], + bcount[kB + j]). */
    int binned;
    uint32_t *perm, *pos; /* perm[pos[a]] = a */
    uint8_t *bin;         /* bin of particle a */
    uint32_t *bstart, *bcount;
    double *edge;      /* n x B speed bounds */
    double *vtop2_inv; /* per species: 1 / vtop^2 of the layout */
    double *S;         /* per species: sum of the bounds U_a */
    int *S_dirty;
};

int gm_dsmc_layout(const gm_mixture *mix, size_t particles, size_t *counts, gm_error *err)
{
    size_t n = mix->n, n_tracers = 0;
    for (size_t k = 0; k < n; k++)
        n_tracers += mix->density[k] > 0 ? 0 : 1;
    size_t per_tracer = particles / n;
    size_t hosts = particles - n_tracers * per_tracer;
    /* largest remainders: floor shares, then one more to the species with
     * the largest fractional parts (ties to the lower index) */
    size_t given = 0;
    double *frac = malloc(n * sizeof *frac);
    if (frac == NULL)
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory");
    for (size_t k = 0; k < n; k++) {
        if (mix->density[k] > 0) {
            double share = (double)hosts * (mix->density[k] / mix->total_density);
            counts[k] = (size_t)floor(share);
            frac[k] = share - (double)counts[k];
            given += counts[k];
        } else {
            counts[k] = per_tracer;
            frac[k] = -1.0;
        }
    }
    while (given < hosts) {
        size_t best = 0;
        for (size_t k = 1; k < n; k++)
            if (frac[k] > frac[best])
                best = k;
        if (frac[best] < 0)
            break;
        counts[best]++;
        frac[best] = -1.0;
        given++;
    }
    free(frac);
    for (size_t k = 0; k < n; k++) {
        if (counts[k] < GM_DSMC_MIN_PER_SPECIES) {
            double need = mix->density[k] > 0
                              ? GM_DSMC_MIN_PER_SPECIES * mix->total_density / mix->density[k]
                              : (double)(GM_DSMC_MIN_PER_SPECIES * n);
            return gm_fail(err, GM_EINVAL, (int)k, "",
                           "species %zu would get %zu of the %zu simulated particles, fewer "
                           "than %d; ask for at least %.0f particles",
                           k + 1, counts[k], particles, GM_DSMC_MIN_PER_SPECIES, ceil(need));
        }
    }
    return GM_OK;
}

void gm_dsmc_replica_free(gm_dsmc_replica *rep)
{
    if (rep == NULL)
        return;
    free(rep->base);
    free(rep->v);
    free(rep->st);
    free(rep->v0);
    free(rep->cls);
    free(rep->hot);
    free(rep->aprob);
    free(rep->lv_c);
    free(rep->cum);
    free(rep->perm);
    free(rep->bstart);
    free(rep->edge);
    free(rep);
}

gm_dsmc_replica *gm_dsmc_replica_alloc(const gm_mixture *mix, const size_t *counts)
{
    return gm_dsmc_replica_alloc_with(mix, counts, GM_DSMC_MAJORANT_SPECIES);
}

gm_dsmc_replica *gm_dsmc_replica_alloc_with(const gm_mixture *mix, const size_t *counts,
                                            gm_dsmc_majorant majorant)
{
    if (mix == NULL || !mix->prepared || counts == NULL)
        return NULL;
    size_t n = mix->n, total = 0, hosts = 0;
    for (size_t k = 0; k < n; k++) {
        if (counts[k] < GM_DSMC_MIN_PER_SPECIES || counts[k] > GM_DSMC_MAX_PARTICLES)
            return NULL;
        total += counts[k];
        if (mix->density[k] > 0)
            hosts += counts[k];
    }
    if (total > GM_DSMC_MAX_PARTICLES + (size_t)GM_MAX_SPECIES * GM_DSMC_MIN_PER_SPECIES)
        return NULL;
    gm_dsmc_replica *rep = calloc(1, sizeof *rep);
    if (rep == NULL)
        return NULL;
    rep->mix = mix;
    rep->n = n;
    rep->total = total;
    gm_rng_exp_table_init(&rep->zexp);
    /* base, count (size_t), then tracer (int), inertia and vmax (double) */
    size_t words = 2 * n * sizeof(size_t) + n * sizeof(int) + 2 * n * sizeof(double);
    rep->base = calloc(1, words + 2 * sizeof(double));
    size_t max_cls = n * (n + 1) / 2 + n * n;
    rep->cls = calloc(max_cls, sizeof *rep->cls);
    /* sub-classes: 6 for a species with itself, 9 for a pair (three
     * levels a side), at most 4.5 n^2 + 1.5 n in all, below 4 max_cls */
    rep->hot = calloc(4 * max_cls, sizeof *rep->hot);
    rep->aprob = calloc(4 * max_cls, sizeof *rep->aprob);
    /* lv_c (double), lv_start and lv_cur (size_t) */
    rep->lv_c = calloc(n * (GM_DSMC_LEVELS - 1) + n * (2 * GM_DSMC_LEVELS + 1), sizeof(double));
    rep->cum = calloc(2 * max_cls, sizeof *rep->cum);
    rep->v = calloc(total, sizeof *rep->v);
    rep->st = aligned_alloc(64, total * sizeof *rep->st);
    rep->v0 = calloc(total, sizeof *rep->v0);
    if (rep->base == NULL || rep->cls == NULL || rep->hot == NULL || rep->aprob == NULL ||
        rep->lv_c == NULL || rep->cum == NULL || rep->v == NULL || rep->st == NULL ||
        rep->v0 == NULL) {
        gm_dsmc_replica_free(rep);
        return NULL;
    }
    rep->vsum = rep->cum + max_cls;
    rep->lv_start = (size_t *)(void *)(rep->lv_c + n * (GM_DSMC_LEVELS - 1));
    rep->lv_cur = rep->lv_start + n * (GM_DSMC_LEVELS + 1);
    rep->count = rep->base + n;
    double *dbl = (double *)(void *)(rep->count + n);
    rep->inertia = dbl;
    rep->vmax = dbl + n;
    rep->tracer = (int *)(void *)(dbl + 2 * n);
    size_t at = 0;
    for (size_t k = 0; k < n; k++) {
        rep->base[k] = at;
        rep->count[k] = counts[k];
        at += counts[k];
        rep->tracer[k] = !(mix->density[k] > 0);
        rep->inertia[k] = mix->rotates[k] ? 0.25 * mix->inertia[k] * mix->mass[k] *
                                                mix->diameter[k] * mix->diameter[k]
                                          : 0.0;
    }

    /* One statistical weight for every particle: V = N_hosts / n. */
    double inv_volume = mix->total_density / (double)hosts;
    size_t c = 0;
    for (size_t k = 0; k < n; k++) {
        for (size_t i = 0; i < n; i++) {
            int host_k = !rep->tracer[k], host_i = !rep->tracer[i];
            /* host pairs once (k <= i); tracer k with every host i */
            if (host_k && !(host_i && k <= i))
                continue;
            if (!host_k && !host_i)
                continue;
            gm_dsmc_class *cl = &rep->cls[c];
            size_t p = k * n + i;
            double sigma = mix->sigma_red[p];
            double per_pair = M_PI * sigma * sigma * mix->g2[p] * inv_volume;
            double pairs;
            cl->k = k;
            cl->i = i;
            cl->base_a = rep->base[k];
            cl->n_a = counts[k];
            cl->base_b = rep->base[i];
            cl->n_b = counts[i];
            cl->self = k == i;
            cl->one_sided = !host_k;
            if (cl->self) {
                /* N(N-1)/2 pairs at N/(N-1) times the rate per pair: each
                 * particle meets its own species at the density N/V */
                pairs = 0.5 * (double)counts[k] * (double)(counts[k] - 1);
                per_pair *= (double)counts[k] / (double)(counts[k] - 1);
            } else {
                pairs = (double)counts[k] * (double)counts[i];
            }
            cl->weight = pairs * per_pair;
            cl->per_pair = per_pair;
            if (!(cl->weight > 0))
                continue;
            gm_dsmc_pair_init(mix, k, i, &cl->pair);
            c++;
        }
    }
    rep->n_cls = c;
    rep->rescan_every = total > 4096 ? total : 4096;
    if (majorant != GM_DSMC_MAJORANT_BINNED)
        /* the species majorant's vmax bounds only its fast block: a staler
         * bound costs little, a rescan (which also sorts the levels) more */
        rep->rescan_every *= GM_DSMC_LEVEL_RESCAN;
    if (majorant == GM_DSMC_MAJORANT_BINNED) {
        rep->binned = 1;
        rep->rescan_every *= GM_DSMC_RELAYOUT;
        size_t nb = n * GM_DSMC_BINS;
        /* perm, pos (uint32), bin (uint8): 9 bytes a particle */
        rep->perm = malloc(total * (2 * sizeof(uint32_t) + 1));
        rep->bstart = malloc(2 * nb * sizeof(uint32_t));
        rep->edge = malloc((nb + 3 * n) * sizeof(double));
        if (rep->perm == NULL || rep->bstart == NULL || rep->edge == NULL) {
            gm_dsmc_replica_free(rep);
            return NULL;
        }
        rep->pos = rep->perm + total;
        rep->bin = (uint8_t *)(rep->pos + total);
        rep->bcount = rep->bstart + nb;
        rep->vtop2_inv = rep->edge + nb;
        rep->S = rep->vtop2_inv + n;
        rep->S_dirty = (int *)(void *)(rep->S + n); /* n ints fit in n doubles */
    }
    return rep;
}

/* ---- the binned majorant ---- */

/* The bin of a speed s (s2 = s^2) in species k's layout. */
static inline unsigned speed_bin(const gm_dsmc_replica *rep, size_t k, double s2)
{
    double x = s2 * rep->vtop2_inv[k];
    if (!(x > 0x1p-1000))
        return 0;
    /* the binary exponent of x, read from its bits (x normal, > 0) */
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    int e = (int)(bits >> 52) - 1023; /* x in [2^e, 2^(e+1)) */
#if GM_DSMC_BINS_PER_OCTAVE == 4
    /* x in [2^(h/2), 2^((h+1)/2)): s in a quarter octave */
    int h = 2 * e + (x >= ldexp(M_SQRT2, e));
#else
    /* x in [2^h, 2^(h+1)): s in a half octave */
    int h = e;
#endif
    int j = h + GM_DSMC_BINS;
    return j < 0 ? 0 : j > GM_DSMC_BINS - 1 ? GM_DSMC_BINS - 1 : (unsigned)j;
}

static inline double speed2(const gm_dsmc_replica *rep, size_t a)
{
    const double *x = rep->v[a].c;
    return x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
}

/* Sorts every species' particles into bins around its vmax (a counting
 * sort) and sets the bounds. */
static void layout_bins(gm_dsmc_replica *rep)
{
    for (size_t k = 0; k < rep->n; k++) {
        size_t b0 = rep->base[k], N = rep->count[k];
        uint32_t *bs = rep->bstart + k * GM_DSMC_BINS, *bc = rep->bcount + k * GM_DSMC_BINS;
        double *edge = rep->edge + k * GM_DSMC_BINS, vtop = rep->vmax[k];
        rep->vtop2_inv[k] = vtop > 0 ? 1.0 / (vtop * vtop) : 0.0;
        for (unsigned j = 0; j < GM_DSMC_BINS; j++) {
            edge[j] = vtop * exp2(((double)j - (GM_DSMC_BINS - 1)) / GM_DSMC_BINS_PER_OCTAVE) *
                      GM_DSMC_VMAX_SLACK;
            bc[j] = 0;
        }
        edge[GM_DSMC_BINS - 1] = vtop; /* vmax already carries the slack */
        for (size_t a = b0; a < b0 + N; a++) {
            unsigned j = speed_bin(rep, k, speed2(rep, a));
            rep->bin[a] = (uint8_t)j;
            bc[j]++;
        }
        uint32_t at = (uint32_t)b0;
        for (unsigned j = 0; j < GM_DSMC_BINS; j++) {
            bs[j] = at;
            at += bc[j];
        }
        /* place, counting up from each start (bc restored below) */
        for (unsigned j = 0; j < GM_DSMC_BINS; j++)
            bc[j] = 0;
        for (size_t a = b0; a < b0 + N; a++) {
            unsigned j = rep->bin[a];
            uint32_t p = bs[j] + bc[j]++;
            rep->perm[p] = (uint32_t)a;
            rep->pos[a] = p;
        }
        rep->S_dirty[k] = 1;
    }
}

static inline void perm_swap(gm_dsmc_replica *rep, uint32_t p, uint32_t q)
{
    uint32_t a = rep->perm[p], b = rep->perm[q];
    rep->perm[p] = b;
    rep->perm[q] = a;
    rep->pos[b] = p;
    rep->pos[a] = q;
}

/* Moves particle a of species k to bin `to`, one boundary at a time: the
 * segments stay contiguous. */
static void bin_move(gm_dsmc_replica *rep, size_t k, uint32_t a, unsigned to)
{
    unsigned j = rep->bin[a];
    uint32_t *bs = rep->bstart + k * GM_DSMC_BINS, *bc = rep->bcount + k * GM_DSMC_BINS;
    while (j < to) { /* a to the last slot of bin j, which then joins bin j+1 */
        perm_swap(rep, rep->pos[a], bs[j] + bc[j] - 1);
        bc[j]--;
        bs[j + 1]--;
        bc[j + 1]++;
        j++;
    }
    while (j > to) { /* a to the first slot of bin j, which then joins bin j-1 */
        perm_swap(rep, rep->pos[a], bs[j]);
        bc[j]--;
        bs[j]++;
        bc[j - 1]++;
        j--;
    }
    const double *edge = rep->edge + k * GM_DSMC_BINS;
    rep->S[k] += edge[to] - edge[rep->bin[a]];
    rep->bin[a] = (uint8_t)to;
}

/* After particle a of species k changed velocity: its bin, and the top
 * bound when it moves faster than every bound. */
static inline void rebin(gm_dsmc_replica *rep, size_t k, size_t a)
{
    double s2 = speed2(rep, a);
    unsigned j = speed_bin(rep, k, s2);
    double *top = rep->edge + k * GM_DSMC_BINS + GM_DSMC_BINS - 1;
    if (j == GM_DSMC_BINS - 1 && s2 > *top * *top) {
        /* exact again from the counts: a new top bound is rare */
        *top = sqrt(s2) * GM_DSMC_VMAX_SLACK;
        rep->vmax[k] = *top;
        rep->S_dirty[k] = 1;
        rep->dirty = 1;
    }
    if (j != rep->bin[a]) {
        /* S follows by the difference of the bounds; it is recomputed
         * exactly at every layout and new top bound, so that its rounding
         * (1e-16 relative a move) never accumulates */
        bin_move(rep, k, (uint32_t)a, j);
        rep->dirty = 1;
    }
}

/* A particle of species k drawn with probability U_a / S_k. */
static inline size_t pick_weighted(gm_dsmc_replica *rep, size_t k, gm_rng *rng)
{
    const uint32_t *bs = rep->bstart + k * GM_DSMC_BINS, *bc = rep->bcount + k * GM_DSMC_BINS;
    const double *edge = rep->edge + k * GM_DSMC_BINS;
    double x = gm_rng_uniform(rng) * rep->S[k];
    unsigned j = GM_DSMC_BINS - 1;
    for (; j > 0; j--) {
        double w = (double)bc[j] * edge[j];
        if (x < w)
            break;
        x -= w;
    }
    while (bc[j] == 0) /* only after rounding at the very end of the table */
        j = (j + 1) % GM_DSMC_BINS;
    return rep->perm[bs[j] + (uint32_t)gm_rng_below(rng, bc[j])];
}

/* ---- the species majorant's speed levels ---- */

/* Exchanges the particles at positions p and q (all their state moves:
 * which particle sits where matters only to the majorant). */
static inline void swap_particles(gm_dsmc_replica *rep, size_t p, size_t q)
{
    gm_vec3 v = rep->v[p], v0 = rep->v0[p];
    gm_state st = rep->st[p];
    rep->v[p] = rep->v[q];
    rep->v0[p] = rep->v0[q];
    rep->st[p] = rep->st[q];
    rep->v[q] = v;
    rep->v0[q] = v0;
    rep->st[q] = st;
}

/* Sorts positions [lo, hi) into speeds^2 <= lim first, faster ones last
 * (Hoare's partition: only misplaced particles move); returns where the
 * faster ones start. */
GM_DSMC_CLONES static size_t partition_speeds(gm_dsmc_replica *rep, size_t lo, size_t hi,
                                              double lim)
{
    while (lo < hi) {
        if (speed2(rep, lo) <= lim)
            lo++;
        else if (speed2(rep, hi - 1) > lim)
            hi--;
        else
            swap_particles(rep, lo++, --hi);
    }
    return lo;
}

/* The rooms of the blocks above the lowest: a quarter more than their
 * class's particles, and 8. */
static inline size_t level_room(size_t n) { return n + n / 4 + 8; }

/* Chooses species k's level bounds (from a histogram of the speeds, those
 * that minimise the sum of the bounds, which the majorant rate is
 * proportional to: two, one or no bound below vmax) and sorts the
 * particles by level.  Each block above the lowest gets a quarter more
 * room than its particles need (level_room), so that the blocks rarely
 * have to change before the next rescan. */
GM_DSMC_CLONES static void layout_levels(gm_dsmc_replica *rep, size_t k)
{
    enum { L = GM_DSMC_LEVELS };
    _Static_assert(GM_DSMC_LEVELS == 3, "layout_levels chooses two bounds");
    size_t b0 = rep->base[k], N = rep->count[k];
    size_t *start = rep->lv_start + k * (L + 1);
    double *c = rep->lv_c + k * (L - 1);
    /* the histogram is of speed^2 / vmax^2 of the last rescan (the new
     * vmax comes out of the same pass) */
    double vold = rep->vmax[k];
    if (!(vold > 0)) { /* the first layout */
        vold = 0;
        for (size_t a = b0; a < b0 + N; a++)
            vold = fmax(vold, speed2(rep, a));
        vold = sqrt(vold);
    }
    size_t hist[GM_DSMC_LEVEL_BINS] = {0};
    double scale = vold > 0 ? GM_DSMC_LEVEL_BINS / (vold * vold) : 0.0, m2 = 0;
    for (size_t a = b0; a < b0 + N; a++) {
        double s2 = speed2(rep, a);
        m2 = s2 > m2 ? s2 : m2;
        size_t j = (size_t)(s2 * scale);
        hist[j < GM_DSMC_LEVEL_BINS ? j : GM_DSMC_LEVEL_BINS - 1]++;
    }
    double vmax = sqrt(m2) * GM_DSMC_VMAX_SLACK;
    rep->vmax[k] = vmax;
    for (size_t l = 0; l < L; l++) {
        start[l] = b0; /* every particle in the top block unless levels pay */
        rep->lv_cur[k * L + l] = 0;
    }
    start[L] = b0 + N;
    c[0] = c[1] = 0;
    if (N < 4 * GM_DSMC_LEVEL_BINS || !(vmax > 0))
        return;
    /* bounds c_j = vold sqrt(j / BINS): the particles of bins >= j are
     * (about) those above c_j.  j1 = 0: one bound (block 0 empty). */
    size_t above[GM_DSMC_LEVEL_BINS + 1];
    above[GM_DSMC_LEVEL_BINS] = 0;
    for (size_t j = GM_DSMC_LEVEL_BINS; j-- > 0;)
        above[j] = above[j + 1] + hist[j];
    size_t best1 = 0, best2 = 0;
    double best_sum = (double)N * vmax;
    for (size_t j2 = GM_DSMC_LEVEL_BINS - 1; j2 >= 1; j2--) {
        size_t room2 = level_room(above[j2]);
        if (room2 >= N)
            break;
        double c2 = vold * sqrt((double)j2 / GM_DSMC_LEVEL_BINS);
        double sum = c2 * (double)(N - room2) + vmax * (double)room2;
        if (sum < best_sum) {
            best_sum = sum;
            best1 = 0;
            best2 = j2;
        }
        for (size_t j1 = j2 - 1; j1 >= 1; j1--) {
            size_t room1 = level_room(above[j1] - above[j2]);
            if (room1 + room2 >= N)
                break;
            double c1 = vold * sqrt((double)j1 / GM_DSMC_LEVEL_BINS);
            sum = c1 * (double)(N - room1 - room2) + c2 * (double)room1 + vmax * (double)room2;
            if (sum < best_sum) {
                best_sum = sum;
                best1 = j1;
                best2 = j2;
            }
        }
    }
    if (best2 == 0)
        return;
    double c1 = best1 ? vold * sqrt((double)best1 / GM_DSMC_LEVEL_BINS) : 0.0;
    double c2 = vold * sqrt((double)best2 / GM_DSMC_LEVEL_BINS);
    /* speeds^2 <= c2^2 first, the rest last; then the first part split at
     * c1^2 (two partitions swap only misplaced particles) */
    size_t hi = partition_speeds(rep, b0, b0 + N, c2 * c2);
    size_t lo = best1 ? partition_speeds(rep, b0, hi, c1 * c1) : b0;
    size_t n1 = hi - lo, n2 = b0 + N - hi;
    size_t room2 = level_room(n2);
    if (room2 >= N)
        return;
    start[2] = b0 + N - room2;
    if (best1) {
        size_t room1 = level_room(n1);
        start[1] = start[2] - b0 > room1 ? start[2] - room1 : b0;
        c[0] = c1;
    }
    c[1] = c2;
}

/* Exchanges the particles at p and q and follows the one that *track
 * points at (NULL: none). */
static inline void swap_tracked(gm_dsmc_replica *rep, size_t p, size_t q, size_t *track)
{
    swap_particles(rep, p, q);
    if (track != NULL)
        *track = *track == p ? q : *track == q ? p : *track;
}

/* After the particle at position p of species k changed velocity (its
 * speed now sqrt(s2)): while it is too fast for its block l (below the
 * top), it moves up one block, swapping places with a particle of block
 * l + 1 slow enough for block l (searched from that block's cursor, at
 * most GM_DSMC_SEARCH_TRIES places); when none is found, block l + 1 grows
 * by a quarter (at least GM_DSMC_SEARCH_TRIES places) at the expense of
 * block l -- a gas whose speeds grow, e.g. from its spin, fills the upper
 * blocks quickly -- and the majorant's table changes (rep->dirty).  The
 * position *track (NULL: none) follows its particle through the swaps. */
GM_DSMC_CLONES static void settle_level(gm_dsmc_replica *rep, size_t k, size_t p, double s2,
                                        size_t *track)
{
    enum { L = GM_DSMC_LEVELS };
    size_t *start = rep->lv_start + k * (L + 1);
    const double *c = rep->lv_c + k * (L - 1);
    size_t l = 0;
    while (l < L - 1 && p >= start[l + 1])
        l++;
    for (; l < L - 1 && s2 > c[l] * c[l]; l++) {
        size_t lo = start[l + 1], n_up = start[l + 2] - lo, *cur = &rep->lv_cur[k * L + l + 1];
        double lim = c[l] * c[l];
        size_t q = SIZE_MAX, at = *cur < n_up ? *cur : 0; /* blocks may have shrunk */
        for (size_t tries = 0; tries < n_up && tries < GM_DSMC_SEARCH_TRIES; tries++) {
            size_t r = lo + at;
            at = at + 1 == n_up ? 0 : at + 1;
            if (!(speed2(rep, r) > lim)) {
                q = r;
                break;
            }
        }
        *cur = at;
        if (q != SIZE_MAX) {
            swap_tracked(rep, p, q, track);
            p = q;
            continue;
        }
        /* block l + 1 is (nearly) full of its own particles: it grows */
        size_t last = lo - 1, n_here = lo - start[l];
        size_t grow = n_up / 4 > GM_DSMC_SEARCH_TRIES ? n_up / 4 : GM_DSMC_SEARCH_TRIES;
        if (grow > n_here)
            grow = n_here;
        if (last != p)
            swap_tracked(rep, p, last, track);
        p = last;
        start[l + 1] = lo - grow;
        *cur = 0;
        rep->dirty = 1;
    }
}

/* Recomputes every vmax exactly from the particles. */
static void rescan(gm_dsmc_replica *rep)
{
    if (!rep->binned) { /* the vmax come out of the levels' pass */
        for (size_t k = 0; k < rep->n; k++)
            layout_levels(rep, k);
        rep->dirty = 1;
        return;
    }
    for (size_t k = 0; k < rep->n; k++) {
        double m2 = 0;
        const gm_vec3 *v = rep->v + rep->base[k];
        for (size_t a = 0; a < rep->count[k]; a++) {
            const double *x = v[a].c;
            double s2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
            if (s2 > m2)
                m2 = s2;
        }
        rep->vmax[k] = sqrt(m2) * GM_DSMC_VMAX_SLACK;
    }
    rep->dirty = 1;
    layout_bins(rep);
}

/* One sub-class of the species majorant: class c, particles a in [ba, ba +
 * na) of level la with bound Ua, b in [bb, bb + nb) of level lb with bound
 * Ub (bb = ba: the pairs within one block, each once). */
static void add_sub(gm_dsmc_replica *rep, size_t c, size_t ba, size_t na, double Ua, size_t la,
                    size_t bb, size_t nb, double Ub, size_t lb)
{
    enum { L = GM_DSMC_LEVELS };
    const gm_dsmc_class *cl = &rep->cls[c];
    size_t k = cl->k, i = cl->i;
    double fk = rep->vmax[k] * rep->vmax[k], fi = rep->vmax[i] * rep->vmax[i];
    double ck = la < L - 1 ? rep->lv_c[k * (L - 1) + la] : 0.0;
    double ci = lb < L - 1 ? rep->lv_c[i * (L - 1) + lb] : 0.0;
    int same = ba == bb;
    double pairs = same ? 0.5 * (double)na * (double)(na - 1) : (double)na * (double)nb;
    if (!(pairs > 0))
        return;
    rep->aprob[rep->n_sub] = cl->per_pair * pairs * (Ua + Ub); /* the rate, until normalised */
    gm_dsmc_hot *h = &rep->hot[rep->n_sub++];
    h->vsum32 = (Ua + Ub) * 0x1p-32;
    h->base_a = (uint32_t)ba;
    h->n_a = (uint32_t)na;
    h->base_b = (uint32_t)bb;
    h->n_b = (uint32_t)(same ? na - 1 : nb);
    h->adj = same ? 1u : 0u;
    h->cls = (uint32_t)c;
    h->thr_a = la < L - 1 ? fmin(ck * ck, fk) : fk;
    h->thr_b = cl->one_sided ? INFINITY : lb < L - 1 ? fmin(ci * ci, fi) : fi;
}

/* The species majorant's table: every class split by the speed level of
 * each side, and Walker's alias table over the sub-classes (Vose's
 * construction: each cell j holds its own share prob[j] and the rest of
 * one larger sub-class, alias[j]). */
static void rebuild_levels(gm_dsmc_replica *rep)
{
    enum { L = GM_DSMC_LEVELS };
    rep->n_sub = 0;
    for (size_t c = 0; c < rep->n_cls; c++) {
        const gm_dsmc_class *cl = &rep->cls[c];
        size_t k = cl->k, i = cl->i;
        const size_t *sk = rep->lv_start + k * (L + 1), *si = rep->lv_start + i * (L + 1);
        for (size_t la = 0; la < L; la++) {
            double Ua =
                la < L - 1 ? rep->lv_c[k * (L - 1) + la] * GM_DSMC_VMAX_SLACK : rep->vmax[k];
            for (size_t lb = cl->self ? la : 0; lb < L; lb++) {
                double Ub =
                    lb < L - 1 ? rep->lv_c[i * (L - 1) + lb] * GM_DSMC_VMAX_SLACK : rep->vmax[i];
                add_sub(rep, c, sk[la], sk[la + 1] - sk[la], Ua, la, si[lb], si[lb + 1] - si[lb],
                        Ub, lb);
            }
        }
    }
    size_t m = rep->n_sub;
    gm_dsmc_hot *hot = rep->hot;
    double *prob = rep->aprob;
    double sum = 0;
    for (size_t j = 0; j < m; j++)
        sum += prob[j];
    rep->rate = sum;
    if (!(sum > 0))
        return;
    /* Vose: scaled shares q_j = m w_j / sum; small ones (< 1) are topped up
     * by large ones.  The two work lists live in the pad and alias fields. */
    for (size_t j = 0; j < m; j++) {
        prob[j] *= (double)m / sum;
        hot[j].alias = (uint32_t)j;
    }
    size_t small = SIZE_MAX, large = SIZE_MAX; /* linked through pad */
    for (size_t j = m; j-- > 0;) {
        size_t *list = prob[j] < 1.0 ? &small : &large;
        hot[j].pad = (uint32_t)(*list == SIZE_MAX ? UINT32_MAX : *list);
        *list = j;
    }
    while (small != SIZE_MAX && large != SIZE_MAX) {
        size_t s_ = small, l = large;
        small = hot[s_].pad == UINT32_MAX ? SIZE_MAX : hot[s_].pad;
        hot[s_].alias = (uint32_t)l;
        prob[l] -= 1.0 - prob[s_];
        if (prob[l] < 1.0) { /* l moves to the small list */
            large = hot[l].pad == UINT32_MAX ? SIZE_MAX : hot[l].pad;
            hot[l].pad = (uint32_t)(small == SIZE_MAX ? UINT32_MAX : small);
            small = l;
        }
    }
    /* what is left (1 up to rounding) takes its whole cell */
    for (; large != SIZE_MAX; large = hot[large].pad == UINT32_MAX ? SIZE_MAX : hot[large].pad)
        prob[large] = 2.0;
    for (; small != SIZE_MAX; small = hot[small].pad == UINT32_MAX ? SIZE_MAX : hot[small].pad)
        prob[small] = 2.0;
    /* the cell's own share as an integer threshold for sub_of32 */
    for (size_t j = 0; j < m; j++)
        hot[j].cut = !(prob[j] > 0)   ? 0
                     : prob[j] >= 1.0 ? (uint64_t)1 << 32
                                      : (uint64_t)ceil(prob[j] * 0x1p32);
}

/* The sub-class of the species majorant that the uniform x in [0, 1)
 * picks (alias table of m = dm entries; 32-bit conversions, m < 2^31). */
static inline uint32_t sub_of(const gm_dsmc_hot *hot, const double *prob, uint32_t m, double dm,
                              double x)
{
    double y = x * dm;
    uint32_t j = (uint32_t)(int32_t)y;
    j = j < m ? j : m - 1;
    /* without a branch: which of the two is taken is a coin toss */
    uint32_t own = 0u - (uint32_t)(y - (double)(int32_t)j < prob[j]);
    return (j & own) | (hot[j].alias & ~own);
}

/* The same for the 32-bit uniform u 2^-32, in integers: y = u m is exact,
 * its high 32 bits are the cell j and its low 32 bits the fraction within
 * the cell times 2^32, so that "fraction < prob" is "low < ceil(prob
 * 2^32)" (cut): the very decisions of sub_of at x = u 2^-32, without a
 * conversion to or from floating point. */
static inline uint32_t sub_of32(const gm_dsmc_hot *hot, uint32_t m, uint32_t u)
{
    uint64_t y = (uint64_t)u * m;
    uint32_t j = (uint32_t)(y >> 32);
    uint32_t own = 0u - (uint32_t)((uint64_t)(uint32_t)y < hot[j].cut);
    return (j & own) | (hot[j].alias & ~own);
}

/* Rebuilds the majorant table from the bounds. */
static void rebuild(gm_dsmc_replica *rep)
{
    rep->has_next = 0; /* the pending candidate was drawn from the old table */
    if (!rep->binned) {
        rebuild_levels(rep);
        rep->dirty = 0;
        return;
    }
    double sum = 0;
    {
        for (size_t k = 0; k < rep->n; k++) {
            if (!rep->S_dirty[k])
                continue;
            const uint32_t *bc = rep->bcount + k * GM_DSMC_BINS;
            const double *edge = rep->edge + k * GM_DSMC_BINS;
            double S = 0;
            for (unsigned j = 0; j < GM_DSMC_BINS; j++)
                S += (double)bc[j] * edge[j];
            rep->S[k] = S;
            rep->S_dirty[k] = 0;
        }
    }
    for (size_t c = 0; c < rep->n_cls; c++) {
        const gm_dsmc_class *cl = &rep->cls[c];
        rep->vsum[c] = rep->vmax[cl->k] + rep->vmax[cl->i];
        if (cl->self) /* sum over pairs of U_a + U_b */
            sum += cl->per_pair * (double)(cl->n_a - 1) * rep->S[cl->k];
        else
            sum +=
                cl->per_pair * ((double)cl->n_b * rep->S[cl->k] + (double)cl->n_a * rep->S[cl->i]);
        rep->cum[c] = sum;
    }
    rep->rate = sum;
    rep->dirty = 0;
}

int gm_dsmc_replica_init(gm_dsmc_replica *rep, const double *T_tr0, const double *T_rot0,
                         uint64_t seed, uint64_t stream, gm_error *err)
{
    const gm_mixture *mix = rep->mix;
    for (size_t k = 0; k < rep->n; k++) {
        if (!(isfinite(T_tr0[k]) && T_tr0[k] > 0))
            return gm_fail(err, GM_EINVAL, (int)k, "T_tr",
                           "species %zu: the initial T_tr must be finite and > 0", k + 1);
        if (mix->rotates[k] && !(T_rot0 != NULL && isfinite(T_rot0[k]) && T_rot0[k] > 0))
            return gm_fail(err, GM_EINVAL, (int)k, "T_rot",
                           "species %zu: the initial T_rot must be finite and > 0", k + 1);
    }
    gm_rng_seed(&rep->rng, seed, stream);
    /* normal variates come in pairs; the spare one is used next */
    double pair[2];
    int spare = 0;
#define GM_DSMC_NORMAL()                                                                           \
    (spare ? (spare = 0, pair[1]) : (gm_rng_normal_pair(&rep->rng, pair), spare = 1, pair[0]))
    for (size_t k = 0; k < rep->n; k++) {
        gm_vec3 *v = rep->v + rep->base[k];
        gm_state *w = rep->st + rep->base[k];
        size_t N = rep->count[k];
        double m = mix->mass[k], I = rep->inertia[k];
        double sd = sqrt(T_tr0[k] / m), sw = I > 0 ? sqrt(T_rot0[k] / I) : 0.0;
        double mean[3] = {0, 0, 0};
        for (size_t a = 0; a < N; a++) {
            for (int c = 0; c < 3; c++) {
                v[a].c[c] = sd * GM_DSMC_NORMAL();
                mean[c] += v[a].c[c];
            }
            for (int c = 0; c < 3; c++)
                w[a].w[c] = I > 0 ? sw * GM_DSMC_NORMAL() : 0.0;
        }
        double sv = 0, sww = 0;
        for (size_t a = 0; a < N; a++) {
            for (int c = 0; c < 3; c++) {
                v[a].c[c] -= mean[c] / (double)N;
                sv += v[a].c[c] * v[a].c[c];
                sww += w[a].w[c] * w[a].w[c];
            }
        }
        /* exact temperatures: m <v^2>/3 = T_tr0, I <w^2>/3 = T_rot0 */
        double fv = sqrt(3.0 * (double)N * T_tr0[k] / (m * sv));
        double fw = I > 0 ? sqrt(3.0 * (double)N * T_rot0[k] / (I * sww)) : 0.0;
        for (size_t a = 0; a < N; a++) {
            for (int c = 0; c < 3; c++) {
                v[a].c[c] *= fv;
                w[a].w[c] *= fw;
            }
        }
    }
#undef GM_DSMC_NORMAL
    memcpy(rep->v0, rep->v, rep->total * sizeof *rep->v0);
    for (size_t a = 0; a < rep->total; a++) {
        memset(rep->st[a].R, 0, sizeof rep->st[a].R);
        rep->st[a].t = rep->st[a].pad = 0.0;
    }
    rep->time = rep->t0 = 0;
    rep->E = 0;
    rep->target = -1;
    rep->armed = 0;
    rep->has_next = 0;
    rep->collisions = rep->candidates = rep->since_rescan = 0;
    for (size_t k = 0; k < rep->n; k++)
        rep->vmax[k] = 0; /* nothing of an earlier use of rep carries over */
    rescan(rep);
    return GM_OK;
}

/* ---- the candidate clock ---- */

/* Folds at most this much of E into t0, so that E's rounding (1e-16
 * relative an addition) stays negligible beside one waiting time. */
#define GM_DSMC_CLOCK_CAP 200.0

/* The time of the last candidate becomes the clock's origin. */
static inline void clock_fold(gm_dsmc_replica *rep)
{
    if (rep->E > 0)
        rep->time = rep->t0 + rep->E * rep->inv_rate;
    rep->t0 = rep->time;
    rep->E = 0;
    rep->armed = 0;
}

/* The candidate clock of the burst loops: candidates are a Poisson process
 * of rate rep->rate, their waiting times exponentials / rate, drawn by the
 * ziggurat (gm_rng_exponential: no logarithm, one draw) and summed in E;
 * the target t is passed when E >= thr = rate (t - t0), a collision's time
 * is t0 + E / rate. */

/* Raises species k's vmax if a particle of speed sqrt(s2) now moves
 * faster. */
static inline void raise_vmax(gm_dsmc_replica *rep, size_t k, double s2)
{
    if (s2 > rep->vmax[k] * rep->vmax[k]) {
        rep->vmax[k] = sqrt(s2) * GM_DSMC_VMAX_SLACK;
        rep->dirty = 1;
    }
}

/* A uniform integer in [0, n) from the 32 random bits x, without bias
 * (Lemire's multiply-and-reject; the rare rejected x are replaced by
 * fresh bits of rng).  n < 2^32 (particle counts are far below). */
static inline uint32_t below32(gm_rng *rng, uint32_t x, uint32_t n)
{
    uint64_t m = (uint64_t)x * n;
    uint32_t low = (uint32_t)m;
    if (low < n) {
        uint32_t threshold = (0u - n) % n;
        while (low < threshold) {
            m = (uint64_t)(uint32_t)(gm_rng_next(rng) >> 32) * n;
            low = (uint32_t)m;
        }
    }
    return (uint32_t)(m >> 32);
}

/* The class whose share of the cumulative table holds x: a branch-free
 * count for the few classes of most mixtures, else the bisection. */
static inline size_t class_of(const double *cum, size_t n_cls, double x)
{
    if (n_cls > 8) {
        size_t lo = 0, hi = n_cls - 1;
        while (lo < hi) {
            size_t mid = lo + (hi - lo) / 2;
            if (cum[mid] > x)
                hi = mid;
            else
                lo = mid + 1;
        }
        return lo;
    }
    size_t c = 0;
    for (size_t j = 0; j + 1 < n_cls; j++)
        c += x >= cum[j];
    return c;
}

/* A pair of class h drawn uniformly: both particles from the two halves of
 * one 64-bit draw, without a branch on the kind of pair. */
static inline void draw_pair(gm_rng *rng, const gm_dsmc_hot *h, size_t *a, size_t *b)
{
    uint64_t x = gm_rng_next(rng);
    uint32_t ia = below32(rng, (uint32_t)x, h->n_a);
    uint32_t ib = below32(rng, (uint32_t)(x >> 32), h->n_b);
    ib += h->adj & (uint32_t) - (ib >= ia);
    *a = h->base_a + (size_t)ia;
    *b = h->base_b + (size_t)ib;
}

/* The species majorant's inner loop: candidates at a fixed majorant table,
 * with the generator and the clock in registers.  Each candidate's
 * sub-class and pair are drawn GM_DSMC_AHEAD candidates ahead of its use,
 * so that its velocities (and state, used when it collides) arrive from
 * memory meanwhile; the positions drawn stay a uniform pair of the
 * sub-class's blocks whatever collisions happen in between (a swap of
 * levels moves particles, not blocks), and a new table (rebuild) drops the
 * pending candidates, which keeps the draw exact.  Leaves
 * when t is reached (returns 0), the bounds changed (a collision raised a
 * vmax), a rescan is due, or the budget is spent (returns 1); *used counts
 * the loop's turns. */
GM_DSMC_CLONES static int species_burst(gm_dsmc_replica *rep, double t, uint64_t budget,
                                        uint64_t *used)
{
    gm_rng rng = rep->rng;
    const gm_dsmc_class *cls = rep->cls;
    const uint32_t n_sub = (uint32_t)rep->n_sub;
    const double dn_sub = (double)n_sub;
    const gm_dsmc_hot *hot = rep->hot;
    const double rate = rep->rate, inv_rate = rep->inv_rate;
    gm_vec3 *v = rep->v;
    gm_state *st = rep->st;
    const gm_rng_exp_table *zexp = &rep->zexp;
    double E = rep->E, thr = rep->thr, t0 = rep->t0;
    int capped = rep->capped, armed = 1;

    /* the pending candidate (drawn from this table: rebuild drops it) */
    /* the pending candidates, a ring whose slot `at` holds the oldest */
    size_t pc[GM_DSMC_AHEAD], pa[GM_DSMC_AHEAD], pb[GM_DSMC_AHEAD];
    unsigned slot = 0;
    for (unsigned q = 0; q < GM_DSMC_AHEAD; q++) {
        if (rep->has_next) {
            pc[q] = rep->next_c[q];
            pa[q] = rep->next_a[q];
            pb[q] = rep->next_b[q];
        } else {
            pc[q] = sub_of(hot, rep->aprob, n_sub, dn_sub, gm_rng_uniform(&rng));
            draw_pair(&rng, &hot[pc[q]], &pa[q], &pb[q]);
        }
    }

    uint64_t room = rep->rescan_every - rep->since_rescan;
    int status = 1;
    if (budget > room)
        budget = room;
    uint64_t left = budget;
    while (left > 0) {
        left--;
        E += gm_rng_exponential(&rng, zexp);
        if (E >= thr) {
            double at = t0 + E * inv_rate;
            E = 0;
            if (!capped || at >= t) {
                /* memoryless: the wait that overshoots t is dropped */
                t0 = t;
                status = 0;
                armed = 0;
                break;
            }
            t0 = at; /* folded: E stays below the cap */
            double x = rate * (t - t0);
            capped = !(x <= GM_DSMC_CLOCK_CAP);
            thr = capped ? GM_DSMC_CLOCK_CAP : x;
        }
        size_t cc = pc[slot], a = pa[slot], b = pb[slot];
        double bound = hot[cc].vsum32;
        uint64_t xs;
        /* a new candidate in its place, requested from memory now */
        {
            xs = gm_rng_next(&rng); /* new sub-class (high half), acceptance (low) */
            size_t na, nb, nc = sub_of32(hot, n_sub, (uint32_t)(xs >> 32));
            draw_pair(&rng, &hot[nc], &na, &nb);
            /* a velocity (24 bytes) straddles two cache lines at one
             * position in four: both lines */
            __builtin_prefetch(v[na].c);
            __builtin_prefetch(v[na].c + 2);
            __builtin_prefetch(v[nb].c);
            __builtin_prefetch(v[nb].c + 2);
            __builtin_prefetch(&st[na]);
            __builtin_prefetch(&st[nb]);
            pc[slot] = nc;
            pa[slot] = na;
            pb[slot] = nb;
            slot = (slot + 1) % GM_DSMC_AHEAD; /* a mask for a power of 2 */
        }

        const double *va = v[a].c, *vb = v[b].c;
        /* x and y in the two lanes of a vector (the same sums in the same
         * order as three scalars) */
        gm_v2d uxy = load2(va) - load2(vb), uxy2 = uxy * uxy;
        double u[3] = {uxy[0], uxy[1], va[2] - vb[2]};
        double u2 = uxy2[0] + uxy2[1] + u[2] * u[2];
        bound *= (double)(uint32_t)xs; /* (U_a + U_b) times a 32-bit uniform */
        if (!(bound * bound < u2))
            continue; /* rejected: a pseudo-event of the majorant */

        rep->collisions++;
        const gm_dsmc_class *cl = &cls[hot[cc].cls];
        double now = t0 + E * inv_rate;
        gm_state *sa = &st[a], *sb = &st[b];
        double dt = now - sa->t;
        for (int c = 0; c < 3; c++)
            sa->R[c] += v[a].c[c] * dt;
        sa->t = now;
        double e[3];
        sample_contact(&rng, u, e);
        if (cl->one_sided) {
            collide(&cl->pair, e, v[a].c, sa->w, v[b].c, sb->w, 0);
        } else {
            dt = now - sb->t;
            for (int c = 0; c < 3; c++)
                sb->R[c] += v[b].c[c] * dt;
            sb->t = now;
            collide(&cl->pair, e, v[a].c, sa->w, v[b].c, sb->w, 1);
        }
        /* the new speeds, once for the vmax and the levels (a swap moves a
         * particle with its speed); nothing to do (most collisions) when
         * both are within their blocks' thresholds */
        double s2a = speed2(rep, a), s2b = speed2(rep, b);
        int up_a = s2a > hot[cc].thr_a, up_b = s2b > hot[cc].thr_b;
        if (__builtin_expect(up_a | up_b, 0)) {
            /* the levels: a particle too fast for its block changes places
             * (b may be one of those a changes places with: b follows) */
            size_t at_b = b;
            if (up_a) {
                raise_vmax(rep, cl->k, s2a);
                settle_level(rep, cl->k, a, s2a, &at_b);
            }
            if (up_b) { /* never for a tracer pair's host (thr_b infinite) */
                raise_vmax(rep, cl->i, s2b);
                settle_level(rep, cl->i, at_b, s2b, NULL);
            }
            if (rep->dirty) {
                /* the clock folds at this collision's time */
                t0 = now;
                E = 0;
                armed = 0;
                break;
            }
        }
    }
    rep->rng = rng;
    rep->time = E > 0 ? t0 + E * inv_rate : t0;
    rep->t0 = t0;
    rep->E = E;
    rep->thr = thr;
    rep->capped = capped;
    rep->armed = armed;
    rep->has_next = 1;
    for (unsigned q = 0; q < GM_DSMC_AHEAD; q++) { /* oldest first */
        unsigned j = (slot + q) % GM_DSMC_AHEAD;
        rep->next_c[q] = pc[j];
        rep->next_a[q] = pa[j];
        rep->next_b[q] = pb[j];
    }
    uint64_t turns = budget - left, cand = turns - (status == 0);
    rep->candidates += cand;
    rep->since_rescan += cand;
    *used += turns;
    return status;
}

/* The upkeep between two bursts of either majorant: a due rescan, a table
 * rebuilt at the new rate, the clock armed towards t.  Bounds change only
 * here, so that a candidate's class and its acceptance use the same
 * majorant.  Returns 0 when nothing moves relative to anything (free
 * flight to t), 1 when a burst may run. */
static int between_bursts(gm_dsmc_replica *rep, double t)
{
    if (rep->since_rescan >= rep->rescan_every) {
        clock_fold(rep);
        rep->since_rescan = 0;
        rescan(rep);
    }
    if (rep->dirty) {
        clock_fold(rep); /* the candidates so far at the old rate */
        rebuild(rep);
        rep->inv_rate = 1.0 / rep->rate;
    }
    if (!(rep->rate > 0)) {
        rep->time = rep->t0 = t; /* nothing moves relative to anything: free flight */
        rep->E = 0;
        return 0;
    }
    if (!rep->armed) {
        double x = rep->rate * (t - rep->t0);
        rep->capped = !(x <= GM_DSMC_CLOCK_CAP);
        rep->thr = rep->capped ? GM_DSMC_CLOCK_CAP : x;
        rep->armed = 1;
    }
    return 1;
}

/* The species majorant: pairs uniform within a class, bound vmax_k + vmax_i. */
static int advance_species(gm_dsmc_replica *rep, double t, uint64_t max_candidates)
{
    uint64_t done = 0;
    while (done < max_candidates) {
        if (!between_bursts(rep, t))
            return 0;
        if (species_burst(rep, t, max_candidates - done, &done) == 0)
            return 0;
    }
    return 1;
}

/* The binned majorant's inner loop, with the generator and the clock in
 * registers.  A collision that moves a particle to another bin (or raises
 * a top bound) changes the class rates: the clock then restarts at the
 * collision's time with the new total rate (memoryless, no logarithm), so
 * the loop goes on without leaving.  Leaves when t is reached (returns 0),
 * a relayout is due, the rate vanished, or the budget is spent (returns 1). */
static int binned_burst(gm_dsmc_replica *rep, double t, uint64_t budget, uint64_t *used)
{
    gm_rng rng = rep->rng;
    const gm_dsmc_class *cls = rep->cls;
    const size_t n_cls = rep->n_cls;
    const double *S = rep->S;
    double rate = rep->rate, inv_rate = rep->inv_rate;
    gm_vec3 *v = rep->v;
    gm_state *st = rep->st;
    const gm_rng_exp_table *zexp = &rep->zexp;
    double E = rep->E, thr = rep->thr, t0 = rep->t0;
    int capped = rep->capped, armed = 1;

    uint64_t room = rep->rescan_every - rep->since_rescan;
    uint64_t turns = 0, cand = 0;
    int status = 1;
    if (budget > room)
        budget = room;
    while (turns < budget) {
        turns++;
        E += gm_rng_exponential(&rng, zexp);
        if (E >= thr) {
            double at = t0 + E * inv_rate;
            E = 0;
            if (!capped || at >= t) {
                /* memoryless: the wait that overshoots t is dropped */
                t0 = t;
                status = 0;
                armed = 0;
                break;
            }
            t0 = at; /* folded: E stays below the cap */
            double x = rate * (t - t0);
            capped = !(x <= GM_DSMC_CLOCK_CAP);
            thr = capped ? GM_DSMC_CLOCK_CAP : x;
        }
        cand++;
        const gm_dsmc_class *cl =
            &cls[n_cls == 1 ? 0 : class_of(rep->cum, n_cls, gm_rng_uniform(&rng) * rate)];
        size_t a, b;
        if (cl->self) {
            a = pick_weighted(rep, cl->k, &rng);
            b = cl->base_a + (size_t)gm_rng_below(&rng, cl->n_a - 1);
            b += b >= a;
        } else {
            double wa = (double)cl->n_b * S[cl->k], wb = (double)cl->n_a * S[cl->i];
            if (gm_rng_uniform(&rng) * (wa + wb) < wa) {
                a = pick_weighted(rep, cl->k, &rng);
                b = cl->base_b + (size_t)gm_rng_below(&rng, cl->n_b);
            } else {
                a = cl->base_a + (size_t)gm_rng_below(&rng, cl->n_a);
                b = pick_weighted(rep, cl->i, &rng);
            }
        }
        const double *va = v[a].c, *vb = v[b].c;
        double u[3] = {va[0] - vb[0], va[1] - vb[1], va[2] - vb[2]};
        double u2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        /* the bounds from the speeds just read (the bin a particle is filed
         * in is always the bin of its speed): no load of bin[] */
        double U = rep->edge[cl->k * GM_DSMC_BINS + speed_bin(rep, cl->k, speed2(rep, a))] +
                   rep->edge[cl->i * GM_DSMC_BINS + speed_bin(rep, cl->i, speed2(rep, b))];
        double bound = U * gm_rng_uniform(&rng);
        if (!(bound * bound < u2))
            continue; /* rejected: a pseudo-event of the majorant */

        rep->collisions++;
        double now = t0 + E * inv_rate;
        gm_state *sa = &st[a], *sb = &st[b];
        double dt = now - sa->t;
        for (int c = 0; c < 3; c++)
            sa->R[c] += v[a].c[c] * dt;
        sa->t = now;
        double e[3];
        sample_contact(&rng, u, e);
        if (cl->one_sided) {
            collide(&cl->pair, e, v[a].c, sa->w, v[b].c, sb->w, 0);
        } else {
            dt = now - sb->t;
            for (int c = 0; c < 3; c++)
                sb->R[c] += v[b].c[c] * dt;
            sb->t = now;
            collide(&cl->pair, e, v[a].c, sa->w, v[b].c, sb->w, 1);
            rebin(rep, cl->i, b);
        }
        rebin(rep, cl->k, a);
        if (rep->dirty) {
            /* new rates from now on: the clock restarts at this collision */
            t0 = now;
            E = 0;
            rebuild(rep);
            rate = rep->rate;
            if (!(rate > 0)) {
                armed = 0;
                break;
            }
            inv_rate = 1.0 / rate;
            double x = rate * (t - t0);
            capped = !(x <= GM_DSMC_CLOCK_CAP);
            thr = capped ? GM_DSMC_CLOCK_CAP : x;
        }
    }
    rep->rng = rng;
    rep->time = E > 0 ? t0 + E * inv_rate : t0;
    rep->t0 = t0;
    rep->E = E;
    rep->thr = thr;
    rep->capped = capped;
    rep->armed = armed;
    rep->inv_rate = inv_rate;
    rep->candidates += cand;
    rep->since_rescan += cand;
    *used += turns;
    return status;
}

/* The binned majorant: a candidate pair of a class is drawn with
 * probability proportional to U_a + U_b (one side by its bound, the other
 * uniformly, the side chosen by its share N_i S_k : N_k S_i; a self pair
 * takes the other particle uniformly among the N-1) and accepted with
 * probability |v_a - v_b| / (U_a + U_b), which is <= 1 as |v_a - v_b| <=
 * |v_a| + |v_b|.  The candidate rate of a class is per_pair x the sum of
 * U_a + U_b over its pairs, so accepted pairs collide at exactly
 * per_pair |v_a - v_b|, as with the species majorant, with 3-4 times fewer
 * candidates. */
static int advance_binned(gm_dsmc_replica *rep, double t, uint64_t max_candidates)
{
    uint64_t done = 0;
    while (done < max_candidates) {
        if (!between_bursts(rep, t))
            return 0;
        if (binned_burst(rep, t, max_candidates - done, &done) == 0)
            return 0;
    }
    return 1;
}

int gm_dsmc_replica_advance(gm_dsmc_replica *rep, double t, uint64_t max_candidates)
{
    if (t != rep->target) {
        clock_fold(rep);
        rep->target = t;
    }
    return rep->binned ? advance_binned(rep, t, max_candidates)
                       : advance_species(rep, t, max_candidates);
}

double gm_dsmc_replica_time(const gm_dsmc_replica *rep) { return rep->time; }

uint64_t gm_dsmc_replica_collisions(const gm_dsmc_replica *rep) { return rep->collisions; }

uint64_t gm_dsmc_replica_candidates(const gm_dsmc_replica *rep) { return rep->candidates; }

/* The observables' one pass over the particles; moments (NULL: not
 * wanted) gets the cumulants of dsmc_moments.h.  Inlined into both callers,
 * so that the test of moments leaves the loop.  Particles a .. a + 3 in
 * the four lanes of a vector (each lane sums every fourth particle, the
 * lanes are added at the end, then the last particles one by one: a fixed
 * order, whatever the threads, ranks or copy of the loops), which divides
 * the arithmetic instructions of the pass by four in the AVX2 copy (by two
 * on the baseline); at 40 observations it costs a tenth of a simulation's
 * instructions (binary, 60 000 particles: 80 a collision with two lanes,
 * 58 with four). */
static inline __attribute__((always_inline)) void observe(const gm_dsmc_replica *rep, double *T_tr,
                                                          double *T_rot, double *msd, double *vacf,
                                                          double *moments)
{
    const gm_mixture *mix = rep->mix;
    const gm_vec3 *vel = rep->v, *vel0 = rep->v0;
    const gm_state *st = rep->st;
    double now = rep->time;
    const gm_v4d now4 = {now, now, now, now}, half = {0.5, 0.5, 0.5, 0.5},
                 three_halves = {1.5, 1.5, 1.5, 1.5};
    for (size_t k = 0; k < rep->n; k++) {
        size_t b0 = rep->base[k], N = rep->count[k], a = b0;
        gm_v4d sv = {0, 0, 0, 0}, sw = sv, sr = sv, sc = sv;
        gm_v4d v4 = sv, w4 = sv, vw = sv, p2 = sv;
        for (; a + 3 < b0 + N; a += 4) {
            const double *v_0 = vel[a].c, *v_1 = vel[a + 1].c, *v_2 = vel[a + 2].c,
                         *v_3 = vel[a + 3].c;
            const double *u_0 = vel0[a].c, *u_1 = vel0[a + 1].c, *u_2 = vel0[a + 2].c,
                         *u_3 = vel0[a + 3].c;
            const gm_state *t_0 = &st[a], *t_1 = &st[a + 1], *t_2 = &st[a + 2], *t_3 = &st[a + 3];
#define GM_LANES4(x0, x1, x2, x3, c) ((gm_v4d){(x0)[c], (x1)[c], (x2)[c], (x3)[c]})
            gm_v4d dt = now4 - (gm_v4d){t_0->t, t_1->t, t_2->t, t_3->t};
            gm_v4d vx = GM_LANES4(v_0, v_1, v_2, v_3, 0), vy = GM_LANES4(v_0, v_1, v_2, v_3, 1),
                   vz = GM_LANES4(v_0, v_1, v_2, v_3, 2);
            gm_v4d wx = GM_LANES4(t_0->w, t_1->w, t_2->w, t_3->w, 0),
                   wy = GM_LANES4(t_0->w, t_1->w, t_2->w, t_3->w, 1),
                   wz = GM_LANES4(t_0->w, t_1->w, t_2->w, t_3->w, 2);
            gm_v4d rx = GM_LANES4(t_0->R, t_1->R, t_2->R, t_3->R, 0) + vx * dt,
                   ry = GM_LANES4(t_0->R, t_1->R, t_2->R, t_3->R, 1) + vy * dt,
                   rz = GM_LANES4(t_0->R, t_1->R, t_2->R, t_3->R, 2) + vz * dt;
            gm_v4d c2 = vx * vx + vy * vy + vz * vz, s2 = wx * wx + wy * wy + wz * wz;
            sv += c2;
            sw += s2;
            sr += rx * rx + ry * ry + rz * rz;
            sc += vx * GM_LANES4(u_0, u_1, u_2, u_3, 0) + vy * GM_LANES4(u_0, u_1, u_2, u_3, 1) +
                  vz * GM_LANES4(u_0, u_1, u_2, u_3, 2);
#undef GM_LANES4
            if (moments) {
                gm_v4d d = vx * wx + vy * wy + vz * wz;
                v4 += c2 * c2;
                w4 += s2 * s2;
                vw += c2 * s2;
                p2 += three_halves * d * d - half * c2 * s2;
            }
        }
        /* the lanes in a fixed order, then the last particles one by one */
#define GM_HSUM4(x) (((x)[0] + (x)[1]) + ((x)[2] + (x)[3]))
        gm_dsmc_moment_sums ms = {GM_HSUM4(sv), GM_HSUM4(v4), GM_HSUM4(sw),
                                  GM_HSUM4(w4), GM_HSUM4(vw), GM_HSUM4(p2)};
        double sr1 = GM_HSUM4(sr), sc1 = GM_HSUM4(sc);
#undef GM_HSUM4
        for (; a < b0 + N; a++) {
            const double *v = vel[a].c, *v0 = vel0[a].c;
            const gm_state *s = &st[a];
            double dt = now - s->t, r[3];
            for (int c = 0; c < 3; c++)
                r[c] = s->R[c] + v[c] * dt;
            gm_dsmc_moments_add(&ms, v, s->w);
            sr1 += r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
            sc1 += v[0] * v0[0] + v[1] * v0[1] + v[2] * v0[2];
        }
        if (moments)
            gm_dsmc_moments_finish(&ms, N, rep->n, k, moments);
        if (T_tr)
            T_tr[k] = mix->mass[k] * ms.v2 / (3.0 * (double)N);
        if (T_rot)
            T_rot[k] = rep->inertia[k] > 0 ? rep->inertia[k] * ms.w2 / (3.0 * (double)N) : NAN;
        if (msd)
            msd[k] = sr1 / (double)N;
        if (vacf)
            vacf[k] = sc1 / (double)N;
    }
}

void gm_dsmc_replica_observe(const gm_dsmc_replica *rep, double *T_tr, double *T_rot, double *msd,
                             double *vacf)
{
    observe(rep, T_tr, T_rot, msd, vacf, NULL);
}

/* The largest speed in positions [p, p + n). */
static double block_vmax(const gm_dsmc_replica *rep, size_t p, size_t n)
{
    double m2 = 0;
    for (size_t a = p; a < p + n; a++)
        m2 = fmax(m2, speed2(rep, a));
    return sqrt(m2);
}

size_t gm_dsmc_replica_check(const gm_dsmc_replica *rep)
{
    enum { L = GM_DSMC_LEVELS };
    size_t bad = 0;
    for (size_t k = 0; k < rep->n; k++) {
        size_t b0 = rep->base[k], N = rep->count[k];
        const size_t *start = rep->lv_start + k * (L + 1);
        const double *c = rep->lv_c + k * (L - 1);
        if (!rep->binned) /* the blocks tile the species' positions in order */
            for (size_t l = 0; l < L; l++)
                bad += start[l] > start[l + 1] || (l == 0 && start[0] != b0) ||
                       (l == L - 1 && start[L] != b0 + N);
        for (size_t a = b0; a < b0 + N; a++) {
            /* the tests the loop itself makes */
            double s2 = speed2(rep, a);
            bad += s2 > rep->vmax[k] * rep->vmax[k];
            if (rep->binned) {
                bad += sqrt(s2) > rep->edge[k * GM_DSMC_BINS + rep->bin[a]];
                continue;
            }
            for (size_t l = 0; l < L - 1; l++)
                if (a >= start[l] && a < start[l + 1])
                    bad += s2 > c[l] * c[l];
        }
    }
    if (rep->binned || rep->dirty)
        return bad; /* the table is rebuilt before the next candidate */
    for (size_t j = 0; j < rep->n_sub; j++) {
        const gm_dsmc_hot *h = &rep->hot[j];
        double ma = block_vmax(rep, h->base_a, h->n_a);
        double mb = block_vmax(rep, h->base_b, h->n_b + h->adj);
        bad += ma + mb > h->vsum32 * 0x1p32;
    }
    return bad;
}

void gm_dsmc_replica_particles(const gm_dsmc_replica *rep, size_t k, size_t *first, size_t *count)
{
    *first = rep->base[k];
    *count = rep->count[k];
}

_Static_assert(GM_DSMC_N_MOMENTS == 4, "gm_dsmc_result.moment has 4 rows");

size_t gm_dsmc_replica_n_species(const gm_dsmc_replica *rep) { return rep->n; }

const double *gm_dsmc_replica_velocity(const gm_dsmc_replica *rep, size_t a) { return rep->v[a].c; }

const double *gm_dsmc_replica_spin(const gm_dsmc_replica *rep, size_t a) { return rep->st[a].w; }

void gm_dsmc_replica_totals(const gm_dsmc_replica *rep, double momentum[3], double *energy)
{
    const gm_mixture *mix = rep->mix;
    double P[3] = {0, 0, 0}, E = 0;
    for (size_t k = 0; k < rep->n; k++) {
        if (rep->tracer[k])
            continue;
        double m = mix->mass[k], I = rep->inertia[k];
        for (size_t a = rep->base[k]; a < rep->base[k] + rep->count[k]; a++) {
            for (int c = 0; c < 3; c++) {
                double v = rep->v[a].c[c], w = rep->st[a].w[c];
                P[c] += m * v;
                E += 0.5 * (m * v * v + I * w * w);
            }
        }
    }
    if (momentum)
        memcpy(momentum, P, sizeof P);
    if (energy)
        *energy = E;
}

/* ---- the work estimate ------------------------------------------------- */

double gm_dsmc_estimate_collisions(const gm_mixture *mix, const size_t *counts, const double *T_tr0,
                                   const double *T_rot0, double t_max)
{
    size_t n = mix->n;
    double *xi = calloc(3 * n, sizeof *xi);
    if (xi == NULL)
        return INFINITY;
    double *T_rot = xi + 2 * n;
    for (size_t k = 0; k < n; k++)
        T_rot[k] = mix->rotates[k] && T_rot0 != NULL ? T_rot0[k] : 0.0;
    gm_cooling_rates(mix, T_tr0, T_rot, xi, xi + n, NULL, NULL);
    /* the rate at which the hosts' total energy falls */
    double num = 0, den = 0, rate = 0;
    for (size_t k = 0; k < n; k++) {
        double w = mix->density[k];
        num += w * (xi[k] * T_tr0[k] + (mix->rotates[k] ? xi[n + k] * T_rot[k] : 0.0));
        den += w * (T_tr0[k] + T_rot[k]);
        double per = 0;
        for (size_t i = 0; i < n; i++)
            per += 1.5 * gm_collision_frequency(mix, k, i, T_tr0);
        /* host pairs are counted from both sides */
        rate += (double)counts[k] * per * (mix->density[k] > 0 ? 0.5 : 1.0);
    }
    free(xi);
    double cooling = den > 0 ? num / den : 0;
    /* Haff: sqrt(T(t)/T(0)) = 1/(1 + t/tau0), tau0 = 2/xi */
    double t_eff = cooling > 0 ? 2.0 / cooling * log1p(0.5 * cooling * t_max) : t_max;
    return rate * t_eff;
}

/* ---- the driver -------------------------------------------------------- */

typedef struct gm_time_slot {
    double t;
    size_t j;
} gm_time_slot;

static int time_slot_cmp(const void *x, const void *y)
{
    const gm_time_slot *a = x, *b = y;
    if (a->t != b->t)
        return a->t < b->t ? -1 : 1;
    return a->j < b->j ? -1 : (a->j > b->j);
}

/* What the worker threads share.  Each replica writes only its own slice
 * of store, collisions and candidates; the counters are atomics. */
typedef struct gm_run {
    const gm_dsmc_params *p;
    const size_t *counts;
    const gm_time_slot *slots;
    size_t first, end; /* the replicas of this part */
    double *store;     /* [r - first][GM_DSMC_OBS][n][n_times] */
    uint64_t *collisions, *candidates;
    atomic_size_t next_replica;
    atomic_size_t replicas_done;
    atomic_uint_fast64_t collisions_done;
    atomic_int stop;
    pthread_mutex_t lock;
    pthread_cond_t finished;
    size_t workers_done;
    int status;   /* first failure */
    gm_error err; /* its message */
} gm_run;

static void run_fail(gm_run *run, const gm_error *err)
{
    pthread_mutex_lock(&run->lock);
    if (run->status == GM_OK) {
        run->status = err->status;
        run->err = *err;
    }
    pthread_mutex_unlock(&run->lock);
    atomic_store(&run->stop, 1);
}

/* Whether species k sets the temperature scale the warm-up restores: the
 * first species alone when it is a host, because its T_tr is what sets the
 * scale of an HCS request; every host when the first species is a tracer (a
 * few test particles are too noisy a thermometer). */
static int sets_scale(const gm_dsmc_replica *rep, size_t k)
{
    int first = !rep->tracer[0] && rep->count[0] > 0;
    return !rep->tracer[k] && (!first || k == 0);
}

/* The summed translational temperature (m v^2 / 3 over the particles) of
 * the species that set the scale. */
static double scale_temperature_sum(const gm_dsmc_replica *rep)
{
    const gm_mixture *mix = rep->mix;
    double have = 0;
    for (size_t k = 0; k < rep->n; k++) {
        if (!sets_scale(rep, k))
            continue;
        for (size_t a = rep->base[k]; a < rep->base[k] + rep->count[k]; a++)
            for (int c = 0; c < 3; c++)
                have += mix->mass[k] * rep->v[a].c[c] * rep->v[a].c[c] / 3.0;
    }
    return have;
}

/* Removes the hosts' mean velocity (momentum is conserved, so all it holds
 * is the round-off of the start, which a gas cooled far below it would
 * carry as a drift), scales every velocity and spin by f and restarts time,
 * displacements, v(0) and the collision clock there (the state of a fresh
 * replica). */
static void rescale_restart(gm_dsmc_replica *rep, double f)
{
    const gm_mixture *mix = rep->mix;
    double P[3] = {0, 0, 0}, M = 0;
    for (size_t k = 0; k < rep->n; k++) {
        if (rep->tracer[k])
            continue;
        for (size_t a = rep->base[k]; a < rep->base[k] + rep->count[k]; a++)
            for (int c = 0; c < 3; c++)
                P[c] += mix->mass[k] * rep->v[a].c[c];
        M += mix->mass[k] * (double)rep->count[k];
    }
    for (size_t k = 0; k < rep->n; k++) {
        if (rep->tracer[k] || !(M > 0))
            continue;
        for (size_t a = rep->base[k]; a < rep->base[k] + rep->count[k]; a++)
            for (int c = 0; c < 3; c++)
                rep->v[a].c[c] -= P[c] / M;
    }
    for (size_t a = 0; a < rep->total; a++) {
        for (int c = 0; c < 3; c++) {
            rep->v[a].c[c] *= f;
            rep->st[a].w[c] *= f;
        }
        memset(rep->st[a].R, 0, sizeof rep->st[a].R);
        rep->st[a].t = 0.0;
    }
    memcpy(rep->v0, rep->v, rep->total * sizeof *rep->v0);
    rep->time = rep->t0 = 0;
    rep->E = 0;
    rep->target = -1;
    rep->armed = 0;
    rep->has_next = 0;
    rep->since_rescan = 0;
    for (size_t k = 0; k < rep->n; k++)
        rep->vmax[k] = 0; /* the bounds of the unscaled gas do not carry over */
    rescan(rep);
}

/* The warm-up of gm_dsmc_params.warmup: collisions without observation,
 * then one common scaling of every velocity and spin back to the requested
 * temperature scale, and the clocks restarted (outside the hot loop).  A
 * gas that cools for long falls below the round-off of its (zero)
 * momentum and then out of the double range: it is brought back to the
 * requested scale whenever it has cooled 1e4-fold. */
static int warm_up(gm_run *run, gm_dsmc_replica *rep, size_t r, gm_error *err)
{
    const gm_dsmc_params *p = run->p;
    double hosts = 0, want = 0;
    for (size_t k = 0; k < rep->n; k++) {
        if (!rep->tracer[k])
            hosts += (double)rep->count[k];
        if (sets_scale(rep, k))
            want += (double)rep->count[k] * p->T_tr0[k];
    }
    double target = 0.5 * p->warmup * hosts;
    while ((double)gm_dsmc_replica_collisions(rep) < target) {
        /* a time never reached: the candidate budget ends each call */
        gm_dsmc_replica_advance(rep, 1e300, GM_DSMC_CHUNK);
        if (atomic_load(&run->stop))
            return gm_fail(err, GM_EBUDGET, -1, "", "the simulation was stopped");
        if (p->deadline > 0 && gm_clock_seconds() > p->deadline)
            return gm_fail(err, GM_EBUDGET, -1, "",
                           "the simulation passed its compute deadline during the warm-up of "
                           "replica %zu; ask for a shorter warm-up or fewer particles",
                           r);
        double have = scale_temperature_sum(rep);
        if (have < 1e-4 * want && have > 0)
            rescale_restart(rep, sqrt(want / have));
    }
    double have = scale_temperature_sum(rep);
    if (!(have > 0 && isfinite(have)))
        return gm_fail(
            err, GM_ENUMERIC, -1, "",
            "replica %zu: the kinetic energy that sets the scale is %.3g after the warm-up", r,
            have);
    rescale_restart(rep, sqrt(want / have));
    return GM_OK;
}

/* Runs replica r to the last time, storing its observables. */
GM_DSMC_CLONES static int run_replica(gm_run *run, gm_dsmc_replica *rep, size_t r, gm_error *err)
{
    const gm_dsmc_params *p = run->p;
    size_t n = p->mix->n, nt = p->n_times;
    int status = gm_dsmc_replica_init(rep, p->T_tr0, p->T_rot0, p->seed, r, err);
    if (status == GM_OK && p->warmup > 0)
        status = warm_up(run, rep, r, err);
    if (status != GM_OK)
        return status;
    size_t at = r - run->first;
    double *out = run->store + at * GM_DSMC_OBS * n * nt;
    double *obs = malloc(GM_DSMC_OBS * n * sizeof *obs);
    if (obs == NULL)
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the observables");
    uint64_t reported = 0;
    for (size_t s = 0; s < nt; s++) {
        while (gm_dsmc_replica_advance(rep, run->slots[s].t, GM_DSMC_CHUNK) != 0) {
            uint64_t c = gm_dsmc_replica_collisions(rep);
            atomic_fetch_add(&run->collisions_done, c - reported);
            reported = c;
            if (atomic_load(&run->stop)) {
                free(obs);
                return gm_fail(err, GM_EBUDGET, -1, "", "the simulation was stopped");
            }
            if (p->deadline > 0 && gm_clock_seconds() > p->deadline) {
                free(obs);
                return gm_fail(err, GM_EBUDGET, -1, "",
                               "the simulation passed its compute deadline at t = %.4g of "
                               "%.4g in replica %zu; ask for fewer particles, replicas or a "
                               "shorter time span",
                               gm_dsmc_replica_time(rep), run->slots[nt - 1].t, r);
            }
        }
        observe(rep, obs, obs + n, obs + 2 * n, obs + 3 * n, obs + 4 * n);
        size_t j = run->slots[s].j;
        for (size_t q = 0; q < GM_DSMC_OBS; q++)
            for (size_t k = 0; k < n; k++)
                out[(q * n + k) * nt + j] = obs[q * n + k];
    }
    free(obs);
    uint64_t c = gm_dsmc_replica_collisions(rep);
    atomic_fetch_add(&run->collisions_done, c - reported);
    run->collisions[at] = c;
    run->candidates[at] = gm_dsmc_replica_candidates(rep);
    return GM_OK;
}

GM_DSMC_CLONES static void *run_worker(void *arg)
{
    gm_run *run = arg;
    gm_error err;
    gm_error_clear(&err);
    gm_dsmc_replica *rep = gm_dsmc_replica_alloc_with(run->p->mix, run->counts, run->p->majorant);
    if (rep == NULL) {
        gm_fail(&err, GM_ENOMEM, -1, "", "out of memory for %zu simulated particles",
                run->p->particles);
        run_fail(run, &err);
    }
    while (rep != NULL && !atomic_load(&run->stop)) {
        size_t r = atomic_fetch_add(&run->next_replica, 1);
        if (r >= run->end)
            break;
        if (run_replica(run, rep, r, &err) != GM_OK) {
            run_fail(run, &err);
            break;
        }
        atomic_fetch_add(&run->replicas_done, 1);
    }
    gm_dsmc_replica_free(rep);
    pthread_mutex_lock(&run->lock);
    run->workers_done++;
    pthread_cond_signal(&run->finished);
    pthread_mutex_unlock(&run->lock);
    return NULL;
}

void gm_dsmc_result_free(gm_dsmc_result *res)
{
    if (res == NULL)
        return;
    free(res->block);
    memset(res, 0, sizeof *res);
}

static int check_params(const gm_dsmc_params *p, gm_error *err)
{
    if (p->mix == NULL || !p->mix->prepared)
        return gm_fail(err, GM_EINVAL, -1, "", "the mixture is not prepared");
    if (p->particles < GM_DSMC_MIN_PARTICLES || p->particles > GM_DSMC_MAX_PARTICLES)
        return gm_fail(err, GM_EINVAL, -1, "particles", "particles must lie in [%d, %d]",
                       GM_DSMC_MIN_PARTICLES, GM_DSMC_MAX_PARTICLES);
    if (p->replicas < 1 || p->replicas > GM_DSMC_MAX_REPLICAS)
        return gm_fail(err, GM_EINVAL, -1, "replicas", "replicas must lie in [1, %d]",
                       GM_DSMC_MAX_REPLICAS);
    if (p->n_times == 0 || p->times == NULL || p->T_tr0 == NULL)
        return gm_fail(err, GM_EINVAL, -1, "times", "the simulation needs times");
    for (size_t j = 0; j < p->n_times; j++)
        if (!(isfinite(p->times[j]) && p->times[j] >= 0))
            return gm_fail(err, GM_EINVAL, -1, "times", "time %zu must be finite and >= 0", j);
    if (!(p->warmup >= 0 && p->warmup <= GM_DSMC_MAX_WARMUP))
        return gm_fail(err, GM_EINVAL, -1, "warmup", "warmup must lie in [0, %d]",
                       GM_DSMC_MAX_WARMUP);
    /* every observable of every replica is kept until the reduction */
    double stored =
        (double)GM_DSMC_OBS * (double)p->replicas * (double)p->mix->n * (double)p->n_times;
    if (stored > GM_DSMC_MAX_STORED)
        return gm_fail(err, GM_EINVAL, -1, "replicas",
                       "replicas x species x times = %.0f is more than the %d the simulation "
                       "keeps (%d observables each); ask for fewer replicas or times",
                       stored / GM_DSMC_OBS, GM_DSMC_MAX_STORED / GM_DSMC_OBS, GM_DSMC_OBS);
    return GM_OK;
}

/* Allocates res for n species and nt times in one block. */
static int alloc_result(gm_dsmc_result *res, size_t n, size_t nt, gm_error *err)
{
    memset(res, 0, sizeof *res);
    size_t per = n * nt;
    res->block = malloc((8 + 2 * GM_DSMC_N_MOMENTS) * per * sizeof(double) + n * sizeof(size_t));
    if (res->block == NULL)
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the results");
    double *d = res->block;
    double **series[8] = {&res->T_tr, &res->T_tr_err, &res->T_rot, &res->T_rot_err,
                          &res->msd,  &res->msd_err,  &res->vacf,  &res->vacf_err};
    for (int q = 0; q < 8; q++)
        *series[q] = d + (size_t)q * per;
    for (int q = 0; q < GM_DSMC_N_MOMENTS; q++) {
        res->moment[q] = d + (size_t)(8 + 2 * q) * per;
        res->moment_err[q] = d + (size_t)(9 + 2 * q) * per;
    }
    res->counts = (size_t *)(void *)(d + (8 + 2 * GM_DSMC_N_MOMENTS) * per);
    res->n_species = n;
    res->n_times = nt;
    return GM_OK;
}

/* Means and standard errors over the replicas, in replica order. */
static void reduce(const gm_dsmc_params *p, const double *store, gm_dsmc_result *res)
{
    const gm_mixture *mix = p->mix;
    size_t n = mix->n, nt = p->n_times, R = p->replicas;
    double *mean[GM_DSMC_OBS] = {res->T_tr, res->T_rot, res->msd, res->vacf};
    double *sem[GM_DSMC_OBS] = {res->T_tr_err, res->T_rot_err, res->msd_err, res->vacf_err};
    for (size_t q = 0; q < GM_DSMC_N_MOMENTS; q++) {
        mean[4 + q] = res->moment[q];
        sem[4 + q] = res->moment_err[q];
    }
    for (size_t q = 0; q < GM_DSMC_OBS; q++) {
        for (size_t k = 0; k < n; k++) {
            for (size_t j = 0; j < nt; j++) {
                size_t at = (q * n + k) * nt + j;
                double sum = 0;
                for (size_t r = 0; r < R; r++)
                    sum += store[r * GM_DSMC_OBS * n * nt + at];
                double m = sum / (double)R, ss = 0;
                for (size_t r = 0; r < R; r++) {
                    double d = store[r * GM_DSMC_OBS * n * nt + at] - m;
                    ss += d * d;
                }
                int absent = (q == 1 || gm_dsmc_moment_rotational(q)) && !mix->rotates[k];
                mean[q][k * nt + j] = absent ? NAN : m;
                sem[q][k * nt + j] =
                    absent || R < 2 ? NAN : sqrt(ss / ((double)R * (double)(R - 1)));
            }
        }
    }
}

static size_t online_processors(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (size_t)n : 1;
}

/* Waits for every worker, calling the progress callback in between. */
static void wait_workers(gm_run *run, size_t threads, double started, double estimate, size_t count)
{
    const gm_dsmc_params *p = run->p;
    double interval = p->progress_interval > 0 ? p->progress_interval : 1.0;
    pthread_mutex_lock(&run->lock);
    while (run->workers_done < threads) {
        if (p->progress == NULL) {
            pthread_cond_wait(&run->finished, &run->lock);
            continue;
        }
        struct timespec until;
        clock_gettime(CLOCK_REALTIME, &until);
        double secs = (double)until.tv_sec + 1e-9 * (double)until.tv_nsec + interval;
        until.tv_sec = (time_t)secs;
        until.tv_nsec = (long)((secs - (double)until.tv_sec) * 1e9);
        if (pthread_cond_timedwait(&run->finished, &run->lock, &until) == 0)
            continue;
        if (run->workers_done >= threads)
            break;
        pthread_mutex_unlock(&run->lock);
        gm_dsmc_progress pr = {.replicas = count,
                               .replicas_done = atomic_load(&run->replicas_done),
                               .collisions = atomic_load(&run->collisions_done),
                               .estimated_collisions = estimate,
                               .seconds = gm_clock_seconds() - started,
                               .threads = threads};
        if (p->progress(p->progress_ctx, &pr) != 0) {
            gm_error err;
            gm_fail(&err, GM_EBUDGET, -1, "", "the simulation was stopped");
            run_fail(run, &err);
        }
        pthread_mutex_lock(&run->lock);
    }
    pthread_mutex_unlock(&run->lock);
}

/* Runs replicas [first, first + count) of the run p into store, collisions
 * and candidates (length count each, replica first at index 0).  threads
 * used goes to *used. */
static int run_part(const gm_dsmc_params *p, const size_t *counts, size_t first, size_t count,
                    double *store, uint64_t *collisions, uint64_t *candidates, size_t *used,
                    gm_error *err)
{
    size_t nt = p->n_times;
    *used = 0;
    if (count == 0)
        return GM_OK;
    gm_run run;
    memset(&run, 0, sizeof run);
    run.p = p;
    run.counts = counts;
    run.first = first;
    run.end = first + count;
    gm_time_slot *slots = malloc(nt * sizeof *slots);
    if (slots == NULL)
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the simulation");
    run.store = store;
    run.collisions = collisions;
    run.candidates = candidates;
    for (size_t j = 0; j < nt; j++) {
        slots[j].t = p->times[j];
        slots[j].j = j;
    }
    qsort(slots, nt, sizeof *slots, time_slot_cmp);
    run.slots = slots;
    atomic_init(&run.next_replica, first);
    atomic_init(&run.replicas_done, 0);
    atomic_init(&run.collisions_done, 0);
    atomic_init(&run.stop, 0);
    pthread_mutex_init(&run.lock, NULL);
    pthread_cond_init(&run.finished, NULL);
    gm_error_clear(&run.err);

    size_t threads = p->threads > 0 ? p->threads : online_processors();
    if (threads > count)
        threads = count;
    double estimate = (double)count * gm_dsmc_estimate_collisions(p->mix, counts, p->T_tr0,
                                                                  p->T_rot0, slots[nt - 1].t);
    double started = gm_clock_seconds();
    pthread_t *tids = malloc(threads * sizeof *tids);
    size_t started_threads = 0;
    for (size_t w = 0; tids != NULL && w < threads; w++) {
        if (pthread_create(&tids[w], NULL, run_worker, &run) != 0)
            break;
        started_threads++;
    }
    if (started_threads == 0) {
        run_worker(&run); /* no thread could start: run here */
    } else {
        wait_workers(&run, started_threads, started, estimate, count);
        for (size_t w = 0; w < started_threads; w++)
            pthread_join(tids[w], NULL);
    }
    free(tids);
    int status = run.status;
    if (status != GM_OK && err != NULL)
        *err = run.err;
    *used = started_threads > 0 ? started_threads : 1;
    pthread_cond_destroy(&run.finished);
    pthread_mutex_destroy(&run.lock);
    free(slots);
    return status;
}

size_t gm_dsmc_replica_values(const gm_dsmc_params *p)
{
    return GM_DSMC_OBS * p->mix->n * p->n_times;
}

int gm_dsmc_run_part(const gm_dsmc_params *p, size_t first, size_t count, double *store,
                     uint64_t *collisions, uint64_t *candidates, size_t *threads, gm_error *err)
{
    int status = check_params(p, err);
    if (status != GM_OK)
        return status;
    if (first > p->replicas || count > p->replicas - first)
        return gm_fail(err, GM_EINVAL, -1, "replicas", "replicas %zu..%zu are not in the run",
                       first, first + count);
    size_t *counts = malloc(p->mix->n * sizeof *counts);
    if (counts == NULL)
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the simulation");
    status = gm_dsmc_layout(p->mix, p->particles, counts, err);
    size_t used = 0;
    if (status == GM_OK)
        status = run_part(p, counts, first, count, store, collisions, candidates, &used, err);
    free(counts);
    if (threads != NULL)
        *threads = used;
    return status;
}

int gm_dsmc_reduce(const gm_dsmc_params *p, const double *store, const uint64_t *collisions,
                   const uint64_t *candidates, gm_dsmc_result *res, gm_error *err)
{
    memset(res, 0, sizeof *res);
    int status = check_params(p, err);
    if (status != GM_OK)
        return status;
    size_t n = p->mix->n, nt = p->n_times, R = p->replicas;
    status = alloc_result(res, n, nt, err);
    if (status == GM_OK)
        status = gm_dsmc_layout(p->mix, p->particles, res->counts, err);
    if (status != GM_OK) {
        gm_dsmc_result_free(res);
        return status;
    }
    reduce(p, store, res);
    res->replicas = R;
    res->particles = 0;
    for (size_t k = 0; k < n; k++)
        res->particles += res->counts[k];
    for (size_t r = 0; r < R; r++) {
        res->collisions += collisions[r];
        res->candidates += candidates[r];
    }
    return GM_OK;
}

int gm_dsmc_run(const gm_dsmc_params *p, gm_dsmc_result *res, gm_error *err)
{
    memset(res, 0, sizeof *res);
    int status = check_params(p, err);
    if (status != GM_OK)
        return status;
    size_t R = p->replicas;
    double *store = malloc(R * gm_dsmc_replica_values(p) * sizeof *store);
    uint64_t *tally = calloc(2 * R, sizeof *tally);
    if (store == NULL || tally == NULL) {
        free(store);
        free(tally);
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the simulation");
    }
    double started = gm_clock_seconds();
    size_t threads = 0;
    status = gm_dsmc_run_part(p, 0, R, store, tally, tally + R, &threads, err);
    if (status == GM_OK)
        status = gm_dsmc_reduce(p, store, tally, tally + R, res, err);
    if (status == GM_OK) {
        res->threads = threads;
        res->seconds = gm_clock_seconds() - started;
    }
    free(store);
    free(tally);
    return status;
}
