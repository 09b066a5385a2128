/* The cost of the extended model (precession + second-Sonine memory,
 * docs/theory.md sections 2 and 2b) beside the paper's, per HCS answer.
 *
 *   build/bench/extended_cost      (make bench-extended)
 *
 * For four mixtures (one species, the heavy rough tracer, the paper's
 * Fig. 1 ternary and its Fig. 2 at beta = -0.5) prints, tab-separated: the case, the number of
 * pairs, the median time of gm_scene_solve with "model": "paper" and with "extended" (MSD at 8
 * times), and their ratio; then the median time of the HCS as a mixture of Maxwellians
 * (core/superstat.h: both families, the coupled one where the log-normal has no root; from the
 * paper's HCS, which is not timed) and whether it has a root.  Medians of 41 repetitions after a
 * warm-up; the machine is shared, so compare the ratios taken in one run. Measured while building
 * it: Fig. 1 took 19.6 ms with 8 azimuths and the spin sampled in 3-D, 1.2 ms with the symmetry
 * about u used (11 us paper). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "core/hcs.h"
#include "core/mixture.h"
#include "core/scene.h"
#include "core/superstat.h"

#include "bench/bench_time.h"

#define REPS 41

typedef struct bench_case {
    const char *name;
    size_t n;
    double mass[3], diameter[3], density[3], eps, beta;
} bench_case;

static double solve_median(const bench_case *c, gm_model model)
{
    double t[REPS];
    for (int r = -1; r < REPS; r++) {
        gm_scene *s = gm_scene_alloc(c->n, 8);
        if (s == NULL)
            return NAN;
        for (size_t k = 0; k < c->n; k++)
            gm_mixture_set_species(s->mix, k, c->mass[k], c->diameter[k], c->density[k], 0.4, NULL);
        gm_mixture_set_restitution(s->mix, c->eps, c->beta, NULL);
        gm_mixture_prepare(s->mix, NULL);
        s->model = model;
        s->want = GM_WANT_MSD;
        for (size_t j = 0; j < 8; j++)
            s->times[j] = pow(10.0, (double)j);
        gm_error err;
        double t0 = now();
        int st = gm_scene_solve(s, &err);
        double t1 = now();
        gm_scene_free(s);
        if (st != GM_OK)
            return NAN;
        if (r >= 0)
            t[r] = t1 - t0;
    }
    qsort(t, REPS, sizeof t[0], cmp);
    return t[REPS / 2];
}

/* The mixture-of-Maxwellians HCS: its median time; *root: 1 when it has
 * one. */
static double superstat_median(const bench_case *c, int *root)
{
    double t[REPS];
    for (int r = -1; r < REPS; r++) {
        gm_mixture *mix = gm_mixture_alloc(c->n);
        if (mix == NULL)
            return NAN;
        for (size_t k = 0; k < c->n; k++)
            gm_mixture_set_species(mix, k, c->mass[k], c->diameter[k], c->density[k], 0.4, NULL);
        gm_mixture_set_restitution(mix, c->eps, c->beta, NULL);
        gm_mixture_prepare(mix, NULL);
        double T_tr[3], T_rot[3], a[9];
        gm_hcs_result hr;
        gm_hcs_workspace *w = gm_hcs_alloc(mix);
        int st =
            w != NULL ? gm_hcs_solve(w, 1.0, NULL, NULL, 0, T_tr, T_rot, &hr, NULL) : GM_ENOMEM;
        gm_hcs_free(w);
        if (st != GM_OK) {
            gm_mixture_free(mix);
            return NAN;
        }
        gm_superstat_result sr;
        gm_error err;
        double t0 = now();
        st = gm_superstat_hcs(mix, 0, hr.cooling_rate, T_tr, T_rot, a, a + 3, a + 6, &sr, &err);
        double t1 = now();
        gm_mixture_free(mix);
        *root = st == GM_OK;
        if (r >= 0)
            t[r] = t1 - t0;
    }
    qsort(t, REPS, sizeof t[0], cmp);
    return t[REPS / 2];
}

int main(void)
{
    const bench_case cases[] = {
        {"one species eps 0.9 beta 0.5", 1, {1}, {1}, {0.01}, 0.9, 0.5},
        {"heavy rough tracer m 100", 2, {1, 100}, {1, 2}, {0.01, 0}, 0.9, 0.5},
        {"Fig. 1 ternary",
         3,
         {1, 100, 500},
         {1, 4.641588833612779, 7.937005259840998},
         {0.001, 0.001, 0.001},
         0.5,
         0.5},
        /* the log-normal family has no root here, the coupled one has */
        {"Fig. 2 ternary beta -0.5",
         3,
         {1, 100, 500},
         {1, 4.641588833612779, 7.937005259840998},
         {0.001, 0.001, 0.001},
         0.5,
         -0.5},
    };
    printf("case\tpairs\tpaper (us)\textended (us)\tratio\tmixture of Maxwellians (us)\troot\n");
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        double a = solve_median(&cases[c], GM_MODEL_PAPER);
        double b = solve_median(&cases[c], GM_MODEL_EXTENDED);
        int root = 0;
        double m = superstat_median(&cases[c], &root);
        printf("%s\t%zu\t%.1f\t%.1f\t%.0f\t%.1f\t%s\n", cases[c].name, cases[c].n * cases[c].n,
               1e6 * a, 1e6 * b, b / a, 1e6 * m, root ? "yes" : "no");
    }
    return 0;
}
