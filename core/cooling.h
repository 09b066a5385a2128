/* Collision frequencies and cooling rates (the paper's eqs. xitr, xirot,
 * after Santos, Kremer & Garzo 2010), and their Jacobian with respect to the
 * logarithms of the temperatures.
 *
 * Temperatures are passed as two arrays of length n: T_tr[k] and T_rot[k].
 * T_rot[k] is read only for species with mix->rotates[k]; a species that
 * does not rotate has no rotational energy and every term T^rot/(m q) of it
 * is absent.  The mixture must be prepared. */
#ifndef GM_COOLING_H
#define GM_COOLING_H

#include <stddef.h>

#include "collision.h" /* gm_collision_frequency */
#include "mixture.h"

/* xi_ki^tr and xi_ki^rot (0 when k does not rotate). */
double gm_cooling_rate_tr_pair(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                               const double *T_rot);
double gm_cooling_rate_rot_pair(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                                const double *T_rot);

/* Species totals xi_k^tr = sum_i xi_ki^tr, xi_k^rot = sum_i xi_ki^rot
 * (xi_rot[k] = 0 for a species that does not rotate).  When mag_tr / mag_rot
 * are non-NULL they receive the sum of the absolute values of every term that
 * went into each rate: |xi| / mag is the fraction that survived cancellation,
 * so DBL_EPSILON * mag / |xi| bounds the relative round-off of xi. */
void gm_cooling_rates(const gm_mixture *mix, const double *T_tr, const double *T_rot, double *xi_tr,
                      double *xi_rot, double *mag_tr, double *mag_rot);

/* The same, plus tau_v_inv[k] = 1/tau_v,k = sum_i 1/tau_v,ki (eq. tausum)
 * from the same pass over the pairs (NULL: not wanted). */
void gm_cooling_rates_tau(const gm_mixture *mix, const double *T_tr, const double *T_rot,
                          double *xi_tr, double *xi_rot, double *mag_tr, double *mag_rot,
                          double *tau_v_inv);

/* The rates as above plus their Jacobian with respect to the log
 * temperatures: jac is 2n x 2n row-major; row r < n is xi_tr[r], row n + r is
 * xi_rot[r]; column c < n is ln T_tr[c], column n + c is ln T_rot[c].  Rows
 * and columns of species that do not rotate are zero. */
void gm_cooling_jacobian(const gm_mixture *mix, const double *T_tr, const double *T_rot,
                         double *xi_tr, double *xi_rot, double *mag_tr, double *mag_rot,
                         double *jac);

/* 1 when no collision of the mixture dissipates energy: every pair has
 * eps = 1 and either beta = +-1 or (prepared mixture) eta = 0, i.e. a partner
 * without moment of inertia.  The HCS then is equilibrium and xi = 0. */
int gm_mixture_conserves_energy(const gm_mixture *mix);

#endif
