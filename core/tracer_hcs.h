/* A tracer's homogeneous cooling state from its own kinetic equation,
 * solved without a closure (docs/theory.md 6.11).
 *
 * A species at zero density (a tracer) does not act on the gas, so its
 * distribution obeys a linear Boltzmann equation: collisions with the gas
 * species (the bath) in their HCS, and Haff's cooling.  In the reduced
 * variables of the HCS -- velocities and spins scaled by sqrt(T(0)/T(t)),
 * the reduced time s with ds = dt sqrt(T(t)/T(0)) = dt / (1 + t/tau0) -- the
 * bath is stationary, the rate of a collision is the same function of the
 * scaled velocities as at t = 0, a tracer's scaled velocity and spin grow as
 * e^(s/tau0) between collisions (nothing slows them while the gas cools),
 * and its displacement is R(s) = int_0^s c(s') ds' (dR = v dt = c ds).
 * The tracer's HCS is the stationary state of this process; its MSD at t is
 * <|R(s(t))|^2> from a stationary start, and its D at t = 0 the slope of
 * the MSD in s at long times, the Green-Kubo integral
 * (1/3) <c(s0).(R(s0 + u_D) - R(s0))> for u_D far past the memory, averaged
 * over the time origins s0 of every particle.
 *
 * Where the closures of the extended model fail for a heavy rough tracer
 * (its spin so fast that its velocity is mostly spin kicks, correlated with
 * and oriented by the spin; docs/theory.md 6.10), this has no closure to
 * fail: a seeded Monte-Carlo of test particles -- exact waiting times by
 * thinning, partners drawn with the density |V - c| f(c), contact vectors
 * with density (u.e) on the half sphere, the simulation's collision rule
 * (dsmc.h) -- with a statistical error instead, estimated from independent
 * batches.  The particles of a batch are one chain, each starting where the
 * last ended (the warm-up is paid once per batch).  The bath is Maxwellian at the given
 * temperatures: the state the gas's own theory describes (its non-Gaussian corrections are small
 * where the gas is a host of tracers; they are left out here). */
#ifndef GM_TRACER_HCS_H
#define GM_TRACER_HCS_H

#include <stddef.h>
#include <stdint.h>

#include "mixture.h"
#include "status.h"

/* Independent batches behind every error estimate (standard errors of the
 * batch means, with BATCHES - 1 degrees of freedom). */
#define GM_TRACER_HCS_BATCHES 16
/* Time origins of D per particle, GM_TRACER_HCS_LAG_SLOTS per u_D (so the
 * observation lasts at least u_D (1 + (ORIGINS - 1)/LAG_SLOTS)). */
#define GM_TRACER_HCS_ORIGINS 16
#define GM_TRACER_HCS_LAG_SLOTS 8

typedef struct gm_tracer_hcs_options {
    size_t samples;   /* test particles, a multiple of GM_TRACER_HCS_BATCHES */
    uint64_t seed;    /* the answer is a function of (inputs, samples, seed) */
    double warmup;    /* reduced time run unobserved from the start (> 0) */
    double rewarm;    /* the same between two particles of a batch's chain (> 0) */
    int fresh_starts; /* 1: no chain, every particle starts Maxwellian and
                         warms up in full (to follow a relaxation from it) */
    double u_D;       /* the Green-Kubo integral's length (> 0), past the memory */
    double deadline;  /* gm_clock_seconds() value past which GM_EBUDGET; 0: none */
} gm_tracer_hcs_options;

typedef struct gm_tracer_hcs_result {
    double T_tr, T_tr_err;   /* m <c^2>/3, time-averaged over the observation */
    double T_rot, T_rot_err; /* I <w^2>/3; NAN when the tracer does not rotate */
    double D, D_err;         /* at t = 0 */
    double collisions;       /* accepted collisions, warm-up included */
    double events;           /* candidate events (the cost) */
} gm_tracer_hcs_result;

/* Solves tracer species k (density 0) of the prepared mixture mix in the
 * bath of its species of positive density, Maxwellian at T_tr, T_rot (T_rot
 * NAN where a species does not rotate), cooling at the common rate xi >= 0
 * (xi = 0: a bath at rest in time, tau0 infinite).  The start is Maxwellian
 * at T_tr[k], T_rot[k] (any guess; the warm-up forgets it).
 *
 * s_times[0..nt) are reduced times >= 0 in ascending order
 * (gm_reduced_time_hcs); msd[j] and msd_err[j] receive <|R(s_times[j])|^2>
 * and its standard error (both may be NULL when nt = 0).
 *
 * Returns GM_OK, GM_EINVAL (k not a tracer, no bath, bad options), GM_ENOMEM,
 * or GM_EBUDGET when the deadline passes first; outputs only on GM_OK. */
int gm_tracer_hcs(const gm_mixture *mix, size_t k, const double *T_tr, const double *T_rot,
                  double xi, const double *s_times, size_t nt, const gm_tracer_hcs_options *opt,
                  gm_tracer_hcs_result *res, double *msd, double *msd_err, gm_error *err);

/* About how many candidate events per unit of reduced time a particle of
 * species k at the temperatures T_tr meets in the bath of the species of
 * positive density (Maxwellian; the thinning's bound, with its excess):
 * what a solve of a given length costs, before running it. */
double gm_tracer_hcs_event_rate(const gm_mixture *mix, size_t k, const double *T_tr);

/* The distribution of every bath species as a mixture of product
 * Maxwellians: species i's component c has the weight weight[i n + c] and
 * the temperatures theta_v[i n + c], theta_w[i n + c] (theta_w NULL, or NAN
 * entries, where a species does not rotate); n <= GM_TRACER_HCS_MAX_COMPONENTS. */
#define GM_TRACER_HCS_MAX_COMPONENTS 32
typedef struct gm_tracer_bath_components {
    size_t n;
    const double *weight, *theta_v, *theta_w;
} gm_tracer_bath_components;

/* As gm_tracer_hcs for a tagged particle of any species k, density 0 or
 * not: its kinetic equation is linear in it whatever its density (the
 * tagged particles of a species are a tracer of that species), the bath is
 * every species of positive density, k's own included, drawn from comp
 * (NULL: Maxwellian at T_tr, T_rot as gm_tracer_hcs).  With comp, T_tr and
 * T_rot give the start and whether a bath species' spin is drawn at all
 * (T_rot finite); the components give its distribution.  Errors as
 * gm_tracer_hcs, and GM_EINVAL for components that are not a distribution. */
int gm_tracer_hcs_tagged(const gm_mixture *mix, size_t k, const gm_tracer_bath_components *comp,
                         const double *T_tr, const double *T_rot, double xi, const double *s_times,
                         size_t nt, const gm_tracer_hcs_options *opt, gm_tracer_hcs_result *res,
                         double *msd, double *msd_err, gm_error *err);

#endif
