/* granmix-mpi: `granmix simulate` with its replicas spread over MPI ranks.
 *
 *   mpirun -n RANKS granmix-mpi [--threads N] simulate [FILE]
 *
 * Rank 0 reads the request (FILE, or stdin when FILE is absent or "-") and
 * hands it to every rank; each rank runs the whole request path of
 * `granmix simulate` (the same validation, the same theory), and where that
 * path runs the simulation, each rank runs a contiguous block of the
 * replicas on its N threads (gm_dsmc_run_part).  The raw observables of all
 * replicas are gathered on rank 0 in replica order and reduced there
 * (gm_dsmc_reduce), so rank 0 prints exactly the bytes `granmix simulate`
 * prints for the same request, whatever the ranks and threads: a replica's
 * numbers depend on (seed, replica index) only.
 *
 * Failure: after its block, every rank reports its status to every other
 * (one MPI_Allgather); if any failed, no data is gathered, and rank 0 prints
 * the problem document of the lowest failing rank (its message prefixed by
 * the rank) and every rank exits 1.  Nothing is printed before the whole
 * answer is known, so a job never leaves a partial answer.  A rank that
 * dies instead (a signal) makes mpirun end the job; rank 0 prints nothing.
 *
 * Progress (stderr) comes from rank 0 alone and counts its own block.
 *
 * GM_MPI_FAIL_RANK=r makes rank r report an out-of-memory failure instead
 * of running its block: the test suite's way to check the failure path.
 *
 * Exit status: 0 with an answer, 1 with a problem document, 2 on a usage
 * error. */
#include <mpi.h>

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "api/handle.h"
#include "api/simulate_progress.h"
#include "core/dsmc.h"
#include "core/status.h"

#ifndef GM_VERSION
#define GM_VERSION "unknown"
#endif

#define GM_MPI_MAX_BODY ((size_t)8 << 20)

enum { GM_EXIT_OK = 0, GM_EXIT_PROBLEM = 1, GM_EXIT_USAGE = 2 };

typedef struct gm_mpi {
    int rank, size;
    int called;     /* the simulation ran (every rank reaches it or none) */
    int job_status; /* GM_OK, or the status every rank agreed on */
} gm_mpi;

/* What each rank tells the others after its block. */
typedef struct gm_mpi_status {
    int32_t status, species;
    char field[sizeof(((gm_error *)0)->field)];
    char message[GM_ERROR_MESSAGE_SIZE];
} gm_mpi_status;

/* Replicas [first, end) of rank `rank` out of `size`: contiguous blocks
 * whose sizes differ by one at most. */
static void gm_mpi_block(size_t replicas, int rank, int size, size_t *first, size_t *end)
{
    *first = replicas * (size_t)rank / (size_t)size;
    *end = replicas * (size_t)(rank + 1) / (size_t)size;
}

static int gm_mpi_run(void *ctx, const gm_dsmc_params *p, gm_dsmc_result *res, gm_error *err)
{
    gm_mpi *m = ctx;
    m->called = 1;
    memset(res, 0, sizeof *res);
    size_t R = p->replicas, V = gm_dsmc_replica_values(p), first, end;
    gm_mpi_block(R, m->rank, m->size, &first, &end);
    size_t count = end - first, held = m->rank == 0 ? R : count;
    double *store = malloc((held > 0 ? held : 1) * V * sizeof *store);
    uint64_t *tally = calloc(2 * (held > 0 ? held : 1), sizeof *tally);
    gm_dsmc_params local = *p;
    if (m->rank != 0)
        local.progress = NULL;

    gm_error mine;
    gm_error_clear(&mine);
    int status = GM_OK;
    const char *inject = getenv("GM_MPI_FAIL_RANK");
    if (store == NULL || tally == NULL)
        status = gm_fail(&mine, GM_ENOMEM, -1, "", "out of memory for %zu replicas", held);
    else if (inject != NULL && *inject != '\0' && atoi(inject) == m->rank)
        status = gm_fail(&mine, GM_ENOMEM, -1, "",
                         "out of memory for the simulated particles (a failure injected by "
                         "GM_MPI_FAIL_RANK)");
    else
        status = gm_dsmc_run_part(&local, first, count, store + (m->rank == 0 ? first * V : 0),
                                  tally + (m->rank == 0 ? first : 0),
                                  tally + held + (m->rank == 0 ? first : 0), NULL, &mine);

    /* Every rank learns every status before any data moves. */
    gm_mpi_status me, *all = malloc((size_t)m->size * sizeof *all);
    memset(&me, 0, sizeof me);
    me.status = status;
    me.species = mine.species;
    snprintf(me.field, sizeof me.field, "%s", mine.field);
    snprintf(me.message, sizeof me.message, "%s", mine.message);
    if (all == NULL) {
        /* cannot even agree: the job must end, not hang */
        fprintf(stderr, "granmix-mpi: rank %d: out of memory\n", m->rank);
        MPI_Abort(MPI_COMM_WORLD, GM_EXIT_PROBLEM);
    }
    MPI_Allgather(&me, (int)sizeof me, MPI_BYTE, all, (int)sizeof me, MPI_BYTE, MPI_COMM_WORLD);
    int failed = -1;
    for (int r = 0; r < m->size && failed < 0; r++)
        if (all[r].status != GM_OK)
            failed = r;
    if (failed >= 0) {
        gm_fail(err, all[failed].status, all[failed].species, all[failed].field,
                "rank %d of %d: %s", failed, m->size, all[failed].message);
        snprintf(err->field, sizeof err->field, "%s", all[failed].field);
        m->job_status = all[failed].status;
        free(all);
        free(store);
        free(tally);
        return m->job_status;
    }
    free(all);

    /* The raw observables and counters of every replica, in replica order. */
    int *counts = NULL, *displs = NULL;
    if (m->rank == 0) {
        counts = malloc(2 * (size_t)m->size * sizeof *counts);
        if (counts == NULL)
            MPI_Abort(MPI_COMM_WORLD, GM_EXIT_PROBLEM);
        displs = counts + m->size;
    }
    /* counts are in units of one replica's block (a derived type), so
     * that no int overflows for large stores */
    MPI_Datatype block, tallies;
    MPI_Type_contiguous((int)V, MPI_DOUBLE, &block);
    MPI_Type_commit(&block);
    MPI_Type_contiguous(1, MPI_UINT64_T, &tallies);
    MPI_Type_commit(&tallies);
    if (m->rank == 0) {
        for (int r = 0; r < m->size; r++) {
            size_t f, e;
            gm_mpi_block(R, r, m->size, &f, &e);
            counts[r] = (int)(e - f);
            displs[r] = (int)f;
        }
    }
    void *send = m->rank == 0 ? MPI_IN_PLACE : store;
    MPI_Gatherv(send, (int)count, block, store, counts, displs, block, 0, MPI_COMM_WORLD);
    MPI_Gatherv(m->rank == 0 ? MPI_IN_PLACE : tally, (int)count, tallies, tally, counts, displs,
                tallies, 0, MPI_COMM_WORLD);
    MPI_Gatherv(m->rank == 0 ? MPI_IN_PLACE : tally + held, (int)count, tallies, tally + held,
                counts, displs, tallies, 0, MPI_COMM_WORLD);
    MPI_Type_free(&block);
    MPI_Type_free(&tallies);
    free(counts);

    if (m->rank == 0) {
        status = gm_dsmc_reduce(p, store, tally, tally + R, res, err);
    } else {
        /* only rank 0 renders; the others stop the request path here */
        status = gm_fail(err, GM_EBUDGET, -1, "", "rank %d: the answer is rank 0's", m->rank);
    }
    free(store);
    free(tally);
    return status;
}

/* Progress of rank 0's block on stderr, as granmix simulate writes it. */
static int gm_mpi_progress(void *ctx, const gm_dsmc_progress *pr)
{
    char line[256];
    if (gm_simulate_progress_line(line, sizeof line, ctx, "granmix-mpi simulate: rank 0",
                                  "of its replicas", pr, isatty(STDERR_FILENO))) {
        fputs(line, stderr);
        fflush(stderr);
    }
    return 0;
}

static int gm_read_file(const char *file, char **data, size_t *len)
{
    FILE *in = stdin;
    if (file != NULL && strcmp(file, "-") != 0) {
        in = fopen(file, "rb");
        if (in == NULL) {
            fprintf(stderr, "granmix-mpi: cannot open '%s': %s\n", file, strerror(errno));
            return -1;
        }
    }
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap + 1);
    while (buf != NULL) {
        size_t got = fread(buf + n, 1, cap - n, in);
        n += got;
        if (n > GM_MPI_MAX_BODY)
            break;
        if (got == 0)
            break;
        if (n == cap) {
            char *q = realloc(buf, 2 * cap + 1);
            if (q == NULL) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = q;
            cap *= 2;
        }
    }
    int bad = buf == NULL || ferror(in) || n > GM_MPI_MAX_BODY;
    if (in != stdin)
        fclose(in);
    if (bad) {
        fprintf(stderr, "granmix-mpi: cannot read '%s' (at most 8 MiB)\n", file ? file : "-");
        free(buf);
        return -1;
    }
    *data = buf;
    *len = n;
    return 0;
}

static int gm_usage(int rank, const char *why)
{
    if (rank == 0) {
        if (why != NULL)
            fprintf(stderr, "granmix-mpi: %s\n", why);
        fputs("usage: mpirun -n RANKS granmix-mpi [--threads N] simulate [FILE]\n"
              "Runs `granmix simulate` with the replicas spread over the ranks; rank 0 prints\n"
              "the same bytes as granmix simulate for the same request.\n",
              why != NULL ? stderr : stdout);
    }
    return why != NULL ? GM_EXIT_USAGE : GM_EXIT_OK;
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    gm_mpi m = {0, 1, 0, GM_OK};
    MPI_Comm_rank(MPI_COMM_WORLD, &m.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &m.size);

    gm_api_options opts;
    memset(&opts, 0, sizeof opts);
    opts.format = GM_FORMAT_JSON;
    const char *endpoint = NULL, *file = NULL;
    int code = -1;
    for (int i = 1; i < argc && code < 0; i++) {
        if (strcmp(argv[i], "--help") == 0) {
            code = gm_usage(m.rank, NULL);
        } else if (strcmp(argv[i], "--version") == 0) {
            if (m.rank == 0)
                puts("granmix-mpi " GM_VERSION);
            code = GM_EXIT_OK;
        } else if (strcmp(argv[i], "--threads") == 0) {
            char *e = NULL;
            long t = i + 1 < argc ? strtol(argv[i + 1], &e, 10) : 0;
            if (e == NULL || *e != '\0' || t < 1 || t > 1024)
                code = gm_usage(m.rank, "--threads needs a count in [1, 1024]");
            opts.simulate_threads = (size_t)t;
            i++;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            code = gm_usage(m.rank, "unknown option");
        } else if (endpoint == NULL) {
            endpoint = argv[i];
        } else if (file == NULL) {
            file = argv[i];
        } else {
            code = gm_usage(m.rank, "too many arguments");
        }
    }
    if (code < 0 && (endpoint == NULL || strcmp(endpoint, "simulate") != 0))
        code = gm_usage(m.rank, "the only endpoint is simulate");
    if (code >= 0) {
        MPI_Finalize();
        return code;
    }

    /* Rank 0 reads; everyone gets the bytes (stdin reaches rank 0 only). */
    char *body = NULL;
    size_t len = 0;
    long long shared = -1;
    if (m.rank == 0 && gm_read_file(file, &body, &len) == 0)
        shared = (long long)len;
    MPI_Bcast(&shared, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
    if (shared < 0) {
        MPI_Finalize();
        return GM_EXIT_USAGE;
    }
    if (m.rank != 0) {
        len = (size_t)shared;
        body = malloc(len + 1);
        if (body == NULL)
            MPI_Abort(MPI_COMM_WORLD, GM_EXIT_PROBLEM);
    }
    MPI_Bcast(body, (int)len, MPI_BYTE, 0, MPI_COMM_WORLD);

    double last = 0;
    opts.simulate_seconds = 3.2e7; /* as granmix simulate: no limit here */
    opts.simulate_run = gm_mpi_run;
    opts.simulate_run_ctx = &m;
    if (m.rank == 0) {
        opts.progress = gm_mpi_progress;
        opts.progress_ctx = &last;
    }
    gm_api_reply reply;
    gm_api_handle(GM_ENDPOINT_SIMULATE, body, len, &opts, &reply);
    free(body);
    if (m.rank == 0 && last > 0 && isatty(STDERR_FILENO))
        fputc('\n', stderr);

    int status;
    if (m.rank == 0) {
        if (reply.body == NULL) {
            fputs("granmix-mpi: out of memory\n", stderr);
            status = GM_EXIT_PROBLEM;
        } else {
            fwrite(reply.body, 1, reply.length, stdout);
            status = fflush(stdout) != 0   ? GM_EXIT_USAGE
                     : reply.status == 200 ? GM_EXIT_OK
                                           : GM_EXIT_PROBLEM;
        }
    } else if (m.called) {
        status = m.job_status == GM_OK ? GM_EXIT_OK : GM_EXIT_PROBLEM;
    } else {
        status = reply.status == 200 ? GM_EXIT_OK : GM_EXIT_PROBLEM;
    }
    gm_api_reply_free(&reply);
    MPI_Finalize();
    return status;
}
