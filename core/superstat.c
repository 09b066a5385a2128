/* The HCS as a mixture of Maxwellians (superstat.h): the pair integrals in
 * their polynomial form, the balances over the components, their solve. */
#include "superstat.h"

#include "extended.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_linalg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "clock.h"
#include "cumulants.h"

#define K GM_SUPERSTAT_NODES
#define NPAR 5      /* m1, log s1, m2, log s2, atanh r (logit lam) of a rotating species */
#define NTERM 14    /* polynomial terms of a pair integral, at most (degree 2: 3 + 6 + 5) */
#define NFIT 80     /* exact evaluations a fit uses */
#define NCHECK 20   /* and the further ones it is checked on */
#define START_S 0.3 /* the log-normal's spread and correlation at the start */
#define START_R 0.5
#define START_LAM 0.3 /* the coupled family's lam at the start */
#define MAX_STEPS 80

/* One species pair's integrals of x, y, x^2, y^2, xy (unscaled energies):
 * sqrt(S) sum_j co[j] S^a s1^b s2^c rho^d over its terms. */
typedef struct pair_fit {
    int n[GM_CUM_N_PSI];
    unsigned char ex[GM_CUM_N_PSI][NTERM][4];
    double co[GM_CUM_N_PSI][NTERM];
} pair_fit;

typedef struct ss_system {
    const gm_mixture *mix;
    size_t n, nu;
    size_t off[GM_SUPERSTAT_MAX_SPECIES + 1];
    double z[K], w[K]; /* standard normal Gauss-Hermite rule */
    pair_fit fit[GM_SUPERSTAT_MAX_SPECIES * GM_SUPERSTAT_MAX_SPECIES];
    /* components: species k's K x K (K without rotation) weights and
     * temperatures, at the current parameters */
    size_t nc[GM_SUPERSTAT_MAX_SPECIES];
    double cw[GM_SUPERSTAT_MAX_SPECIES][K * K], ct[GM_SUPERSTAT_MAX_SPECIES][K * K],
        cr[GM_SUPERSTAT_MAX_SPECIES][K * K];
    double energy0;   /* <x> of species 0, which fixes the scale */
    double fit_check; /* the fits' largest relative miss on their check points */
    double deadline;
    int evaluations;
    int family; /* GM_SUPERSTAT_LOGNORMAL or GM_SUPERSTAT_COUPLED */
} ss_system;

static const int degree[GM_CUM_N_PSI] = {1, 1, 2, 2, 2};
static const int decay[GM_CUM_N_PSI] = {1, 1, 2, 2, 2}; /* in units of zeta */

static int psi_needs_rotation(int psi)
{
    return psi == GM_CUM_Y || psi == GM_CUM_YY || psi == GM_CUM_XY;
}

/* The standard normal's Gauss-Hermite rule (sum w = 1), as cumulants.c
 * builds its own: GSL's rule for the weight exp(-x^2/2). */
static int hermite_rule(double *z, double *w)
{
    gsl_integration_fixed_workspace *r =
        gsl_integration_fixed_alloc(gsl_integration_fixed_hermite, K, 0.0, 0.5, 0.0, 0.0);
    if (r == NULL)
        return GM_ENOMEM;
    const double *x = gsl_integration_fixed_nodes(r), *wt = gsl_integration_fixed_weights(r);
    for (size_t i = 0; i < K; i++) {
        z[i] = x[i];
        w[i] = wt[i] / sqrt(2.0 * M_PI);
    }
    gsl_integration_fixed_free(r);
    return GM_OK;
}

/* The terms of psi for the pair (k, i); fills row (may be NULL) at the
 * point (S, rho, sk, si). */
static int pair_terms(const gm_mixture *mix, size_t k, size_t i, int psi, double S, double rho,
                      double sk, double si, double *row, unsigned char ex[][4])
{
    int n = 0, dg = degree[psi];
    for (int a = 0; a <= dg; a++)
        for (int b = 0; a + b <= dg; b++) {
            int c = dg - a - b;
            if ((b > 0 && !mix->rotates[k]) || (c > 0 && !mix->rotates[i]))
                continue;
            for (int d = 0; d <= 2 * a; d++) {
                if (row != NULL)
                    row[n] = sqrt(S) * pow(S, a) * pow(sk, b) * pow(si, c) * pow(rho, d);
                if (ex != NULL)
                    ex[n][0] = (unsigned char)a, ex[n][1] = (unsigned char)b,
                    ex[n][2] = (unsigned char)c, ex[n][3] = (unsigned char)d;
                n++;
            }
        }
    return n;
}

/* Every psi's integral of the fitted pair at (S, rho, sk, si); out[psi]
 * is 0 for a psi the pair has no terms of. */
static void fit_eval(const pair_fit *f, double S, double rho, double sk, double si,
                     double out[GM_CUM_N_PSI])
{
    double pS[3] = {1, S, S * S}, pk[3] = {1, sk, sk * sk}, pi[3] = {1, si, si * si};
    double pr[5] = {1, rho, rho * rho, rho * rho * rho, rho * rho * rho * rho};
    double root = sqrt(S);
    for (int psi = 0; psi < GM_CUM_N_PSI; psi++) {
        double v = 0;
        for (int j = 0; j < f->n[psi]; j++) {
            const unsigned char *e = f->ex[psi][j];
            v += f->co[psi][j] * pS[e[0]] * pk[e[1]] * pi[e[2]] * pr[e[3]];
        }
        out[psi] = root * v;
    }
}

/* A deterministic uniform in (0, 1): the fit's points need no quality. */
static double lcg(unsigned long long *state)
{
    *state = *state * 6364136223846793005ULL + 1442695040888963407ULL;
    return ((double)(*state >> 11) + 0.5) / 9007199254740992.0;
}

static double spin_var(const gm_mixture *mix, size_t k, double T_rot)
{
    return mix->rotates[k] ? T_rot / (mix->inertia[k] * mix->mass[k]) : 0.0;
}

enum { NSAMPLE = NFIT + NCHECK };

/* The exact integrals of the pair (k, i) at NSAMPLE points within a factor
 * e^2 either side of the start: pt[s] = (S, rho, sk, si), u[s][psi] the
 * integral of the unscaled moment. */
static void sample_pair(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                        const double *T_rot, gm_cumulants_maxwell_ws *ws, double pt[][4],
                        double u[][GM_CUM_N_PSI])
{
    unsigned long long state = 0x9E3779B97F4A7C15ULL ^ (k * 131 + i);
    for (int s = 0; s < NSAMPLE; s++) {
        double t1 = T_tr[k] * exp(4.0 * (lcg(&state) - 0.5));
        double r1 = T_rot[k] * exp(4.0 * (lcg(&state) - 0.5));
        double t2 = T_tr[i] * exp(4.0 * (lcg(&state) - 0.5));
        double r2 = T_rot[i] * exp(4.0 * (lcg(&state) - 0.5));
        double P[GM_CUM_N_PSI];
        gm_cumulants_pair_maxwell(ws, mix, k, i, t1, r1, t2, r2, P);
        double S = t1 / mix->mass[k] + t2 / mix->mass[i];
        pt[s][0] = S;
        pt[s][1] = t1 / mix->mass[k] / S;
        pt[s][2] = spin_var(mix, k, r1);
        pt[s][3] = spin_var(mix, i, r2);
        /* P is per scaled moment: x in units of T_tr,k, y of T_rot,k */
        double scale[GM_CUM_N_PSI] = {t1, r1, t1 * t1, r1 * r1, t1 * r1};
        for (int psi = 0; psi < GM_CUM_N_PSI; psi++)
            u[s][psi] = scale[psi] * P[psi];
    }
}

/* The least-squares coefficients of psi's terms over the first NFIT
 * samples (rows scaled to their largest term; singular values below 1e-14
 * of the largest dropped), into f. */
static void fit_psi(const gm_mixture *mix, size_t k, size_t i, int psi, const double pt[][4],
                    const double u[][GM_CUM_N_PSI], pair_fit *f, gsl_matrix *A, gsl_matrix *V,
                    gsl_vector *b, gsl_vector *sv, gsl_vector *work, gsl_vector *c)
{
    int nt = pair_terms(mix, k, i, psi, 1, 0.5, 1, 1, NULL, f->ex[psi]);
    f->n[psi] = nt;
    gsl_matrix_view Av = gsl_matrix_submatrix(A, 0, 0, NFIT, (size_t)nt);
    gsl_matrix_view Vv = gsl_matrix_submatrix(V, 0, 0, (size_t)nt, (size_t)nt);
    gsl_vector_view svv = gsl_vector_subvector(sv, 0, (size_t)nt);
    gsl_vector_view wv = gsl_vector_subvector(work, 0, (size_t)nt);
    gsl_vector_view cv = gsl_vector_subvector(c, 0, (size_t)nt);
    for (int s = 0; s < NFIT; s++) {
        double row[NTERM], big = 0.0;
        pair_terms(mix, k, i, psi, pt[s][0], pt[s][1], pt[s][2], pt[s][3], row, NULL);
        for (int j = 0; j < nt; j++)
            big = fmax(big, fabs(row[j]));
        big = big > 0.0 ? big : 1.0;
        for (int j = 0; j < nt; j++)
            gsl_matrix_set(&Av.matrix, (size_t)s, (size_t)j, row[j] / big);
        gsl_vector_set(b, (size_t)s, u[s][psi] / big);
    }
    gsl_linalg_SV_decomp(&Av.matrix, &Vv.matrix, &svv.vector, &wv.vector);
    double smax = gsl_vector_get(&svv.vector, 0);
    for (int j = 0; j < nt; j++)
        if (gsl_vector_get(&svv.vector, (size_t)j) < 1e-14 * smax)
            gsl_vector_set(&svv.vector, (size_t)j, 0.0);
    gsl_linalg_SV_solve(&Av.matrix, &Vv.matrix, &svv.vector, b, &cv.vector);
    for (int j = 0; j < nt; j++)
        f->co[psi][j] = gsl_vector_get(&cv.vector, (size_t)j);
}

/* Fits every species pair's integrals and checks each fit on the NCHECK
 * samples it did not use. */
static int fit_pairs(ss_system *sys, const double *T_tr, const double *T_rot, gm_error *err)
{
    const gm_mixture *mix = sys->mix;
    size_t n = sys->n;
    gm_cumulants_maxwell_ws *ws = gm_cumulants_maxwell_ws_alloc();
    gsl_matrix *A = gsl_matrix_alloc(NFIT, NTERM), *V = gsl_matrix_alloc(NTERM, NTERM);
    gsl_vector *b = gsl_vector_alloc(NFIT), *sv = gsl_vector_alloc(NTERM),
               *work = gsl_vector_alloc(NTERM), *c = gsl_vector_alloc(NTERM);
    int status = GM_OK;
    if (ws == NULL || A == NULL || V == NULL || b == NULL || sv == NULL || work == NULL ||
        c == NULL)
        status = gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the mixture of Maxwellians");
    double pt[NSAMPLE][4], u[NSAMPLE][GM_CUM_N_PSI];
    for (size_t k = 0; k < n && status == GM_OK; k++)
        for (size_t i = 0; i < n && status == GM_OK; i++) {
            pair_fit *f = &sys->fit[k * n + i];
            sample_pair(mix, k, i, T_tr, T_rot, ws, pt, u);
            for (int psi = 0; psi < GM_CUM_N_PSI; psi++) {
                f->n[psi] = 0;
                if (!psi_needs_rotation(psi) || mix->rotates[k])
                    fit_psi(mix, k, i, psi, pt, u, f, A, V, b, sv, work, c);
            }
            double check = 0.0;
            for (int s = NFIT; s < NSAMPLE; s++) {
                double v[GM_CUM_N_PSI];
                fit_eval(f, pt[s][0], pt[s][1], pt[s][2], pt[s][3], v);
                for (int psi = 0; psi < GM_CUM_N_PSI; psi++) {
                    if (f->n[psi] == 0)
                        continue;
                    if (u[s][psi] != 0.0)
                        check = fmax(check, fabs(v[psi] - u[s][psi]) / fabs(u[s][psi]));
                    else if (v[psi] != 0.0)
                        check = INFINITY;
                }
            }
            sys->fit_check = fmax(sys->fit_check, check);
            if (!(check <= GM_SUPERSTAT_FIT_CHECK))
                status = gm_fail(err, GM_ENOCONV, (int)k, "",
                                 "the pair integrals of species %zu and %zu do not take their "
                                 "polynomial form (relative miss %.2g)",
                                 k + 1, i + 1, check);
        }
    gm_cumulants_maxwell_ws_free(ws);
    gsl_matrix_free(A);
    gsl_matrix_free(V);
    gsl_vector_free(b);
    gsl_vector_free(sv);
    gsl_vector_free(work);
    gsl_vector_free(c);
    return status;
}

/* The two temperatures of a rotating species' component at the nodes
 * (za, zb), from its parameters p = (m1, s1, m2, s2, c) (superstat.h). */
static void component_temps(int family, const double p[5], double za, double zb, double *tv,
                            double *tw)
{
    if (family == GM_SUPERSTAT_COUPLED) {
        double y = exp(p[3] * zb - 0.5 * p[3] * p[3]);
        *tv = exp(p[0] + p[1] * za) * (1.0 - p[4] + p[4] * y);
        *tw = exp(p[2] + p[3] * zb);
        return;
    }
    double r = p[4], r_c = sqrt(1.0 - r * r);
    *tv = exp(p[0] + p[1] * za);
    *tw = exp(p[2] + p[3] * (r * za + r_c * zb));
}

/* The solver's unknowns of a rotating species -> its parameters. */
static void unknowns_to_param(int family, const double *u, double p[5])
{
    p[0] = u[0];
    p[1] = exp(u[1]);
    p[2] = u[2];
    p[3] = exp(u[3]);
    p[4] = family == GM_SUPERSTAT_COUPLED ? 1.0 / (1.0 + exp(-u[4])) : tanh(u[4]);
}

/* Parameters -> components (weights and the two temperatures of each). */
static void components(ss_system *sys, const double *x)
{
    for (size_t k = 0; k < sys->n; k++) {
        const double *u = x + sys->off[k];
        double s1 = exp(u[1]);
        if (!sys->mix->rotates[k]) {
            sys->nc[k] = K;
            for (size_t a = 0; a < K; a++) {
                sys->cw[k][a] = sys->w[a];
                sys->ct[k][a] = exp(u[0] + s1 * sys->z[a]);
                sys->cr[k][a] = 0.0;
            }
            continue;
        }
        double p[5];
        unknowns_to_param(sys->family, u, p);
        sys->nc[k] = K * K;
        for (size_t a = 0; a < K; a++)
            for (size_t b = 0; b < K; b++) {
                size_t c = K * a + b;
                sys->cw[k][c] = sys->w[a] * sys->w[b];
                component_temps(sys->family, p, sys->z[a], sys->z[b], &sys->ct[k][c],
                                &sys->cr[k][c]);
            }
    }
}

/* <x>, <y>, <x^2>, <y^2>, <xy> of species k (energies, not scaled). */
static void species_moments(const ss_system *sys, size_t k, double M[GM_CUM_N_PSI])
{
    memset(M, 0, GM_CUM_N_PSI * sizeof *M);
    for (size_t c = 0; c < sys->nc[k]; c++) {
        double w = sys->cw[k][c], t = sys->ct[k][c], r = sys->cr[k][c];
        M[GM_CUM_X] += w * 1.5 * t;
        M[GM_CUM_Y] += w * 1.5 * r;
        M[GM_CUM_XX] += w * 3.75 * t * t;
        M[GM_CUM_YY] += w * 3.75 * r * r;
        M[GM_CUM_XY] += w * 2.25 * t * r;
    }
}

/* The balances: for each species its equations (production + decay *
 * zeta * moment) / (zeta * moment), and log(<x>_0 / its start value). */
static int balances(ss_system *sys, const double *x, double *F)
{
    if (sys->deadline > 0 && gm_clock_seconds() > sys->deadline)
        return GM_EBUDGET;
    sys->evaluations++;
    components(sys, x);
    const gm_mixture *mix = sys->mix;
    size_t n = sys->n;
    double zeta = exp(x[sys->nu - 1]);
    for (size_t k = 0; k < n; k++) {
        double G[GM_CUM_N_PSI] = {0}, M[GM_CUM_N_PSI];
        species_moments(sys, k, M);
        for (size_t i = 0; i < n; i++) {
            const pair_fit *f = &sys->fit[k * n + i];
            for (size_t c = 0; c < sys->nc[k]; c++) {
                double t1 = sys->ct[k][c] / mix->mass[k];
                double sk = spin_var(mix, k, sys->cr[k][c]);
                for (size_t d = 0; d < sys->nc[i]; d++) {
                    double ww = sys->cw[k][c] * sys->cw[i][d];
                    double S = t1 + sys->ct[i][d] / mix->mass[i], v[GM_CUM_N_PSI];
                    fit_eval(f, S, t1 / S, sk, spin_var(mix, i, sys->cr[i][d]), v);
                    for (int psi = 0; psi < GM_CUM_N_PSI; psi++)
                        G[psi] += ww * v[psi];
                }
            }
        }
        double *Fk = F + sys->off[k];
        int e = 0;
        for (int psi = 0; psi < GM_CUM_N_PSI; psi++) {
            if (psi_needs_rotation(psi) && !mix->rotates[k])
                continue;
            Fk[e++] = (G[psi] + decay[psi] * zeta * M[psi]) / (zeta * M[psi]);
        }
        if (k == 0)
            F[sys->nu - 1] = log(M[GM_CUM_X] / sys->energy0);
    }
    for (size_t j = 0; j < sys->nu; j++)
        if (!isfinite(F[j]))
            return GM_ENOCONV;
    return GM_OK;
}

static int jacobian(ss_system *sys, double *x, const double *F, gsl_matrix *J, double *Fh)
{
    for (size_t j = 0; j < sys->nu; j++) {
        const double h = 1e-6;
        double keep = x[j];
        x[j] = keep + h;
        int status = balances(sys, x, Fh);
        x[j] = keep;
        if (status != GM_OK)
            return status;
        for (size_t i = 0; i < sys->nu; i++)
            gsl_matrix_set(J, i, j, (Fh[i] - F[i]) / h);
    }
    return GM_OK;
}

/* The Newton step J dx = F by SVD (directions below 1e-10 of the largest
 * singular value dropped: near the family's boundary J is nearly singular). */
static void newton_step(const gsl_matrix *J, const double *F, double *dx, gsl_matrix *U,
                        gsl_matrix *V, gsl_vector *sv, gsl_vector *work, size_t nu)
{
    gsl_matrix_memcpy(U, J);
    gsl_linalg_SV_decomp(U, V, sv, work);
    double smax = gsl_vector_get(sv, 0);
    for (size_t i = 0; i < nu; i++)
        if (gsl_vector_get(sv, i) < 1e-10 * smax)
            gsl_vector_set(sv, i, 0.0);
    gsl_vector_const_view Fv = gsl_vector_const_view_array(F, nu);
    gsl_vector_view dv = gsl_vector_view_array(dx, nu);
    gsl_linalg_SV_solve(U, V, sv, &Fv.vector, &dv.vector);
}

static double norm2(const double *v, size_t n)
{
    double s = 0;
    for (size_t i = 0; i < n; i++)
        s += v[i] * v[i];
    return sqrt(s);
}

/* Newton with a first finite-difference Jacobian, Broyden's updates after
 * each accepted step, a fresh Jacobian when a step fails, and a halving
 * line search. */
static int solve(ss_system *sys, double *x, double *resid)
{
    size_t nu = sys->nu;
    double *buf = malloc(5 * nu * sizeof *buf);
    gsl_matrix *J = gsl_matrix_alloc(nu, nu), *U = gsl_matrix_alloc(nu, nu),
               *V = gsl_matrix_alloc(nu, nu);
    gsl_vector *sv = gsl_vector_alloc(nu), *work = gsl_vector_alloc(nu);
    int status = GM_ENOMEM;
    if (buf == NULL || J == NULL || U == NULL || V == NULL || sv == NULL || work == NULL)
        goto done;
    double *F = buf, *Fh = buf + nu, *dx = buf + 2 * nu, *xt = buf + 3 * nu, *Jdx = buf + 4 * nu;
    status = balances(sys, x, F);
    if (status == GM_OK)
        status = jacobian(sys, x, F, J, Fh);
    if (status != GM_OK)
        goto done;
    int fresh = 1;
    double nf = norm2(F, nu);
    for (int step = 0; step < MAX_STEPS && nf > 1e-11; step++) {
        newton_step(J, F, dx, U, V, sv, work, nu);
        double lam = 1.0, nh = 0.0;
        int ok = 0;
        for (int ls = 0; ls < 12 && !ok; ls++, lam *= 0.5) {
            for (size_t j = 0; j < nu; j++)
                xt[j] = x[j] - lam * dx[j];
            status = balances(sys, xt, Fh);
            if (status == GM_EBUDGET)
                goto done;
            nh = status == GM_OK ? norm2(Fh, nu) : INFINITY;
            ok = isfinite(nh) && nh < (1.0 - 0.1 * lam) * nf;
            if (ok)
                break;
        }
        if (!ok) {
            if (fresh)
                break; /* no descent even along a fresh Jacobian's step */
            status = jacobian(sys, x, F, J, Fh);
            if (status != GM_OK)
                break;
            fresh = 1;
            continue;
        }
        /* Broyden: J += (dF - J s) s^T / (s^T s), s = -lam dx */
        double ss = 0.0;
        for (size_t j = 0; j < nu; j++) {
            dx[j] *= -lam;
            ss += dx[j] * dx[j];
        }
        for (size_t i = 0; i < nu; i++) {
            Jdx[i] = 0.0;
            for (size_t j = 0; j < nu; j++)
                Jdx[i] += gsl_matrix_get(J, i, j) * dx[j];
        }
        for (size_t i = 0; i < nu; i++)
            for (size_t j = 0; j < nu; j++)
                gsl_matrix_set(J, i, j,
                               gsl_matrix_get(J, i, j) + (Fh[i] - F[i] - Jdx[i]) * dx[j] / ss);
        fresh = 0;
        memcpy(x, xt, nu * sizeof *x);
        memcpy(F, Fh, nu * sizeof *F);
        nf = nh;
    }
    *resid = nf;
    status = nf < GM_SUPERSTAT_TOLERANCE ? GM_OK : GM_ENOCONV;
done:
    free(buf);
    gsl_matrix_free(J);
    gsl_matrix_free(U);
    gsl_matrix_free(V);
    gsl_vector_free(sv);
    gsl_vector_free(work);
    return status;
}

/* One family's solve from the paper's temperatures (T_tr, T_rot, zeta_start)
 * with a moderate spread: x the unknowns, resid the balances' miss,
 * largest_c the largest |r| (lam) over the rotating species. */
static int solve_family(ss_system *sys, double *x, const double *T_tr, const double *T_rot,
                        double zeta_start, double *resid, double *largest_c)
{
    const gm_mixture *mix = sys->mix;
    for (size_t k = 0; k < sys->n; k++) {
        double *p = x + sys->off[k];
        p[0] = log(T_tr[k]) - START_S * START_S / 2;
        p[1] = log(START_S);
        if (mix->rotates[k]) {
            p[2] = log(T_rot[k]) - START_S * START_S / 2;
            p[3] = log(START_S);
            p[4] = sys->family == GM_SUPERSTAT_COUPLED ? log(START_LAM / (1.0 - START_LAM))
                                                       : atanh(START_R);
        }
    }
    x[sys->nu - 1] = log(zeta_start);
    *resid = NAN;
    int status = solve(sys, x, resid);
    *largest_c = 0.0;
    for (size_t k = 0; k < sys->n; k++)
        if (mix->rotates[k]) {
            double p[5];
            unknowns_to_param(sys->family, x + sys->off[k], p);
            *largest_c = fmax(*largest_c, fabs(p[4]));
        }
    return status;
}

int gm_superstat_hcs(const gm_mixture *mix, double deadline, double zeta_start, double *T_tr,
                     double *T_rot, double *a20, double *a02, double *a11, gm_superstat_result *res,
                     gm_error *err)
{
    size_t n = mix->n;
    if (n > GM_SUPERSTAT_MAX_SPECIES)
        return gm_fail(err, GM_ENOCONV, -1, "",
                       "the mixture of Maxwellians is solved for at most %d species",
                       GM_SUPERSTAT_MAX_SPECIES);
    ss_system *sys = calloc(1, sizeof *sys);
    double *x = NULL;
    if (sys == NULL || hermite_rule(sys->z, sys->w) != GM_OK) {
        free(sys);
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the mixture of Maxwellians");
    }
    sys->mix = mix;
    sys->n = n;
    sys->deadline = deadline;
    for (size_t k = 0; k < n; k++)
        sys->off[k + 1] = sys->off[k] + (mix->rotates[k] ? NPAR : 2);
    sys->nu = sys->off[n] + 1;
    sys->energy0 = 1.5 * T_tr[0];
    /* a failed decomposition is a status here, not an abort (as in
     * cumulants.c); the handler is put back on every way out */
    gsl_error_handler_t *old_handler = gsl_set_error_handler_off();
    int status = fit_pairs(sys, T_tr, T_rot, err);
    if (status != GM_OK)
        goto done;
    x = malloc(sys->nu * sizeof *x);
    if (x == NULL) {
        status = gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the mixture of Maxwellians");
        goto done;
    }
    /* the log-normal family first; where it has no accepted root, the
     * coupled one (superstat.h), from the same pair integrals */
    double resid = NAN, largest_c = 0.0;
    char why[2][160];
    int rotating = 0;
    for (size_t k = 0; k < n; k++)
        rotating |= mix->rotates[k];
    /* without rotation the two families are one */
    int last = rotating ? GM_SUPERSTAT_COUPLED : GM_SUPERSTAT_LOGNORMAL;
    snprintf(why[1], sizeof why[1], "the same (nothing rotates)");
    for (int family = GM_SUPERSTAT_LOGNORMAL; family <= last; family++) {
        sys->family = family;
        status = solve_family(sys, x, T_tr, T_rot, zeta_start, &resid, &largest_c);
        if (status == GM_EBUDGET) {
            status = gm_fail(err, GM_EBUDGET, -1, "",
                             "the time budget ran out in the mixture-of-Maxwellians HCS");
            goto done;
        }
        if (status == GM_ENOMEM) {
            status =
                gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the mixture of Maxwellians");
            goto done;
        }
        double c_max = family == GM_SUPERSTAT_COUPLED ? GM_SUPERSTAT_LAM_MAX : GM_SUPERSTAT_R_MAX;
        if (status != GM_OK)
            snprintf(why[family], sizeof why[family], "no root (the balances miss by %.2g at best)",
                     resid);
        else if (!(largest_c < c_max))
            snprintf(why[family], sizeof why[family], "its root on the family's boundary (%s %.4g)",
                     family == GM_SUPERSTAT_COUPLED ? "lam" : "correlation", largest_c);
        else
            break;
        status = GM_ENOCONV;
    }
    if (status != GM_OK) {
        status = gm_fail(err, GM_ENOCONV, -1, "",
                         "the mixture-of-Maxwellians HCS has, log-normal, %s; coupled, %s", why[0],
                         why[1]);
        goto done;
    }
    components(sys, x);
    /* the state is one of a family T -> c T, zeta -> sqrt(c) zeta: the
     * member whose species 0 has exactly the requested temperature */
    double M0[GM_CUM_N_PSI];
    species_moments(sys, 0, M0);
    double scale = T_tr[0] / (M0[GM_CUM_X] / 1.5);
    for (size_t k = 0; k < n; k++) {
        double M[GM_CUM_N_PSI];
        species_moments(sys, k, M);
        double t = scale * M[GM_CUM_X] / 1.5, r = scale * M[GM_CUM_Y] / 1.5;
        T_tr[k] = k == 0 ? T_tr[0] : t;
        a20[k] = M[GM_CUM_XX] / (3.75 * t * t) - 1.0;
        if (mix->rotates[k]) {
            T_rot[k] = r;
            a02[k] = M[GM_CUM_YY] / (3.75 * r * r) - 1.0;
            a11[k] = M[GM_CUM_XY] / (2.25 * t * r) - 1.0;
        } else {
            a02[k] = a11[k] = NAN;
        }
    }
    res->cooling_rate = sqrt(scale) * exp(x[sys->nu - 1]);
    for (size_t k = 0; k < n; k++) {
        const double *p = x + sys->off[k];
        int rotates = mix->rotates[k];
        res->param[k][0] = p[0] + log(scale);
        res->param[k][1] = exp(p[1]);
        double q[5] = {0};
        if (rotates)
            unknowns_to_param(sys->family, p, q);
        res->param[k][2] = rotates ? p[2] + log(scale) : 0.0;
        res->param[k][3] = q[3];
        res->param[k][4] = q[4];
    }
    res->family = sys->family;
    res->residual = resid;
    res->largest_r = largest_c;
    res->evaluations = sys->evaluations;
    res->fit_check = sys->fit_check;
done:
    gsl_set_error_handler(old_handler);
    free(x);
    free(sys);
    return status;
}

/* The velocity temperatures of species k's components in the state param
 * and their weights: K nodes where theta_v depends on z1 alone (no rotation,
 * or the log-normal), K x K in the coupled family. */
static size_t velocity_nodes(const gm_mixture *mix, size_t k, int family,
                             const double param[GM_SUPERSTAT_MAX_SPECIES][5], const double *z,
                             const double *w, double *wt, double *T)
{
    const double *p = param[k];
    if (!mix->rotates[k] || family != GM_SUPERSTAT_COUPLED) {
        for (size_t a = 0; a < K; a++) {
            wt[a] = w[a];
            T[a] = exp(p[0] + p[1] * z[a]);
        }
        return K;
    }
    for (size_t a = 0; a < K; a++)
        for (size_t b = 0; b < K; b++) {
            double tw;
            wt[K * a + b] = w[a] * w[b];
            component_temps(family, p, z[a], z[b], &T[K * a + b], &tw);
        }
    return K * K;
}

double gm_superstat_drag(const gm_mixture *mix, size_t k, int family,
                         const double param[GM_SUPERSTAT_MAX_SPECIES][5])
{
    double z[K], w[K];
    if (hermite_rule(z, w) != GM_OK)
        return NAN;
    size_t n = mix->n;
    double wk[K * K], Tk[K * K], wi[K * K], Ti[K * K], mean = 0.0;
    size_t nk = velocity_nodes(mix, k, family, param, z, w, wk, Tk);
    for (size_t a = 0; a < nk; a++)
        mean += wk[a] * Tk[a];
    double nu = 0.0;
    for (size_t i = 0; i < n; i++) {
        size_t p = k * n + i;
        double q = mix->q_red[p];
        double bracket = 1.0 + mix->eps[p] + q * (1.0 + mix->beta[p]) / (1.0 + q);
        double A = mix->m_red[p] / mix->mass[k] * mix->nu_coef[p] * bracket;
        size_t ni = velocity_nodes(mix, i, family, param, z, w, wi, Ti);
        double avg = 0.0;
        for (size_t a = 0; a < nk; a++)
            for (size_t d = 0; d < ni; d++)
                avg += wk[a] * wi[d] * Tk[a] * sqrt(Tk[a] / mix->mass[k] + Ti[d] / mix->mass[i]);
        nu += A * avg / mean;
    }
    return nu;
}

double gm_superstat_dephased(const gm_mixture *mix, size_t k, int family,
                             const double param[GM_SUPERSTAT_MAX_SPECIES][5], double S,
                             double kappa)
{
    double z[K], w[K];
    if (hermite_rule(z, w) != GM_OK)
        return NAN;
    double inertia = 0.25 * mix->inertia[k] * mix->mass[k] * mix->diameter[k] * mix->diameter[k];
    double num = 0.0, den = 0.0;
    for (size_t a = 0; a < K; a++)
        for (size_t b = 0; b < K; b++) {
            double wt = w[a] * w[b], theta_v, theta_w;
            component_temps(family, param[k], z[a], z[b], &theta_v, &theta_w);
            double omega0 = sqrt(2.0 * theta_w / inertia);
            num += wt * theta_v * gm_precession_dephased(S / (kappa * omega0));
            den += wt * theta_v;
        }
    return num / den;
}

size_t gm_superstat_components(const gm_mixture *mix, size_t k, int family,
                               const double param[GM_SUPERSTAT_MAX_SPECIES][5], double *weight,
                               double *theta_v, double *theta_w)
{
    double z[K], w[K];
    if (hermite_rule(z, w) != GM_OK)
        return 0;
    const double *p = param[k];
    for (size_t a = 0; a < K; a++)
        for (size_t b = 0; b < K; b++) {
            size_t c = K * a + b;
            weight[c] = w[a] * w[b];
            if (mix->rotates[k])
                component_temps(family, p, z[a], z[b], &theta_v[c], &theta_w[c]);
            else {
                theta_v[c] = exp(p[0] + p[1] * z[a]);
                theta_w[c] = NAN;
            }
        }
    return K * K;
}
