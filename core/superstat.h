/* The extended model's homogeneous cooling state as a mixture of
 * Maxwellians (docs/theory.md 6.9).
 *
 * Each species' distribution of velocity and spin is a superposition of
 * product Maxwellians M(v; theta_v) M(w; theta_w) whose two temperatures
 * are spread log-normally and correlated (or, where that family has no
 * root, coupled: GM_SUPERSTAT_COUPLED below):
 *
 *   f_k = int N(log theta_v, log theta_w; m1, m2, s1, s2, r) M(v) M(w),
 *
 * five parameters per rotating species (two for one that does not rotate).
 * The HCS fixes them by the exact balances of <x>, <y>, <x^2>, <y^2>, <xy>
 * (x, y the translational and rotational energies; <x> and <x^2> alone
 * without rotation): every production is a sum over pairs of components of
 * exact Maxwellian-pair integrals, and every moment decays at its HCS rate
 * (zeta for the energies, 2 zeta for their products).  The cumulants follow:
 * a20 = <x^2>/<x>^2 (15/4 -> 1) - 1 and so on.
 *
 * Why this form: where the spin's distribution has a heavy tail (spin_tail.h)
 * a Sonine polynomial cannot hold it, while a spread of temperatures can;
 * and a correlated spread makes a fast-spinning particle a fast-moving one,
 * which collides more often and so loses its spin sooner, the effect that
 * keeps the simulated fourth moments finite.  Near the Maxwellian it is the
 * first Sonine theory (a20 = exp(s1^2) - 1 ...).  What it cannot describe:
 * a negative cumulant (a mixture of Gaussians is never flatter than one),
 * and a11^2 > a20 a02 (the correlation of two temperatures is bounded; the
 * log-normal family stops earlier, at ln(1 + a11) = s1 s2, the coupled one
 * below reaches the bound); there it has no root.
 *
 * It is the served extended model's HCS wherever it has a root (with its own
 * drag and dephasing below); it was adopted after passing conditions fixed
 * before the held-out simulations that judged it were run (docs/theory.md
 * 6.9).
 * tools/superstat_hcs.c and `make superstat-check` run it.
 *
 * The log-normal is integrated by a GM_SUPERSTAT_NODES-point Gauss-Hermite
 * rule per direction (5: the temperature ratios of the paper's Fig. 1
 * mixture change by < 1e-4 relative from 5 to 7 nodes, by 1 % from 3 to 5).
 * The Maxwellian pair integrals are gm_cumulants_pair_maxwell's; over a
 * species pair they are exactly sqrt(S) times a polynomial in S, rho and the
 * two spin variances (S = T1/m1 + T2/m2, rho = T1/(m1 S)), whose
 * coefficients are fitted to 80 exact evaluations and checked on 20 more
 * (largest miss 1.6e-10 on Fig. 1; above GM_SUPERSTAT_FIT_CHECK it gives up). */
#ifndef GM_SUPERSTAT_H
#define GM_SUPERSTAT_H

#include <stddef.h>

#include "mixture.h"
#include "status.h"

#define GM_SUPERSTAT_NODES 5
/* A root: the balances (each relative to its time side) hold to this. */
#define GM_SUPERSTAT_TOLERANCE 1e-9
/* A root with a correlation |r| beyond this sits on the family's boundary
 * (the two temperatures one variable): not accepted. */
#define GM_SUPERSTAT_R_MAX 0.999
/* The two families of the joint spread (docs/theory.md 6.9).  LOGNORMAL:
 * (ln theta_v, ln theta_w) jointly normal, correlation r; it holds
 * ln(1 + a11) up to sqrt(ln(1 + a20) ln(1 + a02)).  COUPLED, tried where the
 * log-normal has no root: theta_w = T_w Y with Y log-normal of mean 1,
 * theta_v = T_v (1 - lam + lam Y) Y' with Y' an independent log-normal of
 * mean 1 and lam in [0, 1): a11 = lam a02, 1 + a20 = (1 + a20') (1 + lam^2
 * a02), so it holds a11 up to sqrt(a20 a02), the bound of any mixture of
 * product Maxwellians (Cauchy-Schwarz), but no negative a11. */
#define GM_SUPERSTAT_LOGNORMAL 0
#define GM_SUPERSTAT_COUPLED 1
/* A coupled root with lam beyond this has velocity temperatures near 0 at
 * small spins: the family's boundary, not accepted. */
#define GM_SUPERSTAT_LAM_MAX 0.999
/* The mixtures it is solved for: the solve costs n^3 (nodes)^4; the
 * calibration map that tested it has up to 3 species. */
#define GM_SUPERSTAT_MAX_SPECIES 4
/* The polynomial form of the pair integrals must reproduce the exact ones
 * to this (relative) on the check points, or the solve gives up. */
#define GM_SUPERSTAT_FIT_CHECK 1e-8

typedef struct gm_superstat_result {
    double cooling_rate; /* zeta of the state */
    double residual;     /* the balances' largest relative miss (2-norm) */
    double largest_r;    /* max |r| (lam, coupled) over the rotating species */
    int evaluations;     /* of the balances */
    double fit_check;    /* the pair integrals' polynomial form: largest relative miss */
    int family;          /* GM_SUPERSTAT_LOGNORMAL or GM_SUPERSTAT_COUPLED */
    /* per species: m1, s1, m2, s2, c in the scale of the returned
     * temperatures; the component at the standard normal nodes (z1, z2) has
     * LOGNORMAL: theta_v = e^{m1 + s1 z1}, theta_w = e^{m2 + s2 (r z1 +
     *            sqrt(1 - r^2) z2)}, c = r;
     * COUPLED:   theta_w = e^{m2 + s2 z2}, theta_v = e^{m1 + s1 z1}
     *            (1 - lam + lam e^{s2 z2 - s2^2/2}), c = lam;
     * m2, s2, c 0 without rotation (theta_v = e^{m1 + s1 z1}) */
    double param[GM_SUPERSTAT_MAX_SPECIES][5];
} gm_superstat_result;

/* Solves the HCS of mix (prepared; at most GM_SUPERSTAT_MAX_SPECIES
 * species) from the paper's HCS in T_tr, T_rot (T_tr[0] fixes the scale;
 * zeta_start its cooling rate): in the log-normal family, and where that
 * has no accepted root in the coupled one (res->family says which).  On GM_OK: T_tr, T_rot (the
 * state's temperatures), a20, a02, a11 (NaN for a02, a11 of a species that does not rotate), res.
 * GM_ENOCONV (arrays untouched, err says why): no root, a root on the boundary, or more species
 * than the limit.  GM_EBUDGET past deadline (> 0, gm_clock_seconds), GM_ENOMEM. */
int gm_superstat_hcs(const gm_mixture *mix, double deadline, double zeta_start, double *T_tr,
                     double *T_rot, double *a20, double *a02, double *a11, gm_superstat_result *res,
                     gm_error *err);

/* The adiabatic drag rate of species k in the state param (res->param of
 * gm_superstat_hcs): the first Sonine projection of self-diffusion with the
 * mixture of Maxwellians as the reference state, both for the particle and
 * its partners,
 *
 *   nu_k = sum_i A_ki <theta_c sqrt(theta_c/m_k + theta_d/m_i)> / <theta_c>
 *
 * (c over species k's components, d over species i's, A_ki the paper's
 * prefactor of the adiabatic drag of the pair, transport.h); for one
 * Maxwellian it is the paper's.  1/tau_v = nu_k - zeta/2 in the HCS. */
double gm_superstat_drag(const gm_mixture *mix, size_t k, int family,
                         const double param[GM_SUPERSTAT_MAX_SPECIES][5]);

/* The precession's dephased fraction of rotating species k in the state
 * param, averaged over the state's own joint distribution: each component
 * (theta_v, theta_w) precesses at kappa |w| with |w| Maxwellian at theta_w,
 * its velocity correlation weighted by theta_v,
 *
 *   p = sum_c w_c theta_v,c p(S / (kappa omega0_c)) / sum_c w_c theta_v,c,
 *
 * omega0_c = sqrt(2 theta_w,c / I_k), p() = gm_precession_dephased (S =
 * gamma + gamma_w, kappa as in extended.h).  For one Maxwellian it is the
 * served p. */
double gm_superstat_dephased(const gm_mixture *mix, size_t k, int family,
                             const double param[GM_SUPERSTAT_MAX_SPECIES][5], double S,
                             double kappa);

/* The components of species k's distribution in the state param: weight[c]
 * (summing to 1), the velocity temperature theta_v[c] and the spin
 * temperature theta_w[c] (NAN for a species that does not rotate) at each
 * of the GM_SUPERSTAT_COMPONENTS node pairs the balances were solved on, so
 * that a sampler draws exactly the state the closure describes (a component
 * by its weight, then a product Maxwellian at its two temperatures).
 * Returns the count, 0 when out of memory. */
#define GM_SUPERSTAT_COMPONENTS (GM_SUPERSTAT_NODES * GM_SUPERSTAT_NODES)
size_t gm_superstat_components(const gm_mixture *mix, size_t k, int family,
                               const double param[GM_SUPERSTAT_MAX_SPECIES][5], double *weight,
                               double *theta_v, double *theta_w);

#endif
