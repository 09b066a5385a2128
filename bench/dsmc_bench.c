/* The simulation's speed, one run per process:
 *
 *   dsmc_bench REQUEST.json binned|species THREADS
 *
 * runs the request's simulation exactly as `granmix simulate` does (the
 * theory first, then gm_dsmc_run on the same parameters) with the majorant
 * chosen, and prints one tab-separated line:
 *   majorant threads replicas particles collisions candidates wall_s cpu_s
 * cpu_s is the CPU time of the whole process (every thread; the theory,
 * set-up and observations included), as getrusage reports it, so that
 * collisions / cpu_s is the rate per core that the cost model of
 * docs/scale.md uses. */
#include <cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "api/problem.h"
#include "api/request.h"
#include "api/simulate.h"
#include "core/dsmc.h"
#include "core/scene.h"

static double cpu_seconds(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
           (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
}

int main(int argc, char **argv)
{
    if (argc != 4 || (strcmp(argv[2], "binned") != 0 && strcmp(argv[2], "species") != 0)) {
        fputs("usage: dsmc_bench REQUEST.json binned|species THREADS\n", stderr);
        return 2;
    }
    double wall0 = gm_clock_seconds();
    FILE *f = fopen(argv[1], "rb");
    if (f == NULL) {
        perror(argv[1]);
        return 2;
    }
    static char body[1 << 20];
    size_t len = fread(body, 1, sizeof body - 1, f);
    fclose(f);
    gm_problem p;
    gm_problem_init(&p);
    cJSON *root = gm_request_read_json(body, len, &p);
    gm_request req;
    gm_simulate_options so;
    gm_api_options opts;
    memset(&opts, 0, sizeof opts);
    opts.simulate_seconds = 1e7;
    if (root == NULL || gm_simulate_prepare(root, &opts, NULL, &req, &so, &p) != 0) {
        fprintf(stderr, "dsmc_bench: the request is refused: %s\n", p.detail);
        return 1;
    }
    cJSON_Delete(root);
    const gm_scene *s = req.scene;
    gm_dsmc_params params;
    memset(&params, 0, sizeof params);
    params.mix = s->mix;
    params.T_tr0 = s->T_tr;
    params.T_rot0 = s->T_rot;
    params.times = s->times;
    params.n_times = s->n_times;
    params.particles = so.particles;
    params.replicas = so.replicas;
    params.seed = so.seed;
    params.threads = (size_t)atoi(argv[3]);
    params.majorant =
        strcmp(argv[2], "binned") == 0 ? GM_DSMC_MAJORANT_BINNED : GM_DSMC_MAJORANT_SPECIES;
    gm_dsmc_result res;
    gm_error err;
    if (gm_dsmc_run(&params, &res, &err) != GM_OK) {
        fprintf(stderr, "dsmc_bench: %s\n", err.message);
        return 1;
    }
    printf("%s\t%zu\t%zu\t%zu\t%llu\t%llu\t%.3f\t%.3f\n", argv[2], res.threads, res.replicas,
           res.particles, (unsigned long long)res.collisions, (unsigned long long)res.candidates,
           gm_clock_seconds() - wall0, cpu_seconds());
    gm_dsmc_result_free(&res);
    gm_request_free(&req);
    gm_problem_free(&p);
    return 0;
}
