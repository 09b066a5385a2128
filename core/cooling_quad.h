/* The cooling rates in quadruple precision (__float128, 113-bit mantissa),
 * written so that the cancellations of the double-precision form vanish.
 *
 * Where the HCS problem is ill-conditioned (near-elastic nearly smooth
 * particles, tiny moments of inertia, heavy tracers) the residual of the
 * double-precision rates is noise at the 1e-16 level of their terms, and
 * that noise, times the condition of the problem, is the error of the
 * answer.  The HCS solver then refines its solution with residuals from
 * here (hcs.c).  Besides the precision, the form is rearranged (cooling.c
 * has the paper's form):
 *
 *   xi_ki^tr  = nu/(m_k T_k) { alpha/M [2 m_k (T_k - T_i) + (1-eps)(m_k T_i + m_i T_k)]
 *               + eta [(1-beta) T_k - b (w_i (R'_k - T_k) + w_k (R'_i - T_k)
 *                                        + q_ki (m_k/M)(T_i - T_k))] }
 *   xi_ki^rot = nu b w_i / R'_k { [(1-beta) R'_k + q_ki (2 R'_k - (1+beta) T_k)
 *                                 - (1+beta) q_ki (m_k/M)(T_i - T_k)] / (1 + q_ki)
 *                                + b w_k (R'_k - R'_i) }
 *
 * with T = T^tr, R' = T^rot, M = m_k + m_i, b = (1+beta)/(1+q_ki),
 * w_i = m_i q_i/(q_k m_k + q_i m_i), w_k = 1 - w_i.  (1 - eps) and (1 - beta)
 * are exact, and the constants 2 - b and eta/(m_k q_k) = b w_i appear in forms
 * without subtraction, so q = 1e-30 costs no digits (in the paper's form
 * 2 - 2/(1 + q) cancels to nothing).  Derived from the forms in cooling.c by
 * writing every temperature as T_k plus a difference; checked against them
 * in tests/unit/test_cooling.c. */
#ifndef GM_COOLING_QUAD_H
#define GM_COOLING_QUAD_H

#include <stddef.h>

#include "mixture.h"

typedef __float128 gm_quad;

typedef struct gm_quad_pairs gm_quad_pairs;

/* Pair constants of the prepared mixture mix in quadruple precision, from
 * its input doubles (taken as exact).  With exact_g2 the contact values are
 * recomputed from the inputs (PY or dilute); without, mix->g2 is used (the
 * artificial mixtures of a continuation path).  NULL when out of memory. */
gm_quad_pairs *gm_quad_pairs_alloc(const gm_mixture *mix, int exact_g2);
void gm_quad_pairs_free(gm_quad_pairs *qp);

/* Rates xi_tr[k], xi_rot[k] (0 where k does not rotate) at the temperatures
 * T_tr, T_rot (T_rot read where k rotates); mag_tr / mag_rot (may be NULL)
 * receive the sums of |terms| of the paper's form (the scale the solver
 * measures residuals against), err_tr / err_rot (may be NULL) those of the
 * form above (the scale of this evaluation's rounding: 2^-113 times a small
 * multiple of it bounds the error).  jac (may be NULL): the Jacobian with
 * respect to the log temperatures in the layout of gm_cooling_jacobian, in
 * double precision but from the quadruple-precision pair rates. */
void gm_cooling_rates_quad(const gm_quad_pairs *qp, const gm_quad *T_tr, const gm_quad *T_rot,
                           gm_quad *xi_tr, gm_quad *xi_rot, double *mag_tr, double *mag_rot,
                           double *err_tr, double *err_rot, double *jac);

/* Square root and exponential of quadruple-precision numbers (Newton steps
 * from the double values; no libquadmath needed).  gm_quad_exp is accurate
 * for |x| <= 1e-3 to full precision and otherwise to about 1e-16 (it serves
 * small corrections). */
gm_quad gm_quad_sqrt(gm_quad v);
gm_quad gm_quad_exp_small(gm_quad x);

#endif
