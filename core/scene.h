/* A scene: one complete calculation, from a mixture and a start to every
 * number a request asked for.
 *
 * This is the one entry point the api/ layer uses.  The caller fills the
 * input part (gm_scene_alloc sizes the arrays), calls gm_scene_solve, and
 * reads the output part.  gm_scene_solve models only what was asked for:
 *   - an HCS start uses the closed forms (Haff's law, eq. R2theo): no ODE;
 *   - a "given" start integrates the temperature ODEs (eq. sys) and the MSD
 *     integral (eq. R2) to the requested tolerance;
 *   - MSD is computed only with GM_WANT_MSD, series only with times;
 *   - species that carry no rotational energy get no rotational unknowns.
 *
 * Absent values (T_rot of a species that does not rotate, tau0 of a gas that
 * does not cool, a value past the double range) are NAN in the outputs; the
 * renderer writes them as null.  Every other output is finite on success. */
#ifndef GM_SCENE_H
#define GM_SCENE_H

#include <stddef.h>

#include "clock.h" /* gm_clock_seconds: the deadline's scale */
#include "integrator.h"
#include "mixture.h"
#include "status.h"
#include "superstat.h"

typedef enum { GM_START_HCS = 0, GM_START_GIVEN = 1 } gm_start;

/* What a request needs, as bit flags. */
enum {
    GM_WANT_TEMPERATURE_SERIES = 1u << 0, /* T_tr(t), T_rot(t) at the times */
    GM_WANT_DIFFUSION_SERIES = 1u << 1,   /* tau_v(t), D(t) at the times */
    GM_WANT_MSD = 1u << 2                 /* <R_k^2(t)> and the total */
};

/* Which kinetic theory computes tau_v, D and the MSD (docs/theory.md):
 * the paper's (Maxwellian closure, exponential memory) or the extended
 * one (spin-velocity coupling and second-Sonine corrections, and in the
 * HCS the non-Maxwellian temperatures of cumulants.h). */
typedef enum { GM_MODEL_PAPER = 0, GM_MODEL_EXTENDED = 1 } gm_model;

/* When the extended model's HCS temperatures come from one kinetic iterate
 * on its mixture-of-Maxwellians state (scene_kinetic.h, docs/theory.md
 * 6.12-6.13), nested: never (the closure's); light_species (the iterate for
 * each light species among heavier partners, gm_scene_is_light_among_heavies,
 * the closure for the others: the request's default); finite_tails (every
 * species where all spin tails have finite fourth moments, light_species
 * elsewhere); always (every species of every mixture state). */
typedef enum {
    GM_KINETIC_NEVER = 0,
    GM_KINETIC_LIGHT_SPECIES = 1,
    GM_KINETIC_FINITE_TAILS = 2,
    GM_KINETIC_ALWAYS = 3
} gm_kinetic_iterate_mode;

/* Which state the HCS temperatures come from (docs/theory.md 6.6-6.9); the
 * solve records it once, and everything downstream (the drag, the memory,
 * the calibration groups, meta.hcs.closure) reads it from here. */
typedef enum {
    GM_HCS_MAXWELLIAN = 0,    /* the paper's temperatures: the paper's model, a
                                 given start, or no non-Maxwellian state holds */
    GM_HCS_EQUILIBRIUM,       /* energy conserved: Maxwellians at one temperature */
    GM_HCS_CUMULANTS,         /* the cumulant theory (cumulants.h) */
    GM_HCS_LOGNORMAL_MIXTURE, /* a mixture of Maxwellians (superstat.h), */
    GM_HCS_COUPLED_MIXTURE    /* in its log-normal or its coupled family */
} gm_hcs_state;

/* Is the state a mixture of Maxwellians (its parameters in superstat_param)? */
static inline int gm_hcs_is_mixture(gm_hcs_state state)
{
    return state == GM_HCS_LOGNORMAL_MIXTURE || state == GM_HCS_COUPLED_MIXTURE;
}

#define GM_MAX_WARNINGS 16
#define GM_WARNING_SIZE 448

typedef struct gm_scene {
    /* ---- input ---------------------------------------------------------
     * mix: species, restitution and pair-correlation model, filled by the
     * caller with the gm_mixture_set_* functions (owned by the scene). */
    gm_mixture *mix;
    gm_start start;
    /* HCS: T_tr0[0] sets the temperature scale; the rest is solved for.
     * given: T_tr0[k] and T_rot0[k] (for rotating species) are the start. */
    double *T_tr0, *T_rot0;
    double *times; /* n_times values >= 0, any order */
    size_t n_times;
    unsigned want;                           /* GM_WANT_* flags */
    double tolerance;                        /* relative tolerance of the numerical path */
    gm_integrator integrator;                /* for the numerical path */
    gm_model model;                          /* GM_MODEL_PAPER unless asked; the solve sets it to
                                                the model actually used (paper from a given start) */
    gm_kinetic_iterate_mode kinetic_iterate; /* 0: never; the API's default is
                                                light_species */
    double deadline;                         /* gm_clock_seconds() value past which the
                                                solve gives up with GM_EBUDGET; 0: none */
    /* Optional starting guess of the HCS solver (length n_species each,
     * only ratios matter; NULL: equipartition).  A sweep passes the previous
     * point's HCS here (continuation); the caller owns the arrays. */
    const double *hcs_guess_T_tr, *hcs_guess_T_rot;

    /* ---- output (at t = 0, length n_species) ---------------------------- */
    double *T_tr, *T_rot; /* T_rot NAN where absent */
    double *cooling_rate_tr, *cooling_rate_rot;
    double *tau_v, *D;
    double cooling_rate; /* common xi(0) in the HCS; NAN for a given start */
    /* the extended model in the HCS: cumulants per species (cumulants.h;
     * a02, a11 NAN where T_rot is absent); NULL otherwise */
    double *a20, *a02, *a11;
    /* the velocity-spin orientation b of rough tracers (orientation.h),
     * NAN for the other species; in the same block as a20 */
    double *orientation;
    /* the extended model in the HCS: the exponent of each species' spin
     * tail (spin_tail.h; NAN without rotation, INFINITY without cooling);
     * NULL otherwise */
    double *spin_tail;
    gm_hcs_state hcs_state; /* the state the temperatures come from */
    /* the extended HCS's own correction to the paper's, per species: the
     * largest change of ln(T_tr/T_tr[0]), ln(T_rot/T_tr) and ln(zeta);
     * a calibration group (calibration.h).  NULL unless the extended HCS */
    double *hcs_shift;
    /* the extended model in the HCS: for each species solved from its own
     * kinetic equation (a tracer, scene_tracers.h), the relative standard
     * errors of its temperatures, D and MSD (the largest over the times) at
     * [3k], [3k+1], [3k+2]; NAN for the other species; NULL without such */
    double *tracer_error;
    /* the extended model where a kinetic iterate gave the temperatures
     * (kinetic_iterate, scene_kinetic.h): the relative errors of T_tr and
     * T_rot at [2k], [2k+1] (NAN for a tracer); NULL without it */
    double *kinetic_error;
    /* a mixture state's parameters (superstat.h; the family from hcs_state) */
    double superstat_param[GM_SUPERSTAT_MAX_SPECIES][5];
    double tau0; /* 2/xi(0); NAN without cooling or for a given start */

    /* ---- output series, row-major [k * n_times + j]; NULL unless wanted --- */
    double *T_tr_series, *T_rot_series; /* rows of non-rotating species: NAN */
    double *tau_v_series, *D_series;
    double *msd;       /* per species */
    double *msd_total; /* length n_times */

    /* ---- diagnostics --------------------------------------------------- */
    const char *method;    /* "closed-form" or "ode" */
    double error_estimate; /* largest estimated relative error of the outputs */
    int hcs_iterations;
    double hcs_residual;    /* largest |xi_j - xi| / xi_scale at the solution */
    double relaxation_time; /* 1 / slowest relaxation rate towards the HCS; NAN if none */
    long ode_steps;         /* accepted steps of the numerical path (both passes) */
    size_t n_warnings;
    /* Optional species names for the warnings (the request's: species k's
     * at names + k * name_stride), so that a warning names a species as the
     * response does; NULL: "species N", N counted from 1. */
    const char *names;
    size_t name_stride;
    char warnings[GM_MAX_WARNINGS][GM_WARNING_SIZE];

    double *series_block; /* internal: the one allocation behind the series */
} gm_scene;

/* Allocates a scene for n_species species (1..GM_MAX_SPECIES) and n_times
 * times (0..GM_MAX_TIMES), with its mixture, all inputs set to defaults
 * (HCS start, T_tr0[0] = 1, tolerance GM_TOLERANCE_DEFAULT, rk8pd, no
 * deadline).  Returns NULL on a bad size or when memory runs out. */
gm_scene *gm_scene_alloc(size_t n_species, size_t n_times);

/* Frees the scene and everything it owns; NULL is a no-op. */
void gm_scene_free(gm_scene *scene);

/* Computes every output the inputs ask for.  Returns GM_OK, or a status with
 * err filled (species and field set where one is to blame); on failure the
 * outputs are unspecified and must not be rendered. */
int gm_scene_solve(gm_scene *scene, gm_error *err);

/* ---- internal to the scene (scene.c and scene_tracers.c) ----------------- */

/* 1 when the extended model solves species k from its own kinetic
 * equation: density 0 in a gas of density > 0 (scene_tracers.h). */
int gm_scene_is_kinetic_tracer(const gm_scene *s, size_t k);

/* The whole extended HCS answer of s (model extended, HCS start, at least
 * one kinetic tracer), given the paper's HCS already in s->T_tr, s->T_rot
 * with its cooling rate xi_paper and relaxation time relax_paper
 * (scene_tracers.c).  Fills every output of the HCS path, and
 * s->tracer_error.  Returns GM_OK, or GM_ENOMEM / GM_EBUDGET / the hosts'
 * failure with err filled; GM_ENOCONV (err untouched, a warning added, the
 * outputs untouched) when no tracer can be solved within its event budget:
 * the caller then takes the closure's path. */
int gm_scene_hcs_with_tracers(gm_scene *s, double xi_paper, double relax_paper, gm_error *err);

/* One kinetic iterate of the extended HCS temperatures (scene_kinetic.h,
 * scene_kinetic.c). */
/* The species of positive density with the heaviest spin tail past the
 * closure's pole (s->spin_tail <= GM_SPIN_TAIL_MIN: its fourth moment
 * diverges), or -1 when there is none. */
int gm_scene_heavy_spin_tail(const gm_scene *s);

/* 1 when species k is a light species among heavies: at least
 * GM_KINETIC_LIGHT_RATE_FRACTION of its collision rate (at the scene's
 * T_tr) is with partners at least GM_KINETIC_LIGHT_MASS_RATIO times
 * heavier (scene_kinetic.h, docs/theory.md 6.13). */
int gm_scene_is_light_among_heavies(const gm_scene *s, size_t k);

/* 1 when s->kinetic_iterate asks for species k's temperatures from the
 * iterate on this scene: a mixture-of-Maxwellians HCS, k of positive
 * density, and the mode's rule (gm_kinetic_iterate_mode) picks it. */
int gm_scene_kinetic_species(const gm_scene *s, size_t k);

/* 1 when gm_scene_kinetic_species picks at least one species. */
int gm_scene_needs_kinetic_iterate(const gm_scene *s);

/* Replaces s->T_tr, s->T_rot of every species gm_scene_kinetic_species
 * picks by the iterate's, then rescales every species so that the first
 * keeps its T_tr, moves s->superstat_param to the new temperatures (the
 * log-means; the spreads stay), and fills s->kinetic_error (the relative
 * errors of T_tr and T_rot at [2k], [2k+1]; NAN for the species not
 * iterated).  xi is the closure's cooling rate, relax its relaxation time
 * (sets the warm-up).  Returns GM_OK, GM_ENOMEM, GM_EBUDGET (the deadline),
 * with err filled; the temperatures are untouched on failure. */
int gm_scene_kinetic_iterate(gm_scene *s, double xi, double relax, gm_error *err);

/* After a kinetic iterate (s->kinetic_error set): its statistical errors
 * into s->error_estimate and one warning naming the species iterated. */
void gm_scene_kinetic_report(gm_scene *s);

/* The HCS series of every species from its values at t = 0 and s->tau0
 * (Haff's law: T falls as h^2, tau_v grows as 1/h, D falls as h with
 * h = gm_haff_factor(t, tau0)), into whichever series the scene has. */
void gm_scene_hcs_series(gm_scene *s);

/* How a warning names species k: by the scene's names when it has them,
 * else by its position counted from 1 ("species 2").  Returns buf. */
#define GM_SCENE_LABEL_SIZE 96
const char *gm_scene_species_label(const gm_scene *s, size_t k, char buf[GM_SCENE_LABEL_SIZE]);

/* Appends a formatted warning (dropped silently past GM_MAX_WARNINGS). */
void gm_scene_warn(gm_scene *scene, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

#endif
