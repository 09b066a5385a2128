/* The model-error estimate from the calibration map (calibration.h). */
#include "calibration.h"

#include <math.h>

#include "cooling.h"
#include "extended.h"
#include "transport.h"

void gm_calibration_groups(const gm_mixture *mix, size_t k, const double *T_tr, const double *T_rot,
                           int superstat, double hcs_shift, double groups[GM_CAL_GROUPS])
{
    size_t n = mix->n;
    double w_sum = 0, eps = 0, beta = 0, lm = 0, ls = 0, lT = 0;
    for (size_t i = 0; i < n; i++) {
        size_t p = k * n + i;
        double w = gm_collision_frequency(mix, k, i, T_tr);
        if (!(w > 0))
            continue;
        w_sum += w;
        eps += w * mix->eps[p];
        beta += w * mix->beta[p];
        lm += w * log(mix->mass[k] / mix->mass[i]);
        ls += w * log(mix->diameter[k] / mix->diameter[i]);
        lT += w * log(T_tr[k] / T_tr[i]);
    }
    if (!(w_sum > 0))
        w_sum = 1; /* no partner collides: every group of the pairs is 0 */
    groups[0] = eps / w_sum;
    groups[1] = beta / w_sum;
    groups[2] = lm / w_sum;
    groups[3] = ls / w_sum;
    groups[4] = mix->inertia[k];
    groups[5] = mix->packing_fraction;
    groups[6] = mix->density[k] / mix->total_density;
    double tau_v = gm_tau_v(mix, k, T_tr, T_rot);
    gm_precession pr;
    gm_precession_eval(mix, k, T_tr, T_rot, 0.0, tau_v, &pr);
    groups[7] = log1p(pr.kappa * pr.omega0 * tau_v);
    groups[8] = lT / w_sum;
    groups[9] = superstat ? 1.0 : 0.0;
    groups[10] = log(1e-3 + hcs_shift);
}

size_t gm_calibration_rows(void) { return gm_cal_table_rows; }

/* The kernel sums of quantity q over the rows that have it, weighted
 * relative to the nearest of them (d2s: every row's squared distance). */
static void nearest_with(int m, int q, const float *d2s, size_t rows, float inv, float reach,
                         double *sw, double *sy, double *syy, double *n_eff)
{
    float d2_min = INFINITY;
    for (size_t r = 0; r < rows; r++)
        if (!isnan(gm_cal_table[r].log_dev[m][q]) && d2s[r] < d2_min)
            d2_min = d2s[r];
    double w_all = 0, w2_all = 0;
    for (size_t r = 0; r < rows && isfinite(d2_min); r++) {
        float y = gm_cal_table[r].log_dev[m][q];
        if (isnan(y) || d2s[r] > d2_min + reach)
            continue;
        double w = expf(-(d2s[r] - d2_min) * inv);
        *sw += w;
        *sy += w * y;
        *syy += w * (double)y * y;
        w_all += w;
        w2_all += w * w;
    }
    *n_eff = w2_all > 0 ? w_all * w_all / w2_all : 0;
}

void gm_calibration_estimate(int model, const double groups[GM_CAL_GROUPS], gm_cal_estimate *out)
{
    int m = model == 1 ? 1 : 0;
    double h = gm_cal_bandwidth[m];
    double sw[GM_CAL_QUANTITIES] = {0}, sy[GM_CAL_QUANTITIES] = {0}, syy[GM_CAL_QUANTITIES] = {0};
    double w_all = 0, w2_all = 0;
    /* the paper model's distance leaves out the closure group */
    int ng = m == 1 ? GM_CAL_GROUPS : GM_CAL_GROUPS_PAPER;
    double z[GM_CAL_GROUPS];
    for (int g = 0; g < GM_CAL_GROUPS; g++)
        z[g] = groups[g] / gm_cal_scale[g];
    /* Two passes: every squared distance first (a plain loop the compiler
     * vectorises), then the weights of the rows within exp(-14) of the
     * nearest (farther rows change the averages by less than 1e-6 each;
     * skipping their exp is most of the cost).  Weights are relative to the
     * nearest row, so a far extrapolation does not underflow. */
    float zf[GM_CAL_GROUPS];
    for (int g = 0; g < GM_CAL_GROUPS; g++)
        zf[g] = (float)z[g];
    float d2s[GM_CAL_MAX_ROWS];
    size_t rows = gm_cal_table_rows < GM_CAL_MAX_ROWS ? gm_cal_table_rows : GM_CAL_MAX_ROWS;
    float d2_min = INFINITY;
    size_t r0 = 0;
    /* Eight rows at a time, their sums side by side: each row's sum is the
     * same chain of operations in the same order as one row alone (below),
     * but eight chains keep the adder busy where one waits on itself. */
    for (; r0 + 8 <= rows; r0 += 8) {
        /* eight named sums, so that they stay in registers */
        float a0 = 0, a1 = 0, a2 = 0, a3 = 0, a4 = 0, a5 = 0, a6 = 0, a7 = 0, u;
        const float *x0 = gm_cal_table[r0].groups, *x1 = gm_cal_table[r0 + 1].groups,
                    *x2 = gm_cal_table[r0 + 2].groups, *x3 = gm_cal_table[r0 + 3].groups,
                    *x4 = gm_cal_table[r0 + 4].groups, *x5 = gm_cal_table[r0 + 5].groups,
                    *x6 = gm_cal_table[r0 + 6].groups, *x7 = gm_cal_table[r0 + 7].groups;
        for (int g = 0; g < ng; g++) {
            float zg = zf[g];
            u = zg - x0[g];
            a0 += u * u;
            u = zg - x1[g];
            a1 += u * u;
            u = zg - x2[g];
            a2 += u * u;
            u = zg - x3[g];
            a3 += u * u;
            u = zg - x4[g];
            a4 += u * u;
            u = zg - x5[g];
            a5 += u * u;
            u = zg - x6[g];
            a6 += u * u;
            u = zg - x7[g];
            a7 += u * u;
        }
        const float d8[8] = {a0, a1, a2, a3, a4, a5, a6, a7};
        for (int i = 0; i < 8; i++) {
            d2s[r0 + (size_t)i] = d8[i];
            d2_min = d8[i] < d2_min ? d8[i] : d2_min;
        }
    }
    for (size_t r = r0; r < rows; r++) {
        const float *x = gm_cal_table[r].groups; /* the table holds scaled groups */
        float d2 = 0;
        for (int g = 0; g < ng; g++)
            d2 += (zf[g] - x[g]) * (zf[g] - x[g]);
        d2s[r] = d2;
        d2_min = d2 < d2_min ? d2 : d2_min;
    }
    float limit = d2_min + (float)(28.0 * h * h), inv = (float)(0.5 / (h * h));
    for (size_t r = 0; r < rows && h > 0; r++) {
        if (d2s[r] > limit)
            continue;
        double w = expf(-(d2s[r] - d2_min) * inv);
        w_all += w;
        w2_all += w * w;
        const float *ys = gm_cal_table[r].log_dev[m];
        for (int q = 0; q < GM_CAL_QUANTITIES; q++) {
            if (isnan(ys[q]))
                continue;
            sw[q] += w;
            sy[q] += w * ys[q];
            syy[q] += w * (double)ys[q] * ys[q];
        }
    }
    out->available = 0;
    out->neighbours = w2_all > 0 ? w_all * w_all / w2_all : 0;
    double n_eff_q[GM_CAL_QUANTITIES];
    for (int q = 0; q < GM_CAL_QUANTITIES; q++) {
        n_eff_q[q] = out->neighbours;
        /* far from the map, the rows near enough may all lack this quantity
         * (a D the simulation could not integrate): then the weights are
         * taken relative to the nearest row that has it */
        if (!(sw[q] > 1e-300) && h > 0)
            nearest_with(m, q, d2s, rows, inv, 28.0f * (float)(h * h), &sw[q], &sy[q], &syy[q],
                         &n_eff_q[q]);
    }
    for (int q = 0; q < GM_CAL_QUANTITIES; q++) {
        if (!(sw[q] > 1e-300)) {
            out->value[q] = NAN;
            out->uncertainty[q] = NAN;
            continue;
        }
        double mean = sy[q] / sw[q];
        double var = syy[q] / sw[q] - mean * mean;
        double n_eff = n_eff_q[q];
        double s2 =
            ((var > 0 ? var : 0) * n_eff + gm_cal_loo_rms[m] * gm_cal_loo_rms[m]) / (n_eff + 1.0);
        double sd = sqrt(s2);
        double value = exp(mean) - GM_CAL_FLOOR;
        out->value[q] = value > 0 ? value : 0;
        out->uncertainty[q] = exp(mean + sd) - GM_CAL_FLOOR - out->value[q];
        out->available = 1;
    }
}
