/* Speed against error of the tracer solve (core/tracer_hcs.h,
 * docs/theory.md 6.11): the heavy rough tracer (m = 100, sigma = 2, in a
 * gas m = 1, sigma = 1, n = 0.01 at eps = 0.9, beta = 0.5) in its own HCS,
 * at the served settings (a warm-up of 32 relaxation times per batch, one
 * between the chain's samples, Green-Kubo over 8 tau_v) and 256 to 8192
 * samples.
 *
 *   build/bench/tracer_cost      (make bench-tracer)
 *
 * Prints, tab-separated, per sample count: the wall time (median of 3
 * seeds), the candidate events, and for T_tr/T_gas, T_rot/T_tr, D and the
 * MSD at t = 1795 (10 tau0) the value of the first seed, its standard error
 * and its deviation from the simulation of the same HCS (granmix simulate,
 * 20000 particles x 4 replicas, seed 7, warm-up 12000 collisions per host
 * particle: T_tr/T_gas 3604.4, T_rot/T_tr 416.36, MSD 199010 +- 999; its D
 * is not measured there).  The statistical error falls as 1/sqrt(samples)
 * and the cost rises in proportion, above the fixed cost of the 16 batches'
 * warm-ups; the deviation stops falling where the bath's Maxwellian shape
 * (about 1 % on T_tr) is reached.  The machine is shared: read the ratios
 * within one run. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "core/msd.h"
#include "core/scene.h"
#include "core/tracer_hcs.h"

#include "bench/bench_time.h"

int main(void)
{
    gm_scene *s = gm_scene_alloc(2, 0);
    gm_error e;
    if (s == NULL)
        return 1;
    gm_mixture_set_species(s->mix, 0, 1, 1, 0.01, 0.4, &e);
    gm_mixture_set_species(s->mix, 1, 100, 2, 0, 0.4, &e);
    gm_mixture_set_restitution(s->mix, 0.9, 0.5, &e);
    s->want = 0; /* the paper's HCS: the start, the relaxation time, tau_v */
    if (gm_scene_solve(s, &e) != GM_OK) {
        fprintf(stderr, "%s\n", e.message);
        return 1;
    }
    double xi = s->cooling_rate, st = gm_reduced_time_hcs(1795.0, 2.0 / xi);
    const double sim_T = 3604.4, sim_ratio = 416.36, sim_msd = 199010;
    printf("samples\tseconds\tevents\tT_tr/T_gas\t+-\tdev\tT_rot/T_tr\t+-\tdev\tD\t+-\t"
           "MSD(1795)\t+-\tdev\n");
    for (size_t samples = 256; samples <= 8192; samples *= 2) {
        double t[3];
        gm_tracer_hcs_result r0 = {0};
        double msd0 = 0, msd0_err = 0;
        for (int seed = 0; seed < 3; seed++) {
            gm_tracer_hcs_options o = {samples,
                                       (uint64_t)(11 + seed),
                                       32 * s->relaxation_time,
                                       s->relaxation_time,
                                       0,
                                       8 * s->tau_v[1],
                                       0};
            gm_tracer_hcs_result r;
            double msd, msd_err;
            double t0 = now();
            if (gm_tracer_hcs(s->mix, 1, s->T_tr, s->T_rot, xi, &st, 1, &o, &r, &msd, &msd_err,
                              &e) != GM_OK) {
                fprintf(stderr, "%s\n", e.message);
                return 1;
            }
            t[seed] = now() - t0;
            if (seed == 0) {
                r0 = r;
                msd0 = msd;
                msd0_err = msd_err;
            }
        }
        qsort(t, 3, sizeof t[0], cmp);
        double ratio = r0.T_rot / r0.T_tr;
        double ratio_err = ratio * hypot(r0.T_rot_err / r0.T_rot, r0.T_tr_err / r0.T_tr);
        printf("%zu\t%.2f\t%.3g\t%.1f\t%.2g\t%+.2f %%\t%.1f\t%.2g\t%+.2f %%\t%.1f\t%.2g\t%.4g\t%.2g"
               "\t%+.2f %%\n",
               samples, t[1], r0.events, r0.T_tr, r0.T_tr_err, 100 * (sim_T / r0.T_tr - 1), ratio,
               ratio_err, 100 * (sim_ratio / ratio - 1), r0.D, r0.D_err, msd0, msd0_err,
               100 * (sim_msd / msd0 - 1));
    }
    gm_scene_free(s);
    return 0;
}
