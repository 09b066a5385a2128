/* tau_v and D.  1/tau_v,ki itself (eq. tauvconst) is computed in cooling.c,
 * beside xi_ki^tr, whose loss terms it shares.  eq. tauvconst is used rather
 * than tau_ad^-1 - xi/2 (eq. tauadxi): both are equal, but the first is a
 * sum of positive terms, so it keeps full relative precision where xi_ki is
 * a small difference of large terms. */
#include "transport.h"

#include <math.h>

#include "collision.h"

double gm_tau_v_ad_inv_pair(const gm_mixture *mix, size_t k, size_t i, const double *T_tr)
{
    size_t p = k * mix->n + i;
    double q = mix->q_red[p];
    double bracket = 1.0 + mix->eps[p] + q * (1.0 + mix->beta[p]) / (1.0 + q);
    return mix->m_red[p] / mix->mass[k] * gm_collision_frequency(mix, k, i, T_tr) * bracket;
}

double gm_tau_v(const gm_mixture *mix, size_t k, const double *T_tr, const double *T_rot)
{
    double s = 0.0;
    for (size_t i = 0; i < mix->n; i++)
        s += gm_tau_v_inv_pair(mix, k, i, T_tr, T_rot);
    return 1.0 / s;
}

double gm_diffusion(const gm_mixture *mix, size_t k, const double *T_tr, const double *T_rot)
{
    return T_tr[k] * gm_tau_v(mix, k, T_tr, T_rot) / mix->mass[k];
}
