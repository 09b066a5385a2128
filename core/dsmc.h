/* Direct Simulation Monte Carlo of the spatially homogeneous (Enskog-)
 * Boltzmann equation of the rough mixture: the same collisions the theory
 * describes, simulated particle by particle, so that temperatures, mean-
 * squared displacements and velocity autocorrelations are measured rather
 * than derived.
 *
 * Model.  Each simulated particle carries a velocity v, an angular velocity
 * w and a displacement R.  Positions play no part in collisions (molecular
 * chaos, homogeneous state): a pair (a of species k, b of species i)
 * collides at the rate
 *
 *     pi sigma_ki^2 g2_ki |v_a - v_b| / V
 *
 * with one statistical weight for every particle (N_k proportional to n_k,
 * V = N_hosts / n), and the unit vector e of the collision has the density
 * Theta(approaching) |u.e|.  Velocities change by the paper's eqs. v1v2 and
 * the w' update (gm_dsmc_collide, with the orientation of e stated there);
 * between collisions R grows by v dt exactly (piecewise-constant velocity).
 *
 * Scheme: event-driven with a majorant (thinning), which is exact.  For
 * every species pair the majorant rate per pair is pi sigma^2 g2 U / V with
 * U = U_a + U_b >= |v_a - v_b| (U_a: the bound of particle a's speed level,
 * vmax_k or the slow bound c_k of gm_dsmc_majorant below, kept valid after
 * every collision and tightened by a rescan about once per 2N
 * candidates).  The waiting time to the next candidate is
 * exponential with the total majorant rate; a candidate pair is drawn
 * uniformly within a species pair chosen by its share of the majorant, and
 * accepted with probability |v_a - v_b| / U.  Collision counts are
 * therefore Poisson with the exact rates, and no time step exists to bias
 * the velocity memory.
 *
 * Tracers (species of density 0) are test particles: they collide with the
 * host species at the hosts' densities, and the host particles they hit do
 * not change (a density-0 species cannot act on the others).  Tracers do
 * not meet each other.  Each tracer species gets particles / n_species test
 * particles, the hosts share the rest in proportion to their densities.
 *
 * Replicas are independent simulations with streams (seed, replica index)
 * of rng.h, run one per thread; the reported numbers are means over the
 * replicas with their standard errors, reduced in replica order, so the same
 * seed gives the same bytes for any number of threads.
 *
 * Thread-safety: no global state; a gm_dsmc_replica belongs to one thread
 * at a time. */
#ifndef GM_DSMC_H
#define GM_DSMC_H

#include <stddef.h>
#include <stdint.h>

#include "mixture.h"
#include "rng.h"
#include "status.h"

/* ---- the collision rule ------------------------------------------------ */

/* Everything one collision of species k with species i needs, derived once
 * from the prepared mixture. */
typedef struct gm_dsmc_pair {
    double inv_m_k, inv_m_i; /* 1/m */
    double alpha, eta;       /* alpha_ki = m_ki (1+eps), eta_ki (mixture.h) */
    double half_sigma_k, half_sigma_i;
    double spin_k, spin_i; /* sigma/(2 I) = 2/(q m sigma); 0 without rotation */
    int rough;             /* eta > 0: the tangential impulse exists */
} gm_dsmc_pair;

/* Fills pair for species k (first particle) and i (second) of the
 * prepared mixture mix. */
void gm_dsmc_pair_init(const gm_mixture *mix, size_t k, size_t i, gm_dsmc_pair *pair);

/* One collision: particle 1 (species k, velocity v1, angular velocity w1)
 * with particle 2 (species i, v2, w2); e is the unit vector from the centre
 * of 1 to the centre of 2, and the pair approaches: (v1 - v2).e > 0.
 * With update2 = 0, particle 2 is only read: a test particle 1 hitting a
 * host that does not change.
 *
 *   g  = v1 - v2 - e x (sigma_k/2 w1 + sigma_i/2 w2)    relative contact velocity
 *   g_n = (g.e) e,  g_t = g - g_n
 *   D  = alpha g_n + eta g_t
 *   v1' = v1 - D/m_k,           v2' = v2 + D/m_i
 *   w1' = w1 - sigma_k/(2 I_k) e x D,   w2' = w2 - sigma_i/(2 I_i) e x D
 *
 * These are the paper's eqs. v1v2 and its w' update with e pointing from
 * k to i.  (The paper's text defines e = r_ki/|r_ki|, from i to k; with that
 * e its g is not the contact velocity and its w' update turns the wrong
 * way: angular momentum about the contact point is conserved only if every
 * w is reversed.  Both readings give the same statistics; this one gives
 * the physical spins.)  It follows, to round-off, that g_n' = -eps g_n,
 * g_t' = -beta g_t, the momentum m_k v1 + m_i v2 is conserved, and so is the
 * angular momentum of each particle about the contact point,
 * I w1 + m_k (-sigma_k/2 e) x v1 and I w2 + m_i (sigma_i/2 e) x v2; energy
 * is conserved for eps = 1 and beta = +-1 (tests/unit/test_dsmc.c). */
void gm_dsmc_collide(const gm_dsmc_pair *pair, const double e[3], double v1[3], double w1[3],
                     double v2[3], double w2[3], int update2);

/* Draws the unit vector e of a collision with relative velocity u != 0:
 * density proportional to (u.e) on the half sphere u.e > 0. */
void gm_dsmc_sample_contact(gm_rng *rng, const double u[3], double e[3]);

/* ---- one replica ------------------------------------------------------- */

typedef struct gm_dsmc_replica gm_dsmc_replica;

/* How candidate pairs are drawn (both exact; the numbers differ, the
 * statistics do not):
 *   SPECIES  (default) two speed levels per species: a slow block whose
 *            speeds are below a bound c_k (chosen at every rescan to
 *            minimise the majorant) and a fast block bounded by vmax_k;
 *            pairs uniform within a species pair and a level of each side,
 *            accepted with |v_a - v_b| / (U_a + U_b), U = c_k or vmax_k:
 *            35-40 % of candidates collide (one level: 18-23 %).  A
 *            particle that becomes too fast for the slow block swaps places
 *            with a slow one of the (roomier) fast block, so the blocks and
 *            the majorant's rates stay fixed between rescans;
 *   BINNED   pairs in proportion to U_a + U_b, U the upper edge of the
 *            particle's speed bin (half octaves), accepted with
 *            |v_a - v_b| / (U_a + U_b): 60-70 % collide.  3-4 times fewer
 *            candidates, but each costs more (the bins are kept up to date
 *            after every collision, and a weighted draw reads one more
 *            array, a chain of dependent reads): about 10 % more
 *            instructions per collision than SPECIES and, on the machines
 *            measured (bench/DSMC.md), 40-50 % slower per collision; kept
 *            as the check that two schemes agree. */
typedef enum { GM_DSMC_MAJORANT_SPECIES = 0, GM_DSMC_MAJORANT_BINNED = 1 } gm_dsmc_majorant;

/* How many of `particles` simulated particles each species gets (counts,
 * length mix->n): hosts in proportion to density (largest remainders),
 * each tracer species particles / n.  GM_EINVAL (species named) when a host
 * would get fewer than GM_DSMC_MIN_PER_SPECIES particles. */
int gm_dsmc_layout(const gm_mixture *mix, size_t particles, size_t *counts, gm_error *err);

/* Allocates a replica of the prepared mixture mix (borrowed: it must
 * outlive the replica) with counts[k] particles of species k (as from
 * gm_dsmc_layout).  NULL when memory runs out or a count is invalid. */
gm_dsmc_replica *gm_dsmc_replica_alloc(const gm_mixture *mix, const size_t *counts);
/* The same with the majorant chosen (gm_dsmc_replica_alloc: SPECIES). */
gm_dsmc_replica *gm_dsmc_replica_alloc_with(const gm_mixture *mix, const size_t *counts,
                                            gm_dsmc_majorant majorant);
void gm_dsmc_replica_free(gm_dsmc_replica *rep);

/* INITIALIZE: time 0, R = 0, velocities from Maxwellians at T_tr0[k] and
 * angular velocities at T_rot0[k] (rotating species; the others do not
 * spin), drawn from stream (seed, stream).  Each species' mean velocity is
 * removed and its temperatures are then set exactly (so the total momentum
 * is 0 and T(0) is the given one).  GM_EINVAL on a temperature that is not
 * finite and > 0. */
int gm_dsmc_replica_init(gm_dsmc_replica *rep, const double *T_tr0, const double *T_rot0,
                         uint64_t seed, uint64_t stream, gm_error *err);

/* ITERATE: advances the replica towards time t (>= its time), processing at
 * most max_candidates candidate collisions.  Returns 0 when the replica has
 * reached t (its time is then t), 1 when the candidate budget ran out first
 * (call again).  The state in between is always a valid one. */
int gm_dsmc_replica_advance(gm_dsmc_replica *rep, double t, uint64_t max_candidates);

/* Current time, accepted collisions and candidates since init. */
double gm_dsmc_replica_time(const gm_dsmc_replica *rep);
uint64_t gm_dsmc_replica_collisions(const gm_dsmc_replica *rep);
uint64_t gm_dsmc_replica_candidates(const gm_dsmc_replica *rep);

/* Observables per species at the current time (arrays of length n; NULL:
 * not wanted): T_tr = m <v^2>/3, T_rot = I <w^2>/3 (NAN for species that do
 * not rotate), msd = <|R|^2>, vacf = <v(0).v>. */
void gm_dsmc_replica_observe(const gm_dsmc_replica *rep, double *T_tr, double *T_rot, double *msd,
                             double *vacf);

/* The number of ways the majorant fails to bound the current velocities
 * (0 when the scheme is exact): particles faster than their species' vmax
 * or than the bound of their speed level (bin), and, when the table is up
 * to date, sub-classes whose bound is below the largest speeds of their two
 * blocks.  O(particles x sub-classes); for tests. */
size_t gm_dsmc_replica_check(const gm_dsmc_replica *rep);

/* Totals over the host particles (tracers excluded): momentum (3) and
 * kinetic energy, translational plus rotational.  For tests. */
void gm_dsmc_replica_totals(const gm_dsmc_replica *rep, double momentum[3], double *energy);

/* ---- a whole simulation ------------------------------------------------ */

typedef struct gm_dsmc_progress {
    size_t replicas, replicas_done;
    uint64_t collisions;         /* accepted so far, all replicas */
    double estimated_collisions; /* gm_dsmc_estimate_collisions x replicas */
    double seconds;              /* since the run started */
    size_t threads;
} gm_dsmc_progress;

/* Called on the thread that called gm_dsmc_run, about every
 * progress_interval seconds; a nonzero return stops the run (GM_EBUDGET). */
typedef int (*gm_dsmc_progress_fn)(void *ctx, const gm_dsmc_progress *progress);

typedef struct gm_dsmc_params {
    const gm_mixture *mix;        /* prepared */
    const double *T_tr0, *T_rot0; /* initial temperatures, length n */
    const double *times;          /* n_times values >= 0, any order */
    size_t n_times;
    size_t particles; /* per replica, GM_DSMC_MIN..MAX_PARTICLES */
    size_t replicas;  /* 1..GM_DSMC_MAX_REPLICAS */
    uint64_t seed;
    size_t threads;               /* 0: one per online processor (at most replicas) */
    double deadline;              /* gm_clock_seconds() past which GM_EBUDGET; 0: none */
    gm_dsmc_progress_fn progress; /* NULL: none */
    void *progress_ctx;
    double progress_interval;  /* seconds; <= 0: 1 */
    gm_dsmc_majorant majorant; /* 0: SPECIES */
    /* A warm-up before the clocks start (0: none): the replica runs
     * unobserved until its accepted collisions (those with tracers
     * included) reach warmup x N_hosts / 2.  After them every velocity and spin is scaled by one
     * common factor so that the first species' translational
     * temperature is T_tr0[0] (the scale of an HCS request; when the first
     * species is a tracer, the hosts' mean sum_k N_k T_tr,k / sum_k N_k is
     * the one of T_tr0); then time, displacements and v(0) start there.  The HCS of
     * hard spheres is invariant under that scaling, so the observation
     * starts in the simulation's own cooling state at the requested
     * temperature scale. */
    double warmup;
} gm_dsmc_params;

/* The largest warm-up, collisions per host particle. */
#define GM_DSMC_MAX_WARMUP 100000

/* Results, row-major [k * n_times + j] in the caller's time order.  err
 * arrays hold standard errors of the replica mean (NAN with one replica);
 * T_rot rows of species that do not rotate are NAN. */
typedef struct gm_dsmc_result {
    size_t n_species, n_times, replicas, particles;
    size_t *counts; /* particles per species per replica */
    double *T_tr, *T_tr_err, *T_rot, *T_rot_err, *msd, *msd_err, *vacf, *vacf_err;
    /* the shape of each species' distribution (dsmc_moments.h): a20, a02,
     * a11, b; rows of rotational moments of species that do not rotate: NAN */
    double *moment[4], *moment_err[4];
    uint64_t collisions, candidates; /* summed over the replicas */
    size_t threads;                  /* threads used */
    double seconds;                  /* wall time of the run */
    void *block;                     /* internal: the one allocation */
} gm_dsmc_result;

/* Expected accepted collisions of one replica with these counts up to
 * t_max: the collision frequencies at the start ((3/2) nu_ki per
 * particle) times the effective time int_0^t_max sqrt(T(t)/T(0)) dt of a
 * Haff cooling at the energy-weighted cooling rate of the start.  Exact in
 * the mean for an HCS start; an estimate otherwise.  For budgets. */
double gm_dsmc_estimate_collisions(const gm_mixture *mix, const size_t *counts, const double *T_tr0,
                                   const double *T_rot0, double t_max);

/* Runs every replica and fills res (free it with gm_dsmc_result_free).
 * GM_OK; GM_EINVAL for invalid parameters; GM_ENOMEM; GM_EBUDGET when the
 * deadline passed or the progress callback stopped the run.  On failure res
 * is empty. */
int gm_dsmc_run(const gm_dsmc_params *params, gm_dsmc_result *res, gm_error *err);

/* The run in parts, for callers that spread the replicas over processes
 * (MPI ranks): each part runs some replicas, the raw observables of all of
 * them are brought together in replica order, and gm_dsmc_reduce makes of
 * them exactly the result gm_dsmc_run gives (gm_dsmc_run is one part of
 * every replica followed by the reduction).  A replica's numbers depend on
 * (seed, replica index) only, and the reduction sums in replica order, so
 * the bytes do not depend on how the replicas were spread.
 *
 * gm_dsmc_replica_values: doubles of raw observables per replica,
 * (4 + the 4 moments of dsmc_moments.h) x species x times.
 * gm_dsmc_run_part: runs replicas [first, first + count) of p (count may be
 * 0) on p->threads threads (at most count), writing replica first + r at
 * store + r * values, collisions[r] and candidates[r]; the threads used go
 * to *threads (may be NULL).  Progress reports count this part's replicas.
 * Errors as gm_dsmc_run.
 * gm_dsmc_reduce: means and standard errors of all p->replicas replicas
 * from store (replica order), summed collisions and candidates; threads and
 * seconds of res are left 0 for the caller. */
size_t gm_dsmc_replica_values(const gm_dsmc_params *p);
int gm_dsmc_run_part(const gm_dsmc_params *p, size_t first, size_t count, double *store,
                     uint64_t *collisions, uint64_t *candidates, size_t *threads, gm_error *err);
int gm_dsmc_reduce(const gm_dsmc_params *p, const double *store, const uint64_t *collisions,
                   const uint64_t *candidates, gm_dsmc_result *res, gm_error *err);

/* Frees what res owns; an empty (zeroed) result is a no-op. */
void gm_dsmc_result_free(gm_dsmc_result *res);

#endif
