/* Cooling rates, eqs. xitr and xirot of the paper, written per pair (k, i)
 * so that per-pair restitution works unchanged.  With
 *     V = T_k^tr/m_k + T_i^tr/m_i,   R_k = T_k^rot/(m_k q_k),   W = R_k + R_i,
 *     xi_ki^tr  = nu_ki [ 2(alpha+eta)/m_k - (alpha^2+eta^2) V/(m_k T_k^tr)
 *                         - eta^2 W/(m_k T_k^tr) ]
 *     xi_ki^rot = nu_ki eta/(m_k q_k) [ 2 - eta (V + W)/T_k^rot ]
 * which is the paper's form with the common factor distributed, so that each
 * bracket term is a ratio of like quantities and nothing overflows for mass
 * ratios of 1e6 and more. */
#include "cooling.h"
#include "limits.h"
#include "transport.h"

#include <math.h>
#include <string.h>

/* R_k = T_rot/(m q): rotational "energy per mass" of a rotating species; 0
 * otherwise, so that absent rotational terms drop out. */
static inline double rot_term(const gm_mixture *mix, const double *T_rot, size_t k)
{
    return mix->rotates[k] ? T_rot[k] / (mix->mass[k] * mix->inertia[k]) : 0.0;
}

/* One pair's translational rate, with the magnitude of its terms in *mag and
 * its loss part (the bracket terms quadratic in the impulses) in *loss.  The
 * loss part is 2/tau_v,ki (eq. tauvconst: tau_v^-1 = tau_ad^-1 - xi/2, and
 * tau_ad^-1 is half the gain term), which is why tau_v lives here too. */
static double tr_pair_terms(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                            const double *T_rot, double *mag, double *loss)
{
    size_t p = k * mix->n + i;
    double mk = mix->mass[k], Tk = T_tr[k];
    double V = Tk / mk + T_tr[i] / mix->mass[i];
    double W = rot_term(mix, T_rot, k) + rot_term(mix, T_rot, i);
    double nu = mix->nu_coef[p] * sqrt(V);
    double a = mix->alpha[p], e = mix->eta[p];
    double gain = 2.0 * (a + e) / mk;
    double loss_tr = (a * a + e * e) * (V / (mk * Tk));
    double loss_rot = e * e * (W / (mk * Tk));
    if (mag)
        *mag = nu * (gain + loss_tr + loss_rot);
    if (loss)
        *loss = nu * (loss_tr + loss_rot);
    return nu * (gain - loss_tr - loss_rot);
}

static double tr_pair(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                      const double *T_rot, double *mag)
{
    return tr_pair_terms(mix, k, i, T_tr, T_rot, mag, NULL);
}

static double rot_pair(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                       const double *T_rot, double *mag)
{
    size_t p = k * mix->n + i;
    double e = mix->eta[p];
    if (!mix->rotates[k] || e == 0.0) {
        if (mag)
            *mag = 0.0;
        return 0.0;
    }
    double V = T_tr[k] / mix->mass[k] + T_tr[i] / mix->mass[i];
    double W = rot_term(mix, T_rot, k) + rot_term(mix, T_rot, i);
    double nu = mix->nu_coef[p] * sqrt(V);
    double pre = nu * e / (mix->mass[k] * mix->inertia[k]);
    double loss = e * ((V + W) / T_rot[k]);
    if (mag)
        *mag = pre * (2.0 + loss);
    return pre * (2.0 - loss);
}

double gm_cooling_rate_tr_pair(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                               const double *T_rot)
{
    return tr_pair(mix, k, i, T_tr, T_rot, NULL);
}

double gm_cooling_rate_rot_pair(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                                const double *T_rot)
{
    return rot_pair(mix, k, i, T_tr, T_rot, NULL);
}

double gm_tau_v_inv_pair(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                         const double *T_rot)
{
    if (mix->nu_coef[k * mix->n + i] == 0.0)
        return 0.0;
    double loss;
    tr_pair_terms(mix, k, i, T_tr, T_rot, NULL, &loss);
    return 0.5 * loss;
}

/* The hot loop of every numerical path (the ODE right-hand side calls it
 * once per stage), so the per-species quotients are formed once, outside
 * the pair loop, and each pair's nu (one sqrt) serves both rates.  The
 * expressions are those of tr_pair_terms and rot_pair. */
void gm_cooling_rates_tau(const gm_mixture *mix, const double *T_tr, const double *T_rot,
                          double *xi_tr, double *xi_rot, double *mag_tr, double *mag_rot,
                          double *tau_v_inv)
{
    size_t n = mix->n;
    double tm[GM_MAX_SPECIES], R[GM_MAX_SPECIES], inv_mT[GM_MAX_SPECIES];
    for (size_t k = 0; k < n; k++) {
        tm[k] = T_tr[k] / mix->mass[k];
        R[k] = rot_term(mix, T_rot, k);
        inv_mT[k] = 1.0 / (mix->mass[k] * T_tr[k]);
    }
    for (size_t k = 0; k < n; k++) {
        double s_tr = 0, s_rot = 0, m_tr = 0, m_rot = 0, s_loss = 0;
        double inv_m = 1.0 / mix->mass[k];
        int rot = mix->rotates[k];
        double inv_mq = rot ? 1.0 / (mix->mass[k] * mix->inertia[k]) : 0.0;
        double inv_Tr = rot ? 1.0 / T_rot[k] : 0.0;
        for (size_t i = 0; i < n; i++) {
            size_t p = k * n + i;
            if (mix->nu_coef[p] == 0.0)
                continue; /* partner i has no density: no collisions */
            double V = tm[k] + tm[i], W = R[k] + R[i];
            double nu = mix->nu_coef[p] * sqrt(V);
            double a = mix->alpha[p], e = mix->eta[p];
            double gain = 2.0 * (a + e) * inv_m;
            double loss = ((a * a + e * e) * V + e * e * W) * inv_mT[k];
            s_tr += nu * (gain - loss);
            m_tr += nu * (gain + loss);
            s_loss += nu * loss;
            if (rot && e != 0.0) {
                double pre = nu * e * inv_mq;
                double lr = e * (V + W) * inv_Tr;
                s_rot += pre * (2.0 - lr);
                m_rot += pre * (2.0 + lr);
            }
        }
        xi_tr[k] = s_tr;
        xi_rot[k] = s_rot;
        if (mag_tr)
            mag_tr[k] = m_tr;
        if (mag_rot)
            mag_rot[k] = m_rot;
        if (tau_v_inv)
            tau_v_inv[k] = 0.5 * s_loss;
    }
}

void gm_cooling_rates(const gm_mixture *mix, const double *T_tr, const double *T_rot, double *xi_tr,
                      double *xi_rot, double *mag_tr, double *mag_rot)
{
    gm_cooling_rates_tau(mix, T_tr, T_rot, xi_tr, xi_rot, mag_tr, mag_rot, NULL);
}

/* The derivatives are those of the closed forms above with respect to
 * a = ln T^tr and r = ln T^rot of both partners (derived by hand and checked
 * against central differences in tests/unit/test_cooling.c).  With
 * tk = T_k/m_k, ti = T_i/m_i and s = nu_ki:
 *   d xi^tr/da_k = xi^tr tk/(2V) + s [(alpha^2+eta^2) ti + eta^2 W]/(m_k T_k)
 *   d xi^tr/da_i = xi^tr ti/(2V) - s (alpha^2+eta^2) ti/(m_k T_k)
 *   d xi^tr/dr_j = - s eta^2 R_j/(m_k T_k)                      (j = k, i)
 *   d xi^rot/da_j = xi^rot tj/(2V) - s eta^2 tj/(m_k q_k T_k^rot)
 *   d xi^rot/dr_k = - s eta^2 (R_k - V - W)/(m_k q_k T_k^rot)
 *   d xi^rot/dr_i = - s eta^2 R_i/(m_k q_k T_k^rot)
 * For i = k both partners' derivatives land in the same column and add. */
void gm_cooling_jacobian(const gm_mixture *mix, const double *T_tr, const double *T_rot,
                         double *xi_tr, double *xi_rot, double *mag_tr, double *mag_rot,
                         double *jac)
{
    size_t n = mix->n, w = 2 * n;
    memset(jac, 0, w * w * sizeof *jac);
    for (size_t k = 0; k < n; k++) {
        double s_tr = 0, s_rot = 0, m_tr = 0, m_rot = 0;
        double *row_tr = jac + k * w, *row_rot = jac + (n + k) * w;
        double mk = mix->mass[k], Tk = T_tr[k];
        double Rk = rot_term(mix, T_rot, k);
        for (size_t i = 0; i < n; i++) {
            size_t p = k * n + i;
            if (mix->nu_coef[p] == 0.0)
                continue;
            double tk = Tk / mk, ti = T_tr[i] / mix->mass[i];
            double V = tk + ti;
            double Ri = rot_term(mix, T_rot, i);
            double W = Rk + Ri;
            double nu = mix->nu_coef[p] * sqrt(V);
            double a = mix->alpha[p], e = mix->eta[p];
            double ae2 = a * a + e * e, e2 = e * e;

            double mt, mr;
            double x_tr = tr_pair(mix, k, i, T_tr, T_rot, &mt);
            s_tr += x_tr;
            m_tr += mt;
            double inv_mT = 1.0 / (mk * Tk);
            row_tr[k] += x_tr * tk / (2 * V) + nu * (ae2 * ti + e2 * W) * inv_mT;
            row_tr[i] += x_tr * ti / (2 * V) - nu * ae2 * ti * inv_mT;
            if (mix->rotates[k])
                row_tr[n + k] += -nu * e2 * Rk * inv_mT;
            if (mix->rotates[i])
                row_tr[n + i] += -nu * e2 * Ri * inv_mT;

            if (mix->rotates[k] && e != 0.0) {
                double x_rot = rot_pair(mix, k, i, T_tr, T_rot, &mr);
                s_rot += x_rot;
                m_rot += mr;
                double c = nu * e2 / (mk * mix->inertia[k] * T_rot[k]);
                row_rot[k] += x_rot * tk / (2 * V) - c * tk;
                row_rot[i] += x_rot * ti / (2 * V) - c * ti;
                row_rot[n + k] += -c * (Rk - V - W);
                if (mix->rotates[i])
                    row_rot[n + i] += -c * Ri;
            }
        }
        xi_tr[k] = s_tr;
        xi_rot[k] = s_rot;
        if (mag_tr)
            mag_tr[k] = m_tr;
        if (mag_rot)
            mag_rot[k] = m_rot;
    }
}

int gm_mixture_conserves_energy(const gm_mixture *mix)
{
    for (size_t p = 0; p < mix->n * mix->n; p++) {
        if (mix->eps[p] != 1.0)
            return 0;
        /* eta = 0 (q_ki = 0: a partner without moment of inertia) means no
         * tangential impulse, so no tangential loss whatever beta is */
        if (mix->beta[p] != 1.0 && mix->beta[p] != -1.0 && !(mix->prepared && mix->eta[p] == 0.0))
            return 0;
    }
    return 1;
}
