/* granmix: the calculator on the command line.
 *
 *   granmix [--csv] [--compute-seconds S] ENDPOINT [FILE]
 *   granmix [--csv | --ndjson] sweep [--shard K/N] [FILE]
 *   granmix merge SHARD...
 *   granmix [--threads N] simulate [FILE]
 *
 * Reads one request (FILE, or stdin when FILE is absent or "-"), hands it to
 * gm_api_handle exactly as the server does, and prints the reply body and a
 * newline.  A sweep is written as it is computed (gm_sweep_run), one point
 * after another.  Exit status: 0 for a result, 1 for a problem document, 2
 * for a usage error (message on stderr). */
#include <gsl/gsl_errno.h>
#include <errno.h>
#include <malloc.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "api/buf.h"
#include "api/handle.h"
#include "api/shard.h"
#include "api/simulate_progress.h"
#include "api/sweep.h"
#include "core/dsmc.h"

#ifndef GM_VERSION
#define GM_VERSION "unknown"
#endif

/* A simulation on the command line runs as long as it takes (a year). */
#define GM_CLI_SIMULATE_SECONDS 3.2e7

/* Largest request read, as the server's body limit. */
#define GM_CLI_MAX_BODY ((size_t)8 << 20)

enum { GM_EXIT_OK = 0, GM_EXIT_PROBLEM = 1, GM_EXIT_USAGE = 2 };

static void gm_usage(FILE *out)
{
    fputs("usage: granmix [--csv] [--compute-seconds S] ENDPOINT [FILE]\n"
          "       granmix [--csv | --ndjson] sweep [--shard K/N] [FILE]\n"
          "       granmix merge SHARD...\n"
          "       granmix [--threads N] simulate [FILE]\n"
          "       granmix --help | --version\n"
          "\n"
          "Kinetic theory of polydisperse granular gases of rough particles: reads one\n"
          "request (JSON) from FILE, or from standard input when FILE is absent or \"-\",\n"
          "and prints the body that POST /v1/ENDPOINT of granmixd returns for it.\n"
          "\n"
          "Endpoints:\n"
          "  temperatures  initial temperatures, cooling rates, tau0 (series with \"times\")\n"
          "  diffusion     velocity correlation times tau_v and diffusion coefficients D\n"
          "                (series with \"times\")\n"
          "  msd           mean-squared displacement per species and in total\n"
          "                (\"times\" required)\n"
          "  sweep         one of the three over a grid of one or two parameters:\n"
          "                {\"endpoint\": \"diffusion\", \"base\": {...a request...},\n"
          "                 \"axes\": [{\"path\": \"/restitution/tangential\",\n"
          "                           \"from\": 0.9, \"to\": -0.99, \"points\": 20}]}\n"
          "                (points are printed as they are computed)\n"
          "  simulate      the msd response and, beside it, a DSMC simulation of the\n"
          "                same mixture: add \"simulation\": {\"particles\": 20000,\n"
          "                \"replicas\": 4, \"seed\": 7}; no time limit here, progress\n"
          "                on stderr (granmixd bounds the work of one request)\n"
          "\n"
          "Options:\n"
          "  --csv         print the series as CSV (needs \"times\"); for a sweep, a\n"
          "                flat table with one row per point (and time)\n"
          "  --ndjson      sweep only: one JSON line per point (POST /v1/sweep with\n"
          "                Accept: application/x-ndjson)\n"
          "  --threads N   simulations only: N threads (default: one per processor);\n"
          "                the numbers do not depend on it\n"
          "  --compute-seconds S  the compute budget of the request (default 10,\n"
          "                as granmixd's --compute-seconds); past it the answer is\n"
          "                the budget-exceeded problem\n"
          "  --shard K/N   sweep only: compute shard K of N (the K-th of N equal runs\n"
          "                of the grid's points) for `granmix merge`\n"
          "  merge SHARD...  joins the N shard files of one sweep (any order) into\n"
          "                exactly the output of the whole sweep\n"
          "  --help        this text\n"
          "  --version     the version\n"
          "\n"
          "Example:\n"
          "  echo '{\"species\": [{\"mass\": 1, \"diameter\": 1, \"density\": 0.001},\n"
          "                     {\"mass\": 100, \"diameter\": 4.64, \"density\": 0.001}],\n"
          "        \"restitution\": {\"normal\": 0.5, \"tangential\": 0.5},\n"
          "        \"times\": {\"from\": 0.01, \"to\": 1e4, \"points\": 7}}' | granmix msd\n"
          "\n"
          "Materials and models: \"restitution\" may list per-pair values,\n"
          "  \"pairs\": [{\"species\": [\"glass\", \"steel\"], \"normal\": 0.8, \"tangential\": "
          "0.3}]\n"
          "(names or indices from 0; unlisted pairs take \"normal\" and \"tangential\");\n"
          "\"model\": \"extended\" adds the precession of the velocity about the spin\n"
          "(docs/theory.md).  Every answer's meta.model gives the expected deviation\n"
          "from a simulation, with a warning past 10 %; check with granmix simulate.\n"
          "\n"
          "Units: any consistent unit system; temperatures are energies (k_B = 1), and\n"
          "times come back in units of length*sqrt(mass/energy) of the units used.\n"
          "\n"
          "Exit status: 0 on success; 1 when the request is refused (a problem document,\n"
          "RFC 9457, is printed); 2 on a usage error.\n",
          out);
}

/* Prints "granmix: <what><arg><after>" and a hint on stderr; returns 2. */
static int gm_usage_error(const char *what, const char *arg, const char *after)
{
    fprintf(stderr, "granmix: %s%s%s\nTry 'granmix --help'.\n", what, arg, after);
    return GM_EXIT_USAGE;
}

/* Reads all of in into a malloc'ed buffer, at most max bytes.  Returns 0
 * with *data and *len set; 1 when the input is longer than max; -1 on a
 * read error or when memory runs out (errno set). */
static int gm_read_all(FILE *in, size_t max, char **data, size_t *len)
{
    size_t cap = 64 * 1024, n = 0;
    char *buf = malloc(cap);
    if (buf == NULL)
        return -1;
    for (;;) {
        if (n == cap) {
            if (cap > max) {
                free(buf);
                return 1;
            }
            size_t next = cap * 2 > max + 1 ? max + 1 : cap * 2;
            char *p = realloc(buf, next);
            if (p == NULL) {
                free(buf);
                return -1;
            }
            buf = p;
            cap = next;
        }
        size_t got = fread(buf + n, 1, cap - n, in);
        n += got;
        if (n > max) {
            free(buf);
            return 1;
        }
        if (got == 0) {
            if (ferror(in)) {
                free(buf);
                return -1;
            }
            break;
        }
    }
    *data = buf;
    *len = n;
    return 0;
}

static int gm_print_reply(const gm_api_reply *reply);

/* Writes one piece of a sweep's output to stdout (gm_sweep_emit); asks the
 * sweep to stop when stdout fails. */
static int gm_emit_stdout(void *ctx, const char *data, size_t length)
{
    (void)ctx;
    if (length > 0 && fwrite(data, 1, length, stdout) != length)
        return 1;
    return fflush(stdout) != 0;
}

/* Runs a sweep, printing its output as it is computed: exactly the body
 * that POST /v1/sweep sends.  Returns the exit status. */
static int gm_run_sweep(const char *body, size_t length, const gm_api_options *opts, size_t shard_k,
                        size_t shard_n)
{
    gm_api_reply reply;
    gm_sweep *sw = gm_sweep_open(body, length, opts, &reply);
    if (sw == NULL) {
        int status = gm_print_reply(&reply);
        gm_api_reply_free(&reply);
        return status;
    }
    if (shard_n > 0)
        gm_sweep_set_shard(sw, shard_k, shard_n);
    int stopped = gm_sweep_run(sw, gm_emit_stdout, NULL);
    gm_sweep_free(sw);
    if (stopped || fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "granmix: cannot write the output: %s\n", strerror(errno));
        return GM_EXIT_USAGE;
    }
    return GM_EXIT_OK;
}

/* granmix merge FILE...: the shards of one sweep, joined. */
static int gm_merge(int n, char **files)
{
    char **data = calloc((size_t)n, sizeof *data);
    size_t *len = calloc((size_t)n, sizeof *len);
    int status = GM_EXIT_USAGE;
    if (data == NULL || len == NULL) {
        fputs("granmix: out of memory\n", stderr);
        goto done;
    }
    for (int i = 0; i < n; i++) {
        FILE *in = fopen(files[i], "rb");
        if (in == NULL) {
            fprintf(stderr, "granmix: cannot open '%s': %s\n", files[i], strerror(errno));
            goto done;
        }
        int rc = gm_read_all(in, (size_t)1 << 36, &data[i], &len[i]);
        fclose(in);
        if (rc != 0) {
            fprintf(stderr, "granmix: cannot read '%s'\n", files[i]);
            goto done;
        }
    }
    gm_buf out;
    gm_buf_init(&out, (size_t)1 << 36);
    char why[512];
    if (gm_shard_merge((const char *const *)data, len, (size_t)n, &out, why, sizeof why) != 0) {
        fprintf(stderr, "granmix: merge: %s\n", why);
    } else if (fwrite(out.data, 1, out.len, stdout) != out.len || fflush(stdout) != 0) {
        fprintf(stderr, "granmix: cannot write the output: %s\n", strerror(errno));
    } else {
        status = GM_EXIT_OK;
    }
    gm_buf_free(&out);
done:
    for (int i = 0; data != NULL && i < n; i++)
        free(data[i]);
    free(data);
    free(len);
    return status;
}

/* Prints the reply body, which ends with a newline, exactly as the server
 * sends it; returns the exit status for it. */
static int gm_print_reply(const gm_api_reply *reply)
{
    if (reply->body == NULL) {
        fputs("granmix: out of memory\n", stderr);
        return GM_EXIT_PROBLEM;
    }
    fwrite(reply->body, 1, reply->length, stdout);
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "granmix: cannot write the output: %s\n", strerror(errno));
        return GM_EXIT_USAGE;
    }
    return reply->status == 200 ? GM_EXIT_OK : GM_EXIT_PROBLEM;
}

/* Progress of a simulation on stderr (api/simulate_progress.h says when). */
static int gm_simulate_progress(void *ctx, const gm_dsmc_progress *pr)
{
    char line[256];
    if (gm_simulate_progress_line(line, sizeof line, ctx, "granmix simulate", "replicas", pr,
                                  isatty(STDERR_FILENO))) {
        fputs(line, stderr);
        fflush(stderr);
    }
    return 0;
}

int main(int argc, char **argv)
{
    /* One request per process: keep freed memory and serve large blocks
     * from the heap, instead of handing pages back to the kernel and
     * faulting them in again (half the cost of a long response). */
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    /* GSL's default error handler aborts: a numerical failure deep in a
     * solver would kill the process without a word.  Off, every status is
     * checked by the callers, and a failure becomes a problem document like
     * any other (the server does the same). */
    gsl_set_error_handler_off();
    const char *endpoint_name = NULL, *file = NULL;
    gm_api_options opts;
    memset(&opts, 0, sizeof opts);
    opts.format = GM_FORMAT_JSON;
    int options_done = 0;
    size_t shard_k = 0, shard_n = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!options_done && strcmp(a, "--") == 0) {
            options_done = 1;
        } else if (!options_done && strcmp(a, "--help") == 0) {
            gm_usage(stdout);
            return GM_EXIT_OK;
        } else if (!options_done && strcmp(a, "--version") == 0) {
            puts("granmix " GM_VERSION);
            return GM_EXIT_OK;
        } else if (!options_done && strcmp(a, "--csv") == 0) {
            opts.format = GM_FORMAT_CSV;
        } else if (!options_done && strcmp(a, "--ndjson") == 0) {
            opts.format = GM_FORMAT_NDJSON;
        } else if (!options_done && strcmp(a, "--shard") == 0) {
            unsigned long k = 0, n = 0;
            char tail = 0;
            if (i + 1 >= argc || sscanf(argv[i + 1], "%lu/%lu%c", &k, &n, &tail) != 2 || k < 1 ||
                n < 1 || k > n || n > 100000)
                return gm_usage_error("--shard needs K/N with 1 <= K <= N (got '",
                                      i + 1 < argc ? argv[i + 1] : "", "')");
            shard_k = k;
            shard_n = n;
            i++;
        } else if (!options_done && strcmp(a, "--threads") == 0) {
            char *end = NULL;
            long t = i + 1 < argc ? strtol(argv[i + 1], &end, 10) : 0;
            if (end == NULL || *end != '\0' || t < 1 || t > 1024)
                return gm_usage_error("--threads needs a count in [1, 1024]", "", "");
            opts.simulate_threads = (size_t)t;
            i++;
        } else if (!options_done && strcmp(a, "--compute-seconds") == 0) {
            char *end = NULL;
            double sec = i + 1 < argc ? strtod(argv[i + 1], &end) : 0;
            if (end == NULL || end == argv[i + 1] || *end != '\0' || !(sec >= 1e-3 && sec <= 3600))
                return gm_usage_error("--compute-seconds needs seconds in [0.001, 3600] (got '",
                                      i + 1 < argc ? argv[i + 1] : "", "')");
            opts.compute_seconds = sec;
            i++;
        } else if (!options_done && a[0] == '-' && a[1] != '\0') {
            return gm_usage_error("unknown option '", a, "'");
        } else if (endpoint_name == NULL) {
            endpoint_name = a;
            if (strcmp(a, "merge") == 0)
                return i + 1 < argc ? gm_merge(argc - i - 1, argv + i + 1)
                                    : gm_usage_error("merge needs the shard files", "", "");
        } else if (file == NULL) {
            file = a;
        } else {
            return gm_usage_error("too many arguments (from '", a, "')");
        }
    }
    if (endpoint_name == NULL)
        return gm_usage_error("missing ENDPOINT (temperatures, diffusion, msd, sweep or simulate)",
                              "", "");
    int endpoint = gm_endpoint_from_name(endpoint_name);
    if (endpoint < 0)
        return gm_usage_error("unknown endpoint '", endpoint_name,
                              "' (temperatures, diffusion, msd, sweep or simulate)");
    if (opts.format == GM_FORMAT_NDJSON && endpoint != GM_ENDPOINT_SWEEP)
        return gm_usage_error("--ndjson is for sweeps only", "", "");
    if (shard_n > 0 && endpoint != GM_ENDPOINT_SWEEP)
        return gm_usage_error("--shard is for sweeps only", "", "");

    FILE *in = stdin;
    if (file != NULL && strcmp(file, "-") != 0) {
        in = fopen(file, "rb");
        if (in == NULL) {
            fprintf(stderr, "granmix: cannot open '%s': %s\n", file, strerror(errno));
            return GM_EXIT_USAGE;
        }
    }
    char *body = NULL;
    size_t length = 0;
    int rc = gm_read_all(in, GM_CLI_MAX_BODY, &body, &length);
    int read_errno = errno;
    if (in != stdin)
        fclose(in);
    gm_api_reply reply;
    if (rc < 0) {
        fprintf(stderr, "granmix: cannot read '%s': %s\n", file ? file : "-", strerror(read_errno));
        return GM_EXIT_USAGE;
    }
    if (rc > 0) {
        gm_api_problem_reply(&reply, 413, "payload-too-large", "Request body too large",
                             "the request body is larger than the 8 MiB limit");
    } else if (endpoint == GM_ENDPOINT_SIMULATE) {
        double last = 0;
        opts.simulate_seconds = GM_CLI_SIMULATE_SECONDS;
        opts.progress = gm_simulate_progress;
        opts.progress_ctx = &last;
        gm_api_handle((gm_endpoint)endpoint, body, length, &opts, &reply);
        if (last > 0 && isatty(STDERR_FILENO))
            fputc('\n', stderr);
    } else if (endpoint == GM_ENDPOINT_SWEEP) {
        /* simulations in a sweep run as long as they take, as granmix simulate */
        opts.simulate_seconds = GM_CLI_SIMULATE_SECONDS;
        int status = gm_run_sweep(body, length, &opts, shard_k, shard_n);
        free(body);
        return status;
    } else {
        gm_api_handle((gm_endpoint)endpoint, body, length, &opts, &reply);
    }
    free(body);
    int status = gm_print_reply(&reply);
    gm_api_reply_free(&reply);
    return status;
}
