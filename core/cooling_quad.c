/* Cooling rates in quadruple precision without cancellation: see
 * cooling_quad.h for the form and why. */
#include "cooling_quad.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* pi as the sum of three doubles (159 bits; exact in __float128 to its
 * rounding), written without the Q suffix so that every C tool reads it */
static gm_quad pi_q(void)
{
    return (gm_quad)0x1.921fb54442d18p+1 + (gm_quad)0x1.1a62633145c07p-53 +
           (gm_quad)-0x1.f1976b7ed8fbcp-109;
}

static inline gm_quad fabsq_(gm_quad v) { return v < 0 ? -v : v; }

typedef struct pair_q {
    gm_quad nu_coef; /* (4 sqrt(2 pi)/3) n_i sigma_ki^2 g2_ki */
    gm_quad alpha_M; /* alpha / M */
    gm_quad eta, b, w_i, w_k, q, mk_M;
    gm_quad one_m_eps, one_m_beta, one_p_beta, inv_1pq;
    double alpha_d, eta_d; /* for the magnitudes and the Jacobian */
} pair_q;

struct gm_quad_pairs {
    const gm_mixture *mix;
    size_t n;
    pair_q *p;
};

gm_quad gm_quad_sqrt(gm_quad v)
{
    if (!(v > 0))
        return 0;
    gm_quad s = (gm_quad)sqrt((double)v);
    s = (s + v / s) / 2; /* each Newton step doubles the bits: 53 -> 106 -> 113 */
    s = (s + v / s) / 2;
    return s;
}

gm_quad gm_quad_exp_small(gm_quad x)
{
    if (!(fabs((double)x) <= 1e-3))
        return (gm_quad)exp((double)x);
    gm_quad sum = 1, term = 1;
    for (int k = 1; k <= 14; k++) { /* (1e-3)^15 / 15! < 1e-57 */
        term *= x / k;
        sum += term;
    }
    return sum;
}

gm_quad_pairs *gm_quad_pairs_alloc(const gm_mixture *mix, int exact_g2)
{
    size_t n = mix->n;
    gm_quad_pairs *qp = calloc(1, sizeof *qp);
    if (qp == NULL)
        return NULL;
    qp->p = calloc(n * n, sizeof *qp->p);
    if (qp->p == NULL) {
        free(qp);
        return NULL;
    }
    qp->mix = mix;
    qp->n = n;
    gm_quad sum2 = 0, sum3 = 0;
    for (size_t j = 0; j < n; j++) {
        gm_quad d = mix->diameter[j];
        sum2 += (gm_quad)mix->density[j] * d * d;
        sum3 += (gm_quad)mix->density[j] * d * d * d;
    }
    gm_quad pi = pi_q(), phi = pi / 6 * sum3, one_minus = 1 - phi;
    gm_quad nu_prefactor = 4 * gm_quad_sqrt(2 * pi) / 3; /* nu = this n_i sigma^2 g2 sqrt(V) */
    for (size_t k = 0; k < n; k++) {
        for (size_t i = 0; i < n; i++) {
            size_t p = k * n + i;
            pair_q *c = &qp->p[p];
            gm_quad mk = mix->mass[k], mi = mix->mass[i], M = mk + mi;
            gm_quad qk = mix->inertia[k], qi = mix->inertia[i];
            gm_quad m_red = mk / M * mi;
            gm_quad q = 0, w_i = 0, w_k = 0;
            if (mix->inertia[k] > 0 && mix->inertia[i] > 0) {
                gm_quad den = qk * mk + qi * mi;
                w_i = mi * qi / den;
                w_k = mk * qk / den;
                q = qk * qi * M / den;
            }
            gm_quad eps = mix->eps[p], beta = mix->beta[p];
            gm_quad sig = ((gm_quad)mix->diameter[k] + mix->diameter[i]) / 2;
            gm_quad g2 = mix->g2[p];
            if (exact_g2)
                g2 = mix->pair_correlation == GM_G2_DILUTE
                         ? 1
                         : 1 / one_minus + (gm_quad)mix->diameter[k] * mix->diameter[i] * pi *
                                               sum2 / (4 * sig * one_minus * one_minus);
            c->nu_coef = nu_prefactor * mix->density[i] * sig * sig * g2;
            c->one_m_eps = 1 - eps;
            c->one_m_beta = 1 - beta;
            c->one_p_beta = 1 + beta;
            c->inv_1pq = 1 / (1 + q);
            c->b = c->one_p_beta * c->inv_1pq;
            c->q = q;
            c->w_i = w_i;
            c->w_k = w_k;
            c->mk_M = mk / M;
            c->alpha_M = m_red * (1 + eps) / M;
            c->eta = m_red * q * c->b;
            c->alpha_d = (double)(m_red * (1 + eps));
            c->eta_d = (double)c->eta;
        }
    }
    return qp;
}

void gm_quad_pairs_free(gm_quad_pairs *qp)
{
    if (qp == NULL)
        return;
    free(qp->p);
    free(qp);
}

void gm_cooling_rates_quad(const gm_quad_pairs *qp, const gm_quad *T_tr, const gm_quad *T_rot,
                           gm_quad *xi_tr, gm_quad *xi_rot, double *mag_tr, double *mag_rot,
                           double *err_tr, double *err_rot, double *jac)
{
    const gm_mixture *mix = qp->mix;
    size_t n = qp->n, w2 = 2 * n;
    if (jac)
        memset(jac, 0, w2 * w2 * sizeof *jac);
    for (size_t k = 0; k < n; k++) {
        gm_quad s_tr = 0, s_rot = 0, e_tr = 0, e_rot = 0;
        double m_tr = 0, m_rot = 0;
        gm_quad mk = mix->mass[k], Tk = T_tr[k];
        int rot_k = mix->rotates[k];
        gm_quad Rk = rot_k ? T_rot[k] : 0;
        double mkd = mix->mass[k], Tkd = (double)Tk;
        double Rkd = rot_k ? (double)T_rot[k] / (mkd * mix->inertia[k]) : 0.0;
        double *row_tr = jac ? jac + k * w2 : NULL, *row_rot = jac ? jac + (n + k) * w2 : NULL;
        for (size_t i = 0; i < n; i++) {
            const pair_q *c = &qp->p[k * n + i];
            if (c->nu_coef == 0)
                continue;
            gm_quad mi = mix->mass[i], Ti = T_tr[i];
            int rot_i = mix->rotates[i];
            gm_quad Ri = rot_i ? T_rot[i] : 0;
            gm_quad V = Tk / mk + Ti / mi;
            gm_quad nu = c->nu_coef * gm_quad_sqrt(V);
            gm_quad dTi = Ti - Tk;
            /* alpha part: 2 alpha T_k - alpha^2 V */
            gm_quad t1 = 2 * mk * (Tk - Ti), t2 = c->one_m_eps * (mk * Ti + mi * Tk);
            gm_quad br = c->alpha_M * (t1 + t2), bm = c->alpha_M * (fabsq_(t1) + t2);
            int tangential = c->eta != 0 && rot_k && rot_i;
            if (tangential) { /* eta part: 2 eta T_k - eta^2 (V + W) */
                gm_quad u1 = c->w_i * (Rk - Tk), u2 = c->w_k * (Ri - Tk), u3 = c->q * c->mk_M * dTi;
                br += c->eta * (c->one_m_beta * Tk - c->b * (u1 + u2 + u3));
                bm += c->eta * (c->one_m_beta * Tk + c->b * (fabsq_(u1) + fabsq_(u2) + fabsq_(u3)));
            }
            gm_quad x_tr = nu / (mk * Tk) * br;
            s_tr += x_tr;
            e_tr += nu / (mk * Tk) * bm;
            /* magnitudes and the Jacobian in double (see cooling.c) */
            double nud = (double)nu, a = c->alpha_d, e = c->eta_d;
            double tk = Tkd / mkd, ti = (double)Ti / mix->mass[i], Vd = tk + ti;
            double Rid = rot_i ? (double)T_rot[i] / (mix->mass[i] * mix->inertia[i]) : 0.0;
            double Wd = Rkd + Rid, ae2 = a * a + e * e, e2 = e * e;
            double inv_mT = 1.0 / (mkd * Tkd);
            m_tr += nud * (2.0 * (a + e) / mkd + (ae2 * Vd + e2 * Wd) * inv_mT);
            double xt = (double)x_tr;
            if (jac) {
                row_tr[k] += xt * tk / (2 * Vd) + nud * (ae2 * ti + e2 * Wd) * inv_mT;
                row_tr[i] += xt * ti / (2 * Vd) - nud * ae2 * ti * inv_mT;
                if (rot_k)
                    row_tr[n + k] += -nud * e2 * Rkd * inv_mT;
                if (rot_i)
                    row_tr[n + i] += -nud * e2 * Rid * inv_mT;
            }
            if (!(tangential && rot_k))
                continue;
            gm_quad v1 = c->one_m_beta * Rk, v2 = c->q * (2 * Rk - c->one_p_beta * Tk);
            gm_quad v3 = c->one_p_beta * c->q * c->mk_M * dTi, v4 = c->b * c->w_k * (Rk - Ri);
            gm_quad brot = (v1 + v2 - v3) * c->inv_1pq + v4;
            gm_quad x_rot = nu * c->b * c->w_i / Rk * brot;
            s_rot += x_rot;
            e_rot += nu * c->b * c->w_i / Rk *
                     ((v1 + c->q * (2 * Rk + c->one_p_beta * Tk) + fabsq_(v3)) * c->inv_1pq +
                      fabsq_(v4));
            double pre = nud * (double)(c->b * c->w_i); /* nu eta / (m_k q_k) */
            double Rtk = (double)Rk;
            m_rot += pre * (2.0 + e * (Vd + Wd) / Rtk);
            if (jac) {
                double xr = (double)x_rot;
                double cc = pre * e / Rtk; /* nu eta^2 / (m_k q_k T_k^rot) */
                row_rot[k] += xr * tk / (2 * Vd) - cc * tk;
                row_rot[i] += xr * ti / (2 * Vd) - cc * ti;
                row_rot[n + k] += cc * (Vd + Rid); /* -c (R_k - V - W) */
                if (rot_i)
                    row_rot[n + i] += -cc * Rid;
            }
        }
        xi_tr[k] = s_tr;
        xi_rot[k] = s_rot;
        if (mag_tr)
            mag_tr[k] = m_tr;
        if (mag_rot)
            mag_rot[k] = m_rot;
        if (err_tr)
            err_tr[k] = (double)e_tr;
        if (err_rot)
            err_rot[k] = (double)e_rot;
    }
}
