/* The homogeneous cooling state: the temperature ratios at which every
 * cooling rate is equal.
 *
 * Unknowns are x = ln T for every translational temperature but species 0's
 * (which fixes the scale) and every rotational temperature of a rotating
 * species, so the problem has n - 1 + n_rotating unknowns.  The equations
 * F_j(x) = xi_j(x) - xi_0^tr(x) = 0 are exactly the right-hand side of the
 * temperature-ratio ODEs, dx_j/dt = -F_j, whose attractor the HCS is.
 *
 * Method: Newton's method with the analytic Jacobian and a backtracking line
 * search on the row-scaled residual; if that stalls, pseudo-transient
 * continuation (implicit Euler steps of the ratio ODE whose step grows as
 * the residual falls, i.e. "relax along the ODE, then Newton"), which
 * converges from any start because the HCS attracts the flow.  Both work
 * in log variables, so ratios spanning 1e30 cost nothing extra.
 *
 * Life cycle: gm_hcs_alloc(mix), then gm_hcs_init / gm_hcs_iterate /
 * gm_hcs_test (the caller controls the budget), or gm_hcs_solve, which runs
 * them to convergence; gm_hcs_free. */
#ifndef GM_HCS_H
#define GM_HCS_H

#include <stddef.h>

#include "mixture.h"
#include "status.h"

typedef struct gm_hcs_workspace gm_hcs_workspace;

typedef struct gm_hcs_result {
    int iterations;            /* Newton + continuation iterations */
    int used_continuation;     /* 1 when pseudo-transient continuation was needed */
    double residual;           /* max_j |F_j| / (sum of |terms| of xi_j) at the solution */
    double step;               /* last Newton correction of ln T: estimated relative error of T */
    double cooling_rate;       /* the common xi; exactly 0 when no collision dissipates */
    double cooling_rate_error; /* estimated relative error of cooling_rate */
    double relaxation_rate;    /* slowest decay rate of a perturbation of the ratios; 0 if none */
    double T_error;            /* bound on the relative error of every temperature, from the
                                  condition of the problem (see gm_hcs_solve) */
    int refined;               /* 1 when refined with quadruple-precision residuals */
} gm_hcs_result;

/* Allocates a workspace for the prepared mixture mix (borrowed: it must
 * outlive the workspace).  NULL when memory runs out. */
gm_hcs_workspace *gm_hcs_alloc(const gm_mixture *mix);
void gm_hcs_free(gm_hcs_workspace *w);

/* Number of unknowns, n - 1 + n_rotating. */
size_t gm_hcs_size(const gm_hcs_workspace *w);

/* The relative accuracy the caller wants (default GM_TOLERANCE_DEFAULT):
 * solutions whose error bound is not well below it are refined in
 * quadruple precision (see gm_hcs_solve). */
void gm_hcs_set_accuracy(gm_hcs_workspace *w, double relative);

/* Starts from the given guess (any positive temperatures; only their ratios
 * matter) or, with guess_T_tr == NULL, from equipartition.  T1_tr > 0 is
 * species 0's translational temperature, which sets the scale. */
int gm_hcs_init(gm_hcs_workspace *w, double T1_tr, const double *guess_T_tr,
                const double *guess_T_rot, gm_error *err);

/* One iteration.  GM_OK, or GM_ENOHCS when the ratios run away or a
 * temperature does not couple, GM_ENOCONV when no step makes progress. */
int gm_hcs_iterate(gm_hcs_workspace *w, gm_error *err);

/* GM_OK once converged (round-off level), GM_ENOCONV while still iterating. */
int gm_hcs_test(const gm_hcs_workspace *w);

/* Runs init / iterate / test until convergence, GM_HCS_MAX_ITERATIONS or the
 * deadline (gm_clock_seconds() value; 0: none).  On success writes the HCS
 * temperatures (T_rot[k] = NAN for species that do not rotate) and res.
 *
 * Accuracy: at the solution the condition of the problem is measured,
 * |J^-1| (|F| + c u terms) with J the Jacobian of the residuals, u the unit
 * roundoff and "terms" the magnitudes of the rates' terms (rounding of the
 * rates and of the pair constants); that bounds the error of ln T (to first
 * order; |J^-1| exactly, from the factors of J).
 * The cooling rate's bound adds |d xi / d ln T| times it.  When either
 * exceeds an eighth of the accuracy asked for, Newton steps with quadruple-precision residuals
 * (cooling_quad.h) refine the temperatures and the bound is taken again at
 * quadruple roundoff; the double solution is kept when that fails.  If the
 * double-precision solve fails (noise at an ill-conditioned solution, or a
 * rate of the wrong sign), it is repeated with quadruple-precision
 * residuals. */
int gm_hcs_solve(gm_hcs_workspace *w, double T1_tr, const double *guess_T_tr,
                 const double *guess_T_rot, double deadline, double *T_tr, double *T_rot,
                 gm_hcs_result *res, gm_error *err);

#endif
