/* Beyond the first Sonine approximation: the second translational trial
 * function of the diffusive perturbation (docs/theory.md, section 2b).
 *
 * The tagged-particle operator of species k (collisions with Maxwellian
 * partners, Maxwellian spins, plus the anti-drag (xi/2) c.grad of the
 * reduced HCS frame) is projected on
 *     psi_1 = v,   psi_2 = v (v^2 / (2 theta_k) - 5/2),   theta_k = T_k / m_k;
 * M_ab = <psi_a . L psi_b> over the Maxwellian of species k.  The Galerkin
 * solution gives D_2 / D_1 = 1 / (1 - M_12 M_21 / (M_11 M_22)), D_1 the
 * paper's T tau_v / m.  The collision integrals are evaluated by product
 * quadrature rules that are exact for the polynomial parts (Gauss-Hermite
 * in the centre-of-velocity and spin variables, Gauss-Legendre times the
 * trapezoid rule over the contact vector) and 24-point Gauss-Legendre in
 * |u|; they agree with a Monte-Carlo average of the collision rule and give
 * the classical 57/56 for elastic smooth spheres (tests/unit/test_sonine2.c). */
#ifndef GM_SONINE2_H
#define GM_SONINE2_H

#include <stddef.h>

#include "mixture.h"

typedef struct gm_sonine2 {
    double m[4];   /* M_11, M_12, M_21, M_22 including the anti-drag */
    double factor; /* D_2 / D_1; 1 when the projection is not usable */
    int usable;    /* 0 when M_11 M_22 <= 0 or the factor is not in (0, 2) */
} gm_sonine2;

/* The collision part of M_ab for species k against partners of species i
 * (per unit volume of partners: with the factor n_i sigma_ki^2 g2_ki). */
void gm_sonine2_pair(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                     const double *T_rot, double M[4]);

/* The whole projection for species k; gamma = 1 / tau_v of the paper, which
 * fixes the anti-drag xi/2 = 1/tau_ad - gamma (0 in a gas that does not
 * cool). */
void gm_sonine2_eval(const gm_mixture *mix, size_t k, const double *T_tr, const double *T_rot,
                     double gamma, gm_sonine2 *out);

#endif
