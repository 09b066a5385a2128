/* Speed against error of the kinetic iterate (core/scene_kinetic.h,
 * docs/theory.md 6.12) on the paper's Fig. 2 mixture at beta = -0.5 (m = 1,
 * 100, 500, sigma = m^(1/3), n_k = 0.001, eps = 0.5), where it is served.
 *
 *   build/bench/kinetic_cost      (make bench-kinetic)
 *
 * First the whole extended answer (temperatures) with the closure alone
 * ("never"), the default ("light_species": the iterate for the light
 * species only, docs/theory.md 6.13) and the iterate for every species
 * ("always"), medians of 3: the price of the iterate.
 * Then the light species' tagged-particle solve at the served settings and
 * 4096 to 131072 samples (the served count is what GM_KINETIC_EVENTS buys,
 * printed): the wall time (median of 3 seeds), T_rot/T_tr of the first seed
 * with its batch error, the spread of the 3 seeds, and the deviation of the
 * seeds' mean from the simulation (docs/validation.md, Fig. 2 at t = 1e4:
 * 1.99 +- 0.011; the closure alone gives 2.113).  The spin's fourth moment
 * diverges here, so the error falls slower than 1/sqrt(samples) and the
 * estimate is approached from below (docs/theory.md 6.12).  The machine is
 * shared: read the ratios within one run. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "core/scene.h"
#include "core/scene_kinetic.h"
#include "core/scene_tracers.h"
#include "core/superstat.h"
#include "core/tracer_hcs.h"
#include "core/transport.h"

#include "bench/bench_time.h"

static gm_scene *fig2(gm_kinetic_iterate_mode mode)
{
    gm_scene *s = gm_scene_alloc(3, 0);
    gm_error e;
    const double m[3] = {1, 100, 500};
    for (size_t k = 0; k < 3; k++)
        gm_mixture_set_species(s->mix, k, m[k], cbrt(m[k]), 0.001, 0.4, &e);
    gm_mixture_set_restitution(s->mix, 0.5, -0.5, &e);
    s->want = 0;
    s->model = GM_MODEL_EXTENDED;
    s->kinetic_iterate = mode;
    return s;
}

/* Median of 3 solves of the whole answer. */
static double answer_seconds(gm_kinetic_iterate_mode mode, double *ratio)
{
    double t[3];
    for (int r = 0; r < 3; r++) {
        gm_scene *s = fig2(mode);
        gm_error e;
        double t0 = now();
        if (gm_scene_solve(s, &e) != GM_OK) {
            fprintf(stderr, "%s\n", e.message);
            exit(1);
        }
        t[r] = now() - t0;
        *ratio = s->T_rot[0] / s->T_tr[0];
        gm_scene_free(s);
    }
    qsort(t, 3, sizeof *t, cmp);
    return t[1];
}

int main(void)
{
    double r_never, r_light, r_iterate;
    double t_never = answer_seconds(GM_KINETIC_NEVER, &r_never);
    double t_light = answer_seconds(GM_KINETIC_LIGHT_SPECIES, &r_light);
    double t_iterate = answer_seconds(GM_KINETIC_ALWAYS, &r_iterate);
    printf("answer\tseconds\tcost / closure\tlight T_rot/T_tr\n");
    printf("closure (never)\t%.4f\t1\t%.4f\n", t_never, r_never);
    printf("default (light_species)\t%.4f\t%.0f\t%.4f\n", t_light, t_light / t_never, r_light);
    printf("iterate (always)\t%.4f\t%.0f\t%.4f\n\n", t_iterate, t_iterate / t_never, r_iterate);

    /* the closure's state, as the iterate sees it */
    gm_scene *s = fig2(GM_KINETIC_NEVER);
    gm_error e;
    if (gm_scene_solve(s, &e) != GM_OK || !gm_hcs_is_mixture(s->hcs_state)) {
        fprintf(stderr, "no mixture state\n");
        return 1;
    }
    enum { C = GM_SUPERSTAT_COMPONENTS };
    double w[3 * C], tv[3 * C], tw[3 * C];
    int family =
        s->hcs_state == GM_HCS_COUPLED_MIXTURE ? GM_SUPERSTAT_COUPLED : GM_SUPERSTAT_LOGNORMAL;
    for (size_t i = 0; i < 3; i++)
        gm_superstat_components(s->mix, i, family, s->superstat_param, w + i * C, tv + i * C,
                                tw + i * C);
    gm_tracer_bath_components comp = {C, w, tv, tw};
    /* the served settings (scene_kinetic.c) for the light species */
    double tau_v = gm_tau_v(s->mix, 0, s->T_tr, s->T_rot);
    double u_D = GM_TRACER_GREEN_KUBO_TAU_V * tau_v;
    double warm = GM_TRACER_WARMUP_RELAXATIONS * s->relaxation_time, rewarm = u_D / 8.0;
    double observe = u_D * (1.0 + (GM_TRACER_HCS_ORIGINS - 1.0) / GM_TRACER_HCS_LAG_SLOTS);
    double rate = gm_tracer_hcs_event_rate(s->mix, 0, s->T_tr);
    double served =
        (GM_KINETIC_EVENTS - GM_TRACER_HCS_BATCHES * rate * warm) / (rate * (rewarm + observe));
    printf("served samples for the light species: about %.0f\n", served);
    const double sim = 1.99;
    printf("samples\tseconds\tevents\tT_rot/T_tr\t+-(batches)\tspread(3 seeds)\tdev(mean)\n");
    for (size_t samples = 4096; samples <= 131072; samples *= 2) {
        double t[3], ratio[3], err0 = 0, events = 0;
        for (int seed = 0; seed < 3; seed++) {
            gm_tracer_hcs_options o = {samples, 100 + (uint64_t)seed, warm, rewarm, 0, u_D, 0};
            gm_tracer_hcs_result r;
            double t0 = now();
            if (gm_tracer_hcs_tagged(s->mix, 0, &comp, s->T_tr, s->T_rot, s->cooling_rate, NULL, 0,
                                     &o, &r, NULL, NULL, &e) != GM_OK) {
                fprintf(stderr, "%s\n", e.message);
                return 1;
            }
            t[seed] = now() - t0;
            ratio[seed] = r.T_rot / r.T_tr;
            if (seed == 0) {
                err0 = ratio[0] * hypot(r.T_rot_err / r.T_rot, r.T_tr_err / r.T_tr);
                events = r.events;
            }
        }
        double mean = (ratio[0] + ratio[1] + ratio[2]) / 3.0, var = 0.0;
        for (int k = 0; k < 3; k++)
            var += (ratio[k] - mean) * (ratio[k] - mean) / 2.0;
        qsort(t, 3, sizeof *t, cmp);
        printf("%zu\t%.3f\t%.3g\t%.4f\t%.4f\t%.4f\t%+.1f %%\n", samples, t[1], events, ratio[0],
               err0, sqrt(var), 100 * (sim / mean - 1));
    }
    gm_scene_free(s);
    return 0;
}
