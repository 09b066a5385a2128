/* granmix benchmarks (issue 4): speed against error of the non-stationary
 * path, cost of the closed-form path, HCS solve time against the number of
 * species, rendering cost per number, and the in-process / CLI timings the
 * peer comparison needs.
 *
 *   bench/bench MODE [ARGS]      (bench/run.sh runs every mode; make bench)
 *
 * Each mode prints a tab-separated table with a header line to stdout and
 * notes to stderr.  Every timing is the median of repeated runs after one
 * warm-up run; the repeat count adapts to a per-measurement time budget,
 * which GM_BENCH_SCALE (default 1) multiplies, so GM_BENCH_SCALE=0.1 gives a
 * quick smoke run.  The machine is shared and has two cores: the medians
 * hide most of the noise, the min / max columns show what is left. */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <spawn.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <fcntl.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

#include "api/buf.h"
#include "api/handle.h"
#include "api/numwriter.h"
#include "api/pipeline.h"
#include "api/render.h"
#include "api/request.h"
#include "core/evolve.h"
#include "core/mixture.h"
#include "core/msd.h"
#include "core/scene.h"
#include "core/clock.h"

extern char **environ;

/* ---- timing ------------------------------------------------------------ */

static double scale = 1.0; /* GM_BENCH_SCALE */

typedef int (*bench_fn)(void *ctx);

typedef struct timing {
    double median, min, max; /* seconds per call */
    int reps;
} timing;

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median_of(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

#define MAX_REPS 201

/* Calls fn once to warm up, then repeatedly: at least min_reps times, and
 * on until budget seconds (times GM_BENCH_SCALE) have passed or MAX_REPS
 * calls were made.  A call slower than half the budget is its own warm-up
 * (caches play no part at that length): it is timed as the first of 3.  A
 * failing call ends the program: a benchmark of a failure is no benchmark. */
static timing measure(bench_fn fn, void *ctx, int min_reps, double budget)
{
    double t[MAX_REPS];
    int n = 0;
    budget *= scale;
    double t0 = gm_clock_seconds();
    if (fn(ctx) != 0) {
        fprintf(stderr, "bench: the measured call failed\n");
        exit(1);
    }
    double first = gm_clock_seconds() - t0;
    if (first > 0.5 * budget) {
        t[n++] = first;
        min_reps = 3;
        budget = 0;
    }
    if (min_reps < 3)
        min_reps = 3;
    double start = gm_clock_seconds();
    while (n < MAX_REPS && (n < min_reps || gm_clock_seconds() - start < budget)) {
        t0 = gm_clock_seconds();
        if (fn(ctx) != 0) {
            fprintf(stderr, "bench: the measured call failed\n");
            exit(1);
        }
        t[n++] = gm_clock_seconds() - t0;
    }
    timing r = {.reps = n};
    r.median = median_of(t, n);
    r.min = t[0];
    r.max = t[n - 1];
    return r;
}

/* A fixed floating-point kernel (a million closed-form MSD points of one
 * species): run at the start and the end of bench/run.sh, its drift says
 * how much the machine's speed changed during the run. */
static int calibration_kernel(void *ctx)
{
    volatile double *sink = ctx;
    double sum = 0;
    for (int j = 0; j < 1000000; j++)
        sum += gm_msd_hcs(1e-3 * (1 + j), 0.7, 0.3, 5.0);
    *sink = sum;
    return 0;
}

static int mode_calibrate(void)
{
    volatile double sink = 0;
    timing t = measure(calibration_kernel, (void *)&sink, 11, 1.0);
    printf("kernel\tmedian_s\tmin_s\tmax_s\treps\n");
    printf("msd_hcs_1e6\t%.6g\t%.6g\t%.6g\t%d\n", t.median, t.min, t.max, t.reps);
    return 0;
}

/* ---- the mixtures -------------------------------------------------------- */

/* The paper's Fig. 1 ternary mixture: eps = beta = 0.5, m = 1, 100, 500,
 * sigma = m^(1/3), n = 0.001 each, q = 0.4. */
static void set_fig1(gm_mixture *mix)
{
    const double mass[3] = {1, 100, 500};
    for (size_t k = 0; k < 3; k++)
        gm_mixture_set_species(mix, k, mass[k], cbrt(mass[k]), 0.001, 0.4, NULL);
    gm_mixture_set_restitution(mix, 0.5, 0.5, NULL);
}

static const char fig1_species_json[] =
    "\"species\":[{\"mass\":1,\"diameter\":1,\"density\":0.001,\"inertia\":0.4},"
    "{\"mass\":100,\"diameter\":4.641588833612779,\"density\":0.001,\"inertia\":0.4},"
    "{\"mass\":500,\"diameter\":7.937005259840998,\"density\":0.001,\"inertia\":0.4}],"
    "\"restitution\":{\"normal\":0.5,\"tangential\":0.5}";

static void log_times(double *t, size_t n, double from, double to)
{
    for (size_t j = 0; j < n; j++)
        t[j] = n == 1 ? from : from * pow(to / from, (double)j / (double)(n - 1));
}

/* The HCS of the Fig. 1 mixture at T_tr[0] = 1: temperatures, tau0, D, tau_v. */
typedef struct hcs_state {
    double T_tr[3], T_rot[3], D[3], tau_v[3], tau0;
} hcs_state;

static void fig1_hcs(hcs_state *h)
{
    gm_scene *s = gm_scene_alloc(3, 0);
    gm_error err;
    if (s != NULL)
        set_fig1(s->mix);
    if (s == NULL || gm_scene_solve(s, &err) != GM_OK) {
        fprintf(stderr, "bench: HCS of the Fig. 1 mixture failed\n");
        exit(1);
    }
    for (size_t k = 0; k < 3; k++) {
        h->T_tr[k] = s->T_tr[k];
        h->T_rot[k] = s->T_rot[k];
        h->D[k] = s->D[k];
        h->tau_v[k] = s->tau_v[k];
    }
    h->tau0 = s->tau0;
    gm_scene_free(s);
}

/* ---- 1. speed against error of the ODE path ----------------------------- */

#define ODE_TIMES 100
#define ODE_CONFIGS 60 /* 3 integrators x 2 modes x 10 tolerances */

typedef struct ode_ctx {
    gm_scene *scene;        /* two-pass: the product's path */
    gm_evolve_options opts; /* single pass: gm_evolve directly */
    gm_evolve_output out;
    double T_tr[3 * ODE_TIMES], T_rot[3 * ODE_TIMES], msd[3 * ODE_TIMES]; /* single pass */
    int single, integrator;
    double tolerance;
    double t[MAX_REPS];
} ode_ctx;

static int ode_run(void *p)
{
    ode_ctx *c = p;
    gm_error err;
    if (!c->single)
        return gm_scene_solve(c->scene, &err);
    gm_scene *s = c->scene;
    c->out = (gm_evolve_output){.T_tr = c->T_tr, .T_rot = c->T_rot, .msd = c->msd};
    return gm_evolve(s->mix, s->T_tr0, s->T_rot0, s->times, s->n_times, &c->opts, &c->out, &err);
}

static double rel_err(double got, double want)
{
    return want == 0 ? fabs(got) : fabs(got - want) / fabs(want);
}

/* Every configuration is timed once per round, round after round, and the
 * median is taken per configuration: interleaving spreads the load of other
 * work on the machine evenly over all rows instead of spoiling a few. */
static int mode_ode(int argc, char **argv)
{
    /* optional filters: bench ode [INTEGRATOR [PASSES [TOLERANCE]]] */
    const char *only_ig = argc > 2 ? argv[2] : NULL, *only_passes = argc > 3 ? argv[3] : NULL;
    double only_tol = argc > 4 ? atof(argv[4]) : 0;
    hcs_state h;
    fig1_hcs(&h);
    double times[ODE_TIMES];
    log_times(times, ODE_TIMES, 1e-3, 1e4);
    /* the closed forms from the HCS: the exact reference of a start there */
    double ref_T[3][ODE_TIMES], ref_msd[3][ODE_TIMES];
    for (size_t k = 0; k < 3; k++)
        for (size_t j = 0; j < ODE_TIMES; j++) {
            double f = gm_haff_factor(times[j], h.tau0);
            ref_T[k][j] = f * f; /* T(t) / T(0), same for T_tr and T_rot */
            ref_msd[k][j] = gm_msd_hcs(times[j], h.D[k], h.tau_v[k], h.tau0);
        }
    static const char *names[] = {"rk8pd", "rkf45", "rkck"};
    static const double tols[] = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12};
    ode_ctx *cfg = calloc(ODE_CONFIGS, sizeof *cfg);
    size_t nc = 0;
    for (int ig = 0; ig < 3; ig++) {
        if (only_ig != NULL && strcmp(only_ig, names[ig]) != 0)
            continue;
        for (int single = 0; single <= 1; single++) {
            if (only_passes != NULL && strcmp(only_passes, single ? "single" : "two") != 0)
                continue;
            for (size_t it = 0; it < sizeof tols / sizeof tols[0]; it++) {
                if (only_tol > 0 && tols[it] != only_tol)
                    continue;
                gm_scene *s = gm_scene_alloc(3, ODE_TIMES);
                set_fig1(s->mix);
                gm_mixture_prepare(s->mix, NULL);
                s->start = GM_START_GIVEN;
                for (size_t k = 0; k < 3; k++) {
                    s->T_tr0[k] = h.T_tr[k];
                    s->T_rot0[k] = h.T_rot[k];
                }
                memcpy(s->times, times, sizeof times);
                s->want = GM_WANT_MSD | GM_WANT_TEMPERATURE_SERIES;
                s->tolerance = tols[it];
                s->integrator = (gm_integrator)ig;
                ode_ctx *c = &cfg[nc++];
                c->scene = s;
                c->single = single;
                c->integrator = ig;
                c->tolerance = tols[it];
                c->opts = (gm_evolve_options){
                    .tolerance = tols[it], .integrator = (gm_integrator)ig, .single_pass = 1};
            }
        }
    }
    /* a warm-up round, then rounds until the budget is spent */
    double t0 = gm_clock_seconds();
    for (size_t i = 0; i < nc; i++)
        if (ode_run(&cfg[i]) != 0) {
            fprintf(stderr, "bench: ODE configuration %zu failed\n", i);
            return 1;
        }
    double round = gm_clock_seconds() - t0, budget = 15.0 * scale;
    int rounds = (int)fmin(MAX_REPS, fmax(5, budget / fmax(round, 1e-6)));
    for (int r = 0; r < rounds; r++)
        for (size_t i = 0; i < nc; i++) {
            double a = gm_clock_seconds();
            if (ode_run(&cfg[i]) != 0)
                return 1;
            cfg[i].t[r] = gm_clock_seconds() - a;
        }
    printf("integrator\tpasses\ttolerance\terr_T\terr_msd\terr_max\terror_estimate\tsteps\t"
           "median_s\tmin_s\tmax_s\treps\n");
    for (size_t i = 0; i < nc; i++) {
        ode_ctx *c = &cfg[i];
        gm_scene *s = c->scene;
        const double *oT = c->single ? c->T_tr : s->T_tr_series;
        const double *oR = c->single ? c->T_rot : s->T_rot_series;
        const double *oM = c->single ? c->msd : s->msd;
        double eT = 0, eM = 0;
        for (size_t k = 0; k < 3; k++)
            for (size_t j = 0; j < ODE_TIMES; j++) {
                size_t q = k * ODE_TIMES + j;
                eT = fmax(eT, rel_err(oT[q] / h.T_tr[k], ref_T[k][j]));
                eT = fmax(eT, rel_err(oR[q] / h.T_rot[k], ref_T[k][j]));
                eM = fmax(eM, rel_err(oM[q], ref_msd[k][j]));
            }
        double estimate = c->single ? c->out.error_estimate : s->error_estimate;
        long steps = c->single ? c->out.steps : s->ode_steps;
        double med = median_of(c->t, rounds);
        printf("%s\t%s\t%.0e\t%.3e\t%.3e\t%.3e\t%.3e\t%ld\t%.6g\t%.6g\t%.6g\t%d\n",
               names[c->integrator], c->single ? "single" : "two", c->tolerance, eT, eM,
               fmax(eT, eM), estimate, steps, med, c->t[0], c->t[rounds - 1], rounds);
        gm_scene_free(s);
    }
    free(cfg);
    return 0;
}

/* ---- 2. the closed-form path -------------------------------------------- */

typedef struct scene_ctx {
    gm_scene *scene;
} scene_ctx;

static int scene_run(void *p)
{
    gm_error err;
    return gm_scene_solve(((scene_ctx *)p)->scene, &err);
}

typedef struct handle_ctx {
    gm_endpoint endpoint;
    gm_api_options opts;
    const char *body;
    size_t length;
    size_t reply_length;
} handle_ctx;

static int handle_run(void *p)
{
    handle_ctx *c = p;
    gm_api_reply r;
    gm_api_handle(c->endpoint, c->body, c->length, &c->opts, &r);
    int ok = r.status == 200 && r.body != NULL;
    c->reply_length = r.length;
    gm_api_reply_free(&r);
    return ok ? 0 : -1;
}

static char *fig1_request(size_t points, const char *extra)
{
    size_t cap = sizeof fig1_species_json + 256 + strlen(extra);
    char *body = malloc(cap);
    snprintf(body, cap,
             "{%s,\"times\":{\"from\":1e-3,\"to\":1e4,\"points\":%zu,\"spacing\":\"log\"}%s}",
             fig1_species_json, points, extra);
    return body;
}

static int mode_closed(void)
{
    static const size_t points[] = {10, 100, 1000, 10000, 100000};
    /* the HCS alone (no times): the fixed cost under every point count */
    gm_scene *s0 = gm_scene_alloc(3, 0);
    set_fig1(s0->mix);
    scene_ctx c0 = {s0};
    timing t0 = measure(scene_run, &c0, 21, 0.5);
    gm_scene_free(s0);
    printf("points\tscene_s\tper_point_ns\thandle_json_s\thandle_per_point_ns\tbytes\t"
           "handle_csv_s\tcsv_bytes\thcs_only_s\n");
    for (size_t i = 0; i < sizeof points / sizeof points[0]; i++) {
        size_t np = points[i];
        gm_scene *s = gm_scene_alloc(3, np);
        set_fig1(s->mix);
        log_times(s->times, np, 1e-3, 1e4);
        s->want = GM_WANT_MSD;
        scene_ctx c = {s};
        timing ts = measure(scene_run, &c, 11, 0.5);
        gm_scene_free(s);
        char *body = fig1_request(np, "");
        handle_ctx h = {.endpoint = GM_ENDPOINT_MSD, .body = body, .length = strlen(body)};
        timing th = measure(handle_run, &h, 11, 0.5);
        size_t bytes = h.reply_length;
        h.opts.format = GM_FORMAT_CSV;
        timing tc = measure(handle_run, &h, 11, 0.5);
        free(body);
        /* per point: the marginal cost over the HCS alone, per species point */
        printf("%zu\t%.6g\t%.4g\t%.6g\t%.4g\t%zu\t%.6g\t%zu\t%.6g\n", np, ts.median,
               (ts.median - t0.median) / (3.0 * (double)np) * 1e9, th.median,
               th.median / (double)np * 1e9, bytes, tc.median, h.reply_length, t0.median);
        fflush(stdout);
    }
    return 0;
}

/* ---- 3. HCS solve time against the number of species --------------------- */

static uint64_t rng = 0x5DEECE66Du;

static double uniform(void) /* xorshift64*, in [0, 1) */
{
    rng ^= rng >> 12;
    rng ^= rng << 25;
    rng ^= rng >> 27;
    return (double)((rng * 0x2545F4914F6CDD1Du) >> 11) / 9007199254740992.0;
}

/* A random mixture of n species, seeded by n: masses log-uniform over
 * [1, 1e3], sigma = m^(1/3), number densities with log-uniform weights over
 * [0.1, 1] scaled to a packing fraction of 0.1, q = 0.4, eps = 0.7,
 * beta = 0.4. */
static void set_random(gm_mixture *mix, size_t n)
{
    rng = 0x5DEECE66Du + 7919u * n;
    double mass[256], w[256], vol = 0;
    for (size_t k = 0; k < n; k++) {
        mass[k] = pow(10.0, 3.0 * uniform());
        w[k] = pow(10.0, -uniform());
        vol += w[k] * mass[k]; /* sigma^3 = m */
    }
    double f = 0.1 / (M_PI / 6 * vol);
    for (size_t k = 0; k < n; k++)
        gm_mixture_set_species(mix, k, mass[k], cbrt(mass[k]), f * w[k], 0.4, NULL);
    gm_mixture_set_restitution(mix, 0.7, 0.4, NULL);
}

static int mode_hcs(void)
{
    static const size_t ns[] = {1, 2, 5, 10, 20, 50, 100, 200};
    printf("species\tunknowns\titerations\tresidual\tmedian_s\tmin_s\tmax_s\treps\n");
    for (size_t i = 0; i < sizeof ns / sizeof ns[0]; i++) {
        size_t n = ns[i];
        gm_scene *s = gm_scene_alloc(n, 0);
        set_random(s->mix, n);
        gm_error err;
        if (gm_mixture_prepare(s->mix, &err) != GM_OK) {
            fprintf(stderr, "bench: random mixture %zu: %s\n", n, err.message);
            return 1;
        }
        scene_ctx c = {s};
        timing t = measure(scene_run, &c, 5, 1.0);
        printf("%zu\t%zu\t%d\t%.2e\t%.6g\t%.6g\t%.6g\t%d\n", n, n - 1 + s->mix->n_rotating,
               s->hcs_iterations, s->hcs_residual, t.median, t.min, t.max, t.reps);
        fflush(stdout);
        gm_scene_free(s);
    }
    return 0;
}

/* ---- 4. rendering cost per number --------------------------------------- */

typedef size_t (*writer_fn)(char *, double);

typedef struct render_ctx {
    const double *values;
    size_t n;
    writer_fn writer;
    gm_buf buf;
    const gm_scene *scene; /* for the CSV table */
} render_ctx;

/* The writer alone, into a stack buffer. */
static int writer_run(void *p)
{
    render_ctx *c = p;
    char tmp[GM_DOUBLE_BUF_SIZE];
    size_t total = 0;
    for (size_t j = 0; j < c->n; j++)
        total += c->writer(tmp, c->values[j]);
    return total == 0;
}

/* A JSON array into a growable buffer, as api/json_write.c writes one. */
static int json_array_run(void *p)
{
    render_ctx *c = p;
    gm_buf_reset(&c->buf);
    gm_buf_putc(&c->buf, '[');
    char tmp[GM_DOUBLE_BUF_SIZE + 1];
    for (size_t j = 0; j < c->n; j++) {
        size_t k = 0;
        if (j > 0)
            tmp[k++] = ',';
        k += c->writer(tmp + k, c->values[j]);
        gm_buf_append(&c->buf, tmp, k);
    }
    gm_buf_putc(&c->buf, ']');
    return c->buf.status;
}

/* The CSV table of an MSD scene (t, one column per species, the total), as
 * api/render.c writes it. */
static int csv_run(void *p)
{
    render_ctx *c = p;
    const gm_scene *s = c->scene;
    size_t n = s->mix->n, nt = s->n_times;
    gm_buf_reset(&c->buf);
    char tmp[GM_DOUBLE_BUF_SIZE + 1];
    for (size_t j = 0; j < nt; j++) {
        gm_buf_putc(&c->buf, '\n');
        gm_buf_append(&c->buf, tmp, c->writer(tmp, s->times[j]));
        for (size_t k = 0; k <= n; k++) {
            tmp[0] = ',';
            double x = k < n ? s->msd[k * nt + j] : s->msd_total[j];
            gm_buf_append(&c->buf, tmp, 1 + c->writer(tmp + 1, x));
        }
    }
    return c->buf.status;
}

static int mode_render(void)
{
    const size_t nt = 100000;
    gm_scene *s = gm_scene_alloc(3, nt);
    set_fig1(s->mix);
    log_times(s->times, nt, 1e-3, 1e4);
    s->want = GM_WANT_MSD;
    gm_error err;
    if (gm_scene_solve(s, &err) != GM_OK) {
        fprintf(stderr, "bench: %s\n", err.message);
        return 1;
    }
    /* the numbers of the /v1/msd response: times, 3 MSD series, the total */
    size_t count = 5 * nt;
    double *values = malloc(count * sizeof *values);
    memcpy(values, s->times, nt * sizeof *values);
    memcpy(values + nt, s->msd, 3 * nt * sizeof *values);
    memcpy(values + 4 * nt, s->msd_total, nt * sizeof *values);
    /* two other kinds of numbers for the writer alone: random bit patterns
     * (every exponent) and short decimals (what users type) */
    double *random_bits = malloc(count * sizeof *random_bits);
    double *short_dec = malloc(count * sizeof *short_dec);
    rng = 12345;
    for (size_t j = 0; j < count; j++) {
        uint64_t u;
        do {
            u = (uint64_t)(uniform() * 9007199254740992.0) << 11 ^ (uint64_t)(uniform() * 2048);
            memcpy(&random_bits[j], &u, sizeof u);
        } while (!isfinite(random_bits[j]));
        short_dec[j] = floor(uniform() * 1000) / 1000 * pow(10.0, floor(uniform() * 7) - 3);
    }
    printf("what\tvalues\twriter\tnumbers\tmedian_s\tns_per_number\tnumbers_per_s\tbytes\treps\n");
    static const char *wname[] = {"schubfach", "snprintf"};
    static const writer_fn writers[] = {gm_write_double, gm_write_double_slow};
    for (int w = 0; w < 2; w++) {
        render_ctx c = {.values = values, .n = count, .writer = writers[w], .scene = s};
        gm_buf_init(&c.buf, (size_t)1 << 30);
        struct {
            const char *what, *kind;
            bench_fn fn;
            const double *v;
        } cases[] = {{"writer alone", "MSD series", writer_run, values},
                     {"writer alone", "random doubles", writer_run, random_bits},
                     {"writer alone", "short decimals", writer_run, short_dec},
                     {"JSON arrays", "MSD series", json_array_run, values},
                     {"CSV table", "MSD series", csv_run, values}};
        for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
            c.values = cases[i].v;
            timing t = measure(cases[i].fn, &c, 5, w == 0 ? 0.5 : 1.0);
            printf("%s\t%s\t%s\t%zu\t%.6g\t%.4g\t%.4g\t%zu\t%d\n", cases[i].what, cases[i].kind,
                   wname[w], count, t.median, t.median / (double)count * 1e9,
                   (double)count / t.median, cases[i].fn == writer_run ? 0 : c.buf.len, t.reps);
            fflush(stdout);
        }
        gm_buf_free(&c.buf);
    }
    free(values);
    free(random_bits);
    free(short_dec);
    gm_scene_free(s);

    /* the product: gm_api_handle end to end, JSON and CSV, 3 x 1e5 points;
     * the numbers counted are those of the body (times, 3 series, total) */
    char *body = fig1_request(nt, "");
    handle_ctx h = {.endpoint = GM_ENDPOINT_MSD, .body = body, .length = strlen(body)};
    for (int f = 0; f < 2; f++) {
        h.opts.format = f ? GM_FORMAT_CSV : GM_FORMAT_JSON;
        timing t = measure(handle_run, &h, 5, 1.0);
        printf(
            "gm_api_handle %s, solve + render\tMSD series\tschubfach\t%zu\t%.6g\t%.4g\t%.4g\t%zu\t"
            "%d\n",
            f ? "CSV" : "JSON", count, t.median, t.median / (double)count * 1e9,
            (double)count / t.median, h.reply_length, t.reps);
        fflush(stdout);
    }
    free(body);
    return 0;
}

/* ---- 5. the peer comparison: in process and the CLI end to end --------- */

static char *read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL)
        return NULL;
    size_t cap = 1 << 16, n = 0, got;
    char *data = malloc(cap);
    while (data != NULL && (got = fread(data + n, 1, cap - 1 - n, f)) > 0) {
        n += got;
        if (n == cap - 1) {
            char *more = realloc(data, cap *= 2);
            if (more == NULL)
                free(data);
            data = more;
        }
    }
    fclose(f);
    if (data == NULL)
        return NULL;
    data[n] = '\0';
    *len = n;
    return data;
}

/* bench handle ENDPOINT FILE OUT: times gm_api_handle on the request in
 * FILE and writes the response body to OUT. */
static int mode_handle(int argc, char **argv)
{
    if (argc < 5) {
        fprintf(stderr, "usage: bench handle ENDPOINT FILE OUT\n");
        return 2;
    }
    size_t len;
    char *body = read_file(argv[3], &len);
    int ep = gm_endpoint_from_name(argv[2]);
    if (body == NULL || ep < 0) {
        fprintf(stderr, "bench: cannot read %s or unknown endpoint %s\n", argv[3], argv[2]);
        return 1;
    }
    handle_ctx h = {.endpoint = (gm_endpoint)ep, .body = body, .length = len};
    timing t = measure(handle_run, &h, 11, 2.0);
    gm_api_reply r;
    gm_api_handle(h.endpoint, body, len, NULL, &r);
    FILE *out = fopen(argv[4], "wb");
    if (out == NULL || fwrite(r.body, 1, r.length, out) != r.length) {
        fprintf(stderr, "bench: cannot write %s\n", argv[4]);
        return 1;
    }
    fclose(out);
    gm_api_reply_free(&r);
    free(body);
    printf("what\tmedian_s\tmin_s\tmax_s\treps\n");
    printf("gm_api_handle\t%.6g\t%.6g\t%.6g\t%d\n", t.median, t.min, t.max, t.reps);
    return 0;
}

/* ---- floors of the request path ------------------------------------------ */

typedef struct floors_ctx {
    gm_endpoint endpoint;
    const char *body;
    size_t length;
    gm_request req; /* solved once, for the rendering floor */
} floors_ctx;

/* Parsing and validation: the bytes to a scene ready to solve. */
static int parse_run(void *p)
{
    floors_ctx *c = p;
    gm_request req;
    gm_problem prob;
    gm_problem_init(&prob);
    int rc = gm_request_parse(&req, c->endpoint, c->body, c->length, NULL, &prob);
    gm_problem_free(&prob);
    if (rc == 0)
        gm_request_free(&req);
    return rc;
}

/* Parsing and the physics: the same, then gm_scene_solve. */
static int parse_solve_run(void *p)
{
    floors_ctx *c = p;
    gm_request req;
    gm_problem prob;
    gm_problem_init(&prob);
    int rc = gm_request_parse(&req, c->endpoint, c->body, c->length, NULL, &prob);
    if (rc == 0) {
        gm_error err;
        gm_error_clear(&err);
        rc = gm_scene_solve(req.scene, &err) == GM_OK ? 0 : -1;
        gm_request_free(&req);
    }
    gm_problem_free(&prob);
    return rc;
}

/* Rendering the solved request into a fresh buffer, as a reply does. */
static int render_run(void *p)
{
    floors_ctx *c = p;
    gm_buf b;
    gm_buf_init(&b, GM_API_MAX_RESPONSE);
    gm_problem prob;
    gm_problem_init(&prob);
    int rc = gm_api_render(&c->req, &b, &prob);
    gm_problem_free(&prob);
    gm_buf_free(&b);
    return rc;
}

/* bench floors ENDPOINT FILE: the request path of FILE in its parts, each
 * timed alone in the same run (medians): parsing, the physics (parse and
 * solve, less the parse), rendering, and the whole (gm_api_handle). */
static int mode_floors(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: bench floors ENDPOINT FILE\n");
        return 2;
    }
    size_t len;
    char *body = read_file(argv[3], &len);
    int ep = gm_endpoint_from_name(argv[2]);
    if (body == NULL || ep < 0 || ep > GM_ENDPOINT_MSD) {
        fprintf(stderr, "bench: cannot read %s or not a single-request endpoint %s\n", argv[3],
                argv[2]);
        return 1;
    }
    floors_ctx c = {.endpoint = (gm_endpoint)ep, .body = body, .length = len};
    gm_problem prob;
    gm_problem_init(&prob);
    gm_error err;
    gm_error_clear(&err);
    if (gm_request_parse(&c.req, c.endpoint, body, len, NULL, &prob) != 0 ||
        gm_scene_solve(c.req.scene, &err) != GM_OK) {
        fprintf(stderr, "bench: %s does not solve\n", argv[3]);
        return 1;
    }
    gm_problem_free(&prob);
    gm_buf probe;
    gm_buf_init(&probe, GM_API_MAX_RESPONSE);
    gm_api_render(&c.req, &probe, &prob);
    size_t bytes = probe.len;
    gm_buf_free(&probe);
    handle_ctx h = {.endpoint = c.endpoint, .body = body, .length = len};
    timing tp = measure(parse_run, &c, 21, 1.0);
    timing ts = measure(parse_solve_run, &c, 21, 1.0);
    timing tr = measure(render_run, &c, 21, 1.0);
    timing tw = measure(handle_run, &h, 21, 1.0);
    printf("what\tmedian_s\tmin_s\tmax_s\treps\tbytes\n");
    printf("parse\t%.6g\t%.6g\t%.6g\t%d\t%zu\n", tp.median, tp.min, tp.max, tp.reps, len);
    printf("physics\t%.6g\t%.6g\t%.6g\t%d\t0\n", ts.median - tp.median, ts.min - tp.min,
           ts.max - tp.max, ts.reps);
    printf("render\t%.6g\t%.6g\t%.6g\t%d\t%zu\n", tr.median, tr.min, tr.max, tr.reps, bytes);
    printf("whole\t%.6g\t%.6g\t%.6g\t%d\t%zu\n", tw.median, tw.min, tw.max, tw.reps,
           h.reply_length);
    gm_request_free(&c.req);
    free(body);
    return 0;
}

typedef struct spawn_ctx {
    char **argv;
    int devnull;
} spawn_ctx;

/* One run of the program, stdout to /dev/null: fork + exec + wait. */
static int spawn_run(void *p)
{
    spawn_ctx *c = p;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, c->devnull, STDOUT_FILENO);
    pid_t pid;
    int rc = posix_spawn(&pid, c->argv[0], &fa, NULL, c->argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0)
        return -1;
    int status;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            return -1;
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : -1;
}

/* bench spawn PROGRAM ARGS...: times whole runs of a program. */
static int mode_spawn(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench spawn PROGRAM [ARGS...]\n");
        return 2;
    }
    spawn_ctx c = {.argv = argv + 2, .devnull = open("/dev/null", O_WRONLY)};
    timing t = measure(spawn_run, &c, 11, 2.0);
    close(c.devnull);
    printf("what\tmedian_s\tmin_s\tmax_s\treps\n");
    printf("process\t%.6g\t%.6g\t%.6g\t%d\n", t.median, t.min, t.max, t.reps);
    return 0;
}

/* bench hcs-json: the Fig. 1 HCS as JSON, for the request files of run.sh */
static int mode_hcs_json(void)
{
    hcs_state h;
    fig1_hcs(&h);
    char a[3][GM_DOUBLE_BUF_SIZE], b[3][GM_DOUBLE_BUF_SIZE], t0[GM_DOUBLE_BUF_SIZE];
    for (int k = 0; k < 3; k++) {
        gm_write_double(a[k], h.T_tr[k]);
        gm_write_double(b[k], h.T_rot[k]);
    }
    gm_write_double(t0, h.tau0);
    printf("{\"T_tr\":[%s,%s,%s],\"T_rot\":[%s,%s,%s],\"tau0\":%s}\n", a[0], a[1], a[2], b[0], b[1],
           b[2], t0);
    return 0;
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off();
    gm_buf_keep_memory(); /* as granmixd does */
    const char *env = getenv("GM_BENCH_SCALE");
    if (env != NULL && atof(env) > 0)
        scale = atof(env);
    const char *mode = argc > 1 ? argv[1] : "";
    if (strcmp(mode, "calibrate") == 0)
        return mode_calibrate();
    if (strcmp(mode, "ode") == 0)
        return mode_ode(argc, argv);
    if (strcmp(mode, "closed") == 0)
        return mode_closed();
    if (strcmp(mode, "hcs") == 0)
        return mode_hcs();
    if (strcmp(mode, "render") == 0)
        return mode_render();
    if (strcmp(mode, "handle") == 0)
        return mode_handle(argc, argv);
    if (strcmp(mode, "floors") == 0)
        return mode_floors(argc, argv);
    if (strcmp(mode, "spawn") == 0)
        return mode_spawn(argc, argv);
    if (strcmp(mode, "hcs-json") == 0)
        return mode_hcs_json();
    fprintf(stderr, "usage: bench calibrate | ode | closed | hcs | render | hcs-json\n"
                    "       bench handle ENDPOINT FILE OUT | bench floors ENDPOINT FILE\n"
                    "       bench spawn PROGRAM [ARGS...]\n");
    return 2;
}
