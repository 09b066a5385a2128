/* The collision frequency of a pair of species, the factor every rate of
 * the kinetic theory shares (the cooling rates and the velocity
 * correlation times alike).  Its own header so that cooling and transport
 * both use it without including each other. */
#ifndef GM_COLLISION_H
#define GM_COLLISION_H

#include <math.h>
#include <stddef.h>

#include "mixture.h"

/* nu_ki = (4 sqrt(2 pi)/3) n_i sigma_ki^2 g2_ki sqrt(T_k/m_k + T_i/m_i);
 * mix->nu_coef holds all but the square root. */
static inline double gm_collision_frequency(const gm_mixture *mix, size_t k, size_t i,
                                            const double *T_tr)
{
    double v = T_tr[k] / mix->mass[k] + T_tr[i] / mix->mass[i];
    return mix->nu_coef[k * mix->n + i] * sqrt(v);
}

#endif
