/* The non-Maxwellian homogeneous cooling state (docs/theory.md 6).
 *
 * Each species' scaled distribution is taken as
 *
 *   f_k = f_M,k [1 + a20_k S2(x) + a02_k S2(y) + a11_k S1(x) S1(y)],
 *   x = m_k v^2 / (2 T_k^tr),  y = I_k w^2 / (2 T_k^rot),
 *   S1(x) = 3/2 - x,  S2(x) = 15/8 - 5x/2 + x^2/2,
 *
 * so a20 = <x^2>/(15/4) - 1, a02 = <y^2>/(15/4) - 1 and
 * a11 = <x y>/(9/4) - 1 while the temperatures keep their meaning.  The
 * HCS is the state in which every second moment (the temperatures) and
 * every fourth moment (<x^2>, <y^2>, <xy>) of every species decays at the
 * rate its scaling with the common temperature dictates; the collisional
 * productions are linear in the cumulants (a product of two cumulants is
 * dropped), and so, after the usual linearisation, are the fourth-moment
 * balances.  With every cumulant zero the temperature equations are the
 * paper's (gm_cooling_rates).
 *
 * The collision integrals are Gaussian averages of polynomials times the
 * kernel Theta(g.e)(g.e) and are computed by product rules that are exact
 * for them (cumulants.c). */
#ifndef GM_CUMULANTS_H
#define GM_CUMULANTS_H

#include <stddef.h>

#include "mixture.h"
#include "status.h"

/* Above this |a| the products of cumulants the linear theory drops are
 * comparable with what it keeps (a few per cent of the temperatures): the
 * answer says its accuracy is degraded. */
#define GM_CUMULANT_RANGE 0.25

/* The non-linear theory keeps those products; its range is where the
 * ansatz is a distribution for the particles: its negative part (see
 * gm_cumulants_negative_part) holds at most this share of any species. */
#define GM_CUMULANT_NEGATIVE_MAX 0.01

/* The moments whose productions the theory balances, of particle 1. */
enum { GM_CUM_X = 0, GM_CUM_Y, GM_CUM_XX, GM_CUM_YY, GM_CUM_XY, GM_CUM_N_PSI };
/* The weights, each the factor of one cumulant: 1 (Maxwellian), then
 * S2(x1), S2(y1), S1(x1)S1(y1) of particle 1 and the same of particle 2. */
enum {
    GM_CUM_W_MAXWELL = 0,
    GM_CUM_W_A20_1,
    GM_CUM_W_A02_1,
    GM_CUM_W_A11_1,
    GM_CUM_W_A20_2,
    GM_CUM_W_A02_2,
    GM_CUM_W_A11_2,
    GM_CUM_N_W
};

/* The collisional production of psi (GM_CUM_X..) per particle of species k
 * from its collisions with species i, under the weight w:
 *
 *   P[psi][w] = n_i sigma_ki^2 g2_ki int de Theta(g.e) (g.e)
 *               < W_w (psi(x1', y1') - psi(x1, y1)) >_Maxwell,
 *
 * the average over Maxwellian velocities and spins of both particles at
 * the temperatures T_tr, T_rot (length mix->n; T_rot ignored for species
 * that do not rotate).  x and y are scaled with species k's temperatures
 * (particle 2's weights with species i's).  Terms of a species that does
 * not rotate, or of y when k does not, are 0.  Exact to rounding. */
void gm_cumulants_pair(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                       const double *T_rot, double P[GM_CUM_N_PSI][GM_CUM_N_W]);

/* The Maxwellian column of gm_cumulants_pair alone (P[psi] = its
 * P[psi][GM_CUM_W_MAXWELL], the same arithmetic), with particle 1 of
 * species k at Ttr_k, Trot_k and particle 2 of species i at Ttr_i, Trot_i
 * (so that a species can meet itself at another temperature), through a
 * workspace the caller keeps: for solvers that need many such integrals
 * (superstat.h).  The workspace is not shared between threads. */
typedef struct gm_cumulants_maxwell_ws gm_cumulants_maxwell_ws;
gm_cumulants_maxwell_ws *gm_cumulants_maxwell_ws_alloc(void);
void gm_cumulants_maxwell_ws_free(gm_cumulants_maxwell_ws *w);
void gm_cumulants_pair_maxwell(gm_cumulants_maxwell_ws *w, const gm_mixture *mix, size_t k,
                               size_t i, double Ttr_k, double Trot_k, double Ttr_i, double Trot_i,
                               double P[GM_CUM_N_PSI]);

/* The products of cumulants in the same production: PB[psi][q][r] is the
 * production of psi under the weight W_q(particle 1) W_r(particle 2), q, r
 * = 0, 1, 2 for S2(x), S2(y), S1(x)S1(y) (the factor of a_q(k) a_r(i) in
 * J_k; the ansatz makes the collision integral exactly bilinear).  0 where
 * a species does not rotate.  Exact to rounding. */
void gm_cumulants_pair_products(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                                const double *T_rot, double PB[GM_CUM_N_PSI][3][3]);

typedef struct gm_cumulants_result {
    double cooling_rate; /* the common xi of the non-Maxwellian HCS */
    double largest;      /* max |a| over species and cumulants */
    int largest_species; /* its species (0-based) */
    size_t iterations;
    double residual; /* max |residual| / xi at the solution */
    /* the non-linear theory: the largest drive (1 at a solution) its
     * continuation from the Maxwellian solved; set on GM_ENOCONV too */
    double lambda_reached;
} gm_cumulants_result;

/* Solves the non-Maxwellian HCS of the prepared mixture mix, starting from
 * the Maxwellian HCS temperatures T_tr, T_rot (the paper's; T_tr[0] keeps
 * its value and sets the scale) and zero cumulants.  On success T_tr and
 * T_rot hold the new temperatures, a20, a02, a11 (length n; a02 and a11
 * NAN for species that do not rotate) the cumulants, and res the cooling
 * rate.  deadline: gm_clock_seconds() past which GM_EBUDGET (0: none).
 * GM_ENOMEM; GM_ENOCONV (explained in err) when the equations have
 * no solution near the Maxwellian one.  On failure the outputs are not
 * touched. */
int gm_cumulants_hcs(const gm_mixture *mix, double deadline, double *T_tr, double *T_rot,
                     double *a20, double *a02, double *a11, gm_cumulants_result *res,
                     gm_error *err);

/* The same, with the velocity-spin orientation of every rough tracer
 * species (orientation.h; docs/theory.md 6.6) solved for too: b (length n)
 * gets each tracer's orientation b = <v^2 w^2 P2(cos)>/<v^2 w^2>, NAN for
 * the other species, whose equations are unchanged.  The tracers'
 * integrals are computed at the solution and frozen through a new solve
 * until the tracers' temperatures move by less than 1e-9.  b == NULL:
 * exactly gm_cumulants_hcs. */
int gm_cumulants_hcs_oriented(const gm_mixture *mix, double deadline, double *T_tr, double *T_rot,
                              double *a20, double *a02, double *a11, double *b,
                              gm_cumulants_result *res, gm_error *err);

/* The non-linear theory (docs/theory.md 6.7): the same ansatz and
 * unknowns, but the productions keep the products of two cumulants (one
 * of each partner: the collision integral of the ansatz is exactly
 * bilinear) and the fourth-moment balances keep a x J whole, so that the
 * equations are the exact moment equations of the truncated ansatz.  The
 * root is the one on the branch that grows from the Maxwellian as the
 * inelastic drive is switched on (continuation in its factor lambda,
 * 0 -> 1).  Arguments and failures as gm_cumulants_hcs. */
int gm_cumulants_hcs_nonlinear(const gm_mixture *mix, double deadline, double *T_tr, double *T_rot,
                               double *a20, double *a02, double *a11, gm_cumulants_result *res,
                               gm_error *err);

/* The particles of a species whose ansatz density is negative:
 * nu = < max(0, -(1 + a20 S2(x) + a02 S2(y) + a11 S1(x)S1(y))) >_Maxwell
 * (a02, a11 NAN for a species that does not rotate), by a 320 x 320
 * midpoint sum in sqrt(x), sqrt(y) (about 1e-4 of nu). */
double gm_cumulants_negative_part(double a20, double a02, double a11);

/* The first-Sonine a2 of a one-component gas of smooth inelastic hard
 * spheres (3-D): 16(1-eps)(1-2eps^2)/(81-17eps+30eps^2(1-eps)).  For tests
 * and docs. */
double gm_cumulants_a2_smooth(double eps);

#endif
