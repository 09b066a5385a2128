/* The cost of meta.model (the model-error estimate every answer carries),
 * beside the cost of the whole answer.
 *
 *   build/bench/model_cost [FILE...]      (make bench-model)
 *
 * For each request file (default: the one-species and Fig. 1 cases of
 * tests/cases) prints, tab-separated: the file, species, the median time of
 * gm_api_handle for /v1/diffusion (the whole answer, meta.model included),
 * the median time of the estimate alone for all its species (groups +
 * kernel average over the compiled map, as render.c calls them), and the
 * estimate's share.  Medians of 201 repetitions after a warm-up; the machine
 * is shared, so compare ratios taken in the same run. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "api/handle.h"
#include "api/request.h"
#include "core/calibration.h"
#include "core/scene.h"
#include "core/clock.h"

#define REPS 201

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL)
        return NULL;
    char *buf = malloc(1 << 20);
    *len = buf ? fread(buf, 1, (1 << 20) - 1, f) : 0;
    fclose(f);
    if (buf)
        buf[*len] = '\0';
    return buf;
}

int main(int argc, char **argv)
{
    const char *defaults[] = {"tests/cases/one_species.json", "tests/cases/fig1_ternary.json"};
    int n_files = argc > 1 ? argc - 1 : 2;
    printf("file\tspecies\tmap_rows\tanswer_us\testimate_us\tshare\n");
    for (int f = 0; f < n_files; f++) {
        const char *path = argc > 1 ? argv[f + 1] : defaults[f];
        size_t len;
        char *body = slurp(path, &len);
        if (body == NULL) {
            fprintf(stderr, "model_cost: cannot read %s\n", path);
            return 1;
        }
        double t_answer[REPS], t_est[REPS];
        gm_request req;
        gm_problem prob;
        gm_problem_init(&prob);
        if (gm_request_parse(&req, GM_ENDPOINT_DIFFUSION, body, len, NULL, &prob) != 0) {
            fprintf(stderr, "model_cost: %s is refused\n", path);
            return 1;
        }
        gm_error err;
        gm_scene_solve(req.scene, &err);
        const gm_scene *s = req.scene;
        for (int r = -1; r < REPS; r++) { /* r = -1: warm-up */
            double t0 = gm_clock_seconds();
            gm_api_reply reply;
            gm_api_handle(GM_ENDPOINT_DIFFUSION, body, len, NULL, &reply);
            double t1 = gm_clock_seconds();
            gm_api_reply_free(&reply);
            double g[GM_CAL_GROUPS];
            gm_cal_estimate est;
            double t2 = gm_clock_seconds();
            for (size_t k = 0; k < s->mix->n; k++) {
                gm_calibration_groups(s->mix, k, s->T_tr, s->T_rot, gm_hcs_is_mixture(s->hcs_state),
                                      s->hcs_shift != NULL ? s->hcs_shift[k] : 0.0, g);
                gm_calibration_estimate((int)s->model, g, &est);
            }
            double t3 = gm_clock_seconds();
            if (r >= 0) {
                t_answer[r] = t1 - t0;
                t_est[r] = t3 - t2;
            }
        }
        qsort(t_answer, REPS, sizeof(double), cmp);
        qsort(t_est, REPS, sizeof(double), cmp);
        double a = t_answer[REPS / 2], e = t_est[REPS / 2];
        printf("%s\t%zu\t%zu\t%.2f\t%.2f\t%.2f\n", path, s->mix->n, gm_calibration_rows(), 1e6 * a,
               1e6 * e, e / a);
        gm_request_free(&req);
        gm_problem_free(&prob);
        free(body);
    }
    return 0;
}
