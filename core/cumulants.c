/* The non-Maxwellian HCS: collision integrals and the coupled steady
 * equations (cumulants.h; docs/theory.md 6). */
#include "cumulants.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_multiroots.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "clock.h"
#include "cooling.h"
#include "orientation.h"

/* ---- exact Gaussian averages of polynomials in six quadratic forms -----
 *
 * Fix e = z (the averaged integrand is a rotation scalar, so int de gives
 * 4 pi times its value at one e).  The collision rule then maps three
 * groups of four variables into themselves:
 *   x: (v1x, v2x, u1y, u2y)   y: (v1y, v2y, -u1x, -u2x)   z: (v1z, v2z, u1z, u2z)
 * (u = sigma/2 w, the spin as a contact velocity), since the tangential
 * impulse along x involves only the spin components along y and vice versa,
 * and the normal one only the z velocities.  Every quantity the theory
 * needs is a polynomial of total degree <= DEG in the six quadratic forms
 *   Q = (x1, y1, x2, y2, x1', y1')   (scaled squares before / after)
 * and each form is a sum of one term per group.  The moments of a sum of
 * independent groups are the coefficients of the product of the groups'
 * truncated moment generating polynomials sum_n <Q_a^n>/n! t^n, so each
 * group is averaged on its own, four-dimensional, product rule.  The
 * products of two cumulants (one of each particle: weights of degree 2 in
 * each particle's forms) times the fourth moments need DEG = 6, degree
 * <= 12 in each variable, for which 7-point Gauss-Hermite rules are exact.  The kernel Theta(g_z)
 * g_z is carried by the z group: with g = v1z - v2z and H = (th_i v1z + th_k v2z)/(th_k + th_i)
 * (independent Gaussians), Theta(t) t = (|t| + t)/2 of the standardised t = g/s_g is integrated
 * exactly by a 5-point generalised Gauss-Hermite rule with weight |t| e^{-t^2/2} plus the ordinary
 * rule applied to t p(t).  The x and y groups are equal in law (a quarter turn about e), so their
 * polynomial is computed once and squared. */
#define DEG 6
#define NV 6
#define BASE (DEG + 1)
#define NCODE 117649 /* BASE^NV */
#define NMONO 924    /* monomials of degree <= DEG in NV variables */
#define NRULE 7

typedef struct poly_index {
    int n;                       /* number of monomials of degree <= DEG */
    int code[NMONO];             /* base-BASE exponent codes, ascending */
    int deg[NMONO];              /* total degree */
    int pred[NMONO], var[NMONO]; /* monomial = pred * Q[var] * inv_expo */
    double inv_expo[NMONO];
    double fact[NMONO]; /* prod n_j! */
    int by_deg[NMONO];  /* positions ordered by degree */
    int upto[DEG + 1];  /* monomials of degree <= d: by_deg[0 .. upto[d]) */
    short where[NCODE]; /* code -> position, -1 when above DEG */
} poly_index;

static int pow_base(int j)
{
    int p = 1;
    while (j-- > 0)
        p *= BASE;
    return p;
}

/* keep[code] = 1 for the monomials the productions need and every monomial
 * dividing one of them (defined below, with the polynomials) */
static void needed_codes(unsigned char *keep, int maxwell_only);

/* The monomials of degree <= DEG that the productions use, closed under
 * division (so that the products of the groups' polynomials and the
 * recursion of add_node stay inside): 270 of the 924, far fewer for the
 * Maxwellian productions alone. */
static void index_build(poly_index *ix, unsigned char *keep, int maxwell_only)
{
    needed_codes(keep, maxwell_only);
    ix->n = 0;
    for (int c = 0; c < NCODE; c++) {
        /* prod n_j! in double: with DEG = 6 the digits of a code reach 6,
         * and 6!^6 of a code above DEG would overflow an int */
        int d = 0, r = c, first = -1;
        double f = 1;
        for (int j = 0; j < NV; j++) {
            int e = r % BASE;
            r /= BASE;
            d += e;
            for (int q = 2; q <= e; q++)
                f *= q;
            if (e > 0 && first < 0)
                first = j;
        }
        if (d > DEG || !keep[c]) {
            ix->where[c] = -1;
            continue;
        }
        int p = ix->n++;
        ix->where[c] = (short)p;
        ix->code[p] = c;
        ix->deg[p] = d;
        ix->fact[p] = f;
        ix->var[p] = first;
        if (first >= 0) {
            int e = (c / pow_base(first)) % BASE;
            ix->pred[p] = ix->where[c - pow_base(first)];
            ix->inv_expo[p] = 1.0 / e;
        } else {
            ix->pred[p] = -1;
            ix->inv_expo[p] = 0.0;
        }
    }
    int m = 0;
    for (int d = 0; d <= DEG; d++) {
        for (int p = 0; p < ix->n; p++)
            if (ix->deg[p] == d)
                ix->by_deg[m++] = p;
        ix->upto[d] = m;
    }
}

/* acc += w * Q^n / n! for every monomial n. */
static void add_node(const poly_index *ix, const double Q[NV], double w, double *acc, double *mono)
{
    mono[0] = 1.0;
    acc[0] += w;
    for (int p = 1; p < ix->n; p++) {
        mono[p] = mono[ix->pred[p]] * Q[ix->var[p]] * ix->inv_expo[p];
        acc[p] += w * mono[p];
    }
}

/* c = a * b truncated at DEG (c must not alias a or b). */
static void poly_mul(const poly_index *ix, const double *a, const double *b, double *c)
{
    memset(c, 0, (size_t)ix->n * sizeof *c);
    for (int p = 0; p < ix->n; p++) {
        if (a[p] == 0.0)
            continue;
        int lim = ix->upto[DEG - ix->deg[p]];
        for (int j = 0; j < lim; j++) {
            int q = ix->by_deg[j];
            if (b[q] == 0.0)
                continue;
            /* digits cannot carry: each is <= DEG when the degrees add up */
            int at = ix->where[ix->code[p] + ix->code[q]];
            if (at >= 0)
                c[at] += a[p] * b[q];
        }
    }
}

typedef struct rules {
    double gx[NRULE], gw[NRULE]; /* standard normal: sum gw = 1 */
    double hx[NRULE], hw[NRULE]; /* |t| phi(t) dt */
} rules;

static int rules_init(rules *r)
{
    gsl_integration_fixed_workspace *a =
        gsl_integration_fixed_alloc(gsl_integration_fixed_hermite, NRULE, 0.0, 0.5, 0.0, 0.0);
    gsl_integration_fixed_workspace *b =
        gsl_integration_fixed_alloc(gsl_integration_fixed_hermite, NRULE, 0.0, 0.5, 1.0, 0.0);
    if (a == NULL || b == NULL) {
        gsl_integration_fixed_free(a);
        gsl_integration_fixed_free(b);
        return GM_ENOMEM;
    }
    const double *ax = gsl_integration_fixed_nodes(a), *aw = gsl_integration_fixed_weights(a);
    const double *bx = gsl_integration_fixed_nodes(b), *bw = gsl_integration_fixed_weights(b);
    double norm = 1.0 / sqrt(2.0 * M_PI);
    for (int j = 0; j < NRULE; j++) {
        r->gx[j] = ax[j];
        r->gw[j] = aw[j] * norm;
        r->hx[j] = bx[j];
        r->hw[j] = bw[j] * norm;
    }
    gsl_integration_fixed_free(a);
    gsl_integration_fixed_free(b);
    return GM_OK;
}

typedef struct pair_consts {
    double th_k, th_i, s_k, s_i; /* velocity and contact-spin variances per component */
    double a, b, c;              /* alpha/m_k, eta/m_k, eta/(q_k m_k) */
} pair_consts;

static double sq_over(double x, double var2) { return var2 > 0 ? x * x / var2 : 0.0; }

/* The x group (v1x, v2x, u1y, u2y) at standard normal z: its parts of Q. */
static void group_x(const pair_consts *pc, const double z[4], double Q[NV])
{
    double v1 = sqrt(pc->th_k) * z[0], v2 = sqrt(pc->th_i) * z[1];
    double u1 = sqrt(pc->s_k) * z[2], u2 = sqrt(pc->s_i) * z[3];
    double G = v1 - v2 + u1 + u2;
    double v1p = v1 - pc->b * G, u1p = u1 - pc->c * G;
    Q[0] = sq_over(v1, 2 * pc->th_k);
    Q[1] = sq_over(u1, 2 * pc->s_k);
    Q[2] = sq_over(v2, 2 * pc->th_i);
    Q[3] = sq_over(u2, 2 * pc->s_i);
    Q[4] = sq_over(v1p, 2 * pc->th_k);
    Q[5] = sq_over(u1p, 2 * pc->s_k);
}

/* The z group at (t, h, z3, z4): g = s_g t, H = s_h h. */
static void group_z(const pair_consts *pc, const double z[4], double Q[NV])
{
    double S = pc->th_k + pc->th_i, g = sqrt(S) * z[0];
    double H = sqrt(pc->th_k * pc->th_i / S) * z[1];
    double v1 = H + pc->th_k / S * g, v2 = H - pc->th_i / S * g;
    double u1 = sqrt(pc->s_k) * z[2], u2 = sqrt(pc->s_i) * z[3];
    double v1p = v1 - pc->a * g;
    Q[0] = sq_over(v1, 2 * pc->th_k);
    Q[1] = sq_over(u1, 2 * pc->s_k);
    Q[2] = sq_over(v2, 2 * pc->th_i);
    Q[3] = sq_over(u2, 2 * pc->s_i);
    Q[4] = sq_over(v1p, 2 * pc->th_k);
    Q[5] = Q[1];
}

/* A sparse polynomial term: coefficient times prod Q_j^e_j. */
typedef struct term {
    double coef;
    int e[NV];
} term;

static double expect(const poly_index *ix, const double *M, const term *t, int n_terms)
{
    double s = 0;
    for (int q = 0; q < n_terms; q++) {
        int code = 0;
        for (int j = 0; j < NV; j++)
            code += t[q].e[j] * pow_base(j);
        s += t[q].coef * M[ix->where[code]];
    }
    return s;
}

/* Multiplies the weight polynomial w by the moment difference d. */
static int term_product(const term *w, int nw, const term *d, int nd, term *out)
{
    int n = 0;
    for (int a = 0; a < nw; a++)
        for (int b = 0; b < nd; b++) {
            out[n].coef = w[a].coef * d[b].coef;
            for (int j = 0; j < NV; j++)
                out[n].e[j] = w[a].e[j] + d[b].e[j];
            n++;
        }
    return n;
}

/* S2(Q_j) = 15/8 - 5/2 Q_j + 1/2 Q_j^2 and S1(Q_j)S1(Q_l). */
static int weight_terms(int which, term *w)
{
    memset(w, 0, 4 * sizeof *w);
    if (which == GM_CUM_W_MAXWELL) {
        w[0].coef = 1;
        return 1;
    }
    int second = which >= GM_CUM_W_A20_2;
    int kind = (which - 1) % 3; /* 0: a20, 1: a02, 2: a11 */
    int xv = second ? 2 : 0, yv = second ? 3 : 1;
    if (kind < 2) {
        int j = kind == 0 ? xv : yv;
        w[0].coef = 15.0 / 8.0;
        w[1].coef = -2.5;
        w[1].e[j] = 1;
        w[2].coef = 0.5;
        w[2].e[j] = 2;
        return 3;
    }
    w[0].coef = 9.0 / 4.0;
    w[1].coef = -1.5;
    w[1].e[xv] = 1;
    w[2].coef = -1.5;
    w[2].e[yv] = 1;
    w[3].coef = 1.0;
    w[3].e[xv] = 1;
    w[3].e[yv] = 1;
    return 4;
}

/* psi(Q') - psi(Q) for psi = x, y, x^2, y^2, xy. */
static int psi_terms(int psi, term *d)
{
    memset(d, 0, 2 * sizeof *d);
    d[1].coef = -1;
    switch (psi) {
    case GM_CUM_X:
        d[0].e[4] = 1, d[1].e[0] = 1;
        break;
    case GM_CUM_Y:
        d[0].e[5] = 1, d[1].e[1] = 1;
        break;
    case GM_CUM_XX:
        d[0].e[4] = 2, d[1].e[0] = 2;
        break;
    case GM_CUM_YY:
        d[0].e[5] = 2, d[1].e[1] = 2;
        break;
    default:
        d[0].e[4] = d[0].e[5] = 1, d[1].e[0] = d[1].e[1] = 1;
        break;
    }
    d[0].coef = 1;
    return 2;
}

static void mark_terms(unsigned char *keep, const term *t, int n)
{
    for (int q = 0; q < n; q++) {
        int code = 0;
        for (int j = 0; j < NV; j++)
            code += t[q].e[j] * pow_base(j);
        keep[code] = 1;
    }
}

static void needed_codes(unsigned char *keep, int maxwell_only)
{
    memset(keep, 0, NCODE);
    for (int psi = 0; maxwell_only && psi < GM_CUM_N_PSI; psi++) {
        term d[2];
        int nd = psi_terms(psi, d);
        mark_terms(keep, d, nd);
    }
    for (int psi = 0; !maxwell_only && psi < GM_CUM_N_PSI; psi++) {
        term d[2], w[4], w2[4], w12[16], t[32];
        int nd = psi_terms(psi, d);
        for (int wi = 0; wi < GM_CUM_N_W; wi++) {
            int nw = weight_terms(wi, w);
            int nt = term_product(w, nw, d, nd, t);
            mark_terms(keep, t, nt);
        }
        for (int q = 0; q < 9; q++) {
            int n1 = weight_terms(GM_CUM_W_A20_1 + q / 3, w);
            int n2 = weight_terms(GM_CUM_W_A20_2 + q % 3, w2);
            int n12 = term_product(w, n1, w2, n2, w12);
            int nt = term_product(w12, n12, d, nd, t);
            mark_terms(keep, t, nt);
        }
    }
    /* closed under division: a code's divisors are smaller codes */
    for (int c = NCODE - 1; c > 0; c--) {
        if (!keep[c])
            continue;
        for (int j = 0, r = c; j < NV; j++, r /= BASE)
            if (r % BASE > 0)
                keep[c - pow_base(j)] = 1;
    }
}

typedef struct pair_work {
    int maxwell_only; /* the index holds the Maxwellian productions' monomials only */
    poly_index ix;
    rules r;
    double gx[NMONO], gz[NMONO], gxx[NMONO], M[NMONO], mono[NMONO], gs1[NMONO], gs2[NMONO],
        tmp[NMONO];
} pair_work;

/* P as gm_cumulants_pair; PB (NULL: not computed) as
 * gm_cumulants_pair_products. */
static void pair_eval_at(pair_work *pw, const gm_mixture *mix, size_t k, size_t i, double Ttr_k,
                         double Ttr_i, double Trot_k, double Trot_i,
                         double P[GM_CUM_N_PSI][GM_CUM_N_W], double PB[GM_CUM_N_PSI][3][3]);

static void pair_eval(pair_work *pw, const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                      const double *T_rot, double P[GM_CUM_N_PSI][GM_CUM_N_W],
                      double PB[GM_CUM_N_PSI][3][3])
{
    pair_eval_at(pw, mix, k, i, T_tr[k], T_tr[i], T_rot[k], T_rot[i], P, PB);
}

/* The same with the two particles' temperatures given one by one: a
 * species may meet itself at another temperature. */
static void pair_eval_at(pair_work *pw, const gm_mixture *mix, size_t k, size_t i, double Ttr_k,
                         double Ttr_i, double Trot_k, double Trot_i,
                         double P[GM_CUM_N_PSI][GM_CUM_N_W], double PB[GM_CUM_N_PSI][3][3])
{
    size_t n = mix->n, p = k * n + i;
    memset(P, 0, sizeof(double) * GM_CUM_N_PSI * GM_CUM_N_W);
    if (PB != NULL)
        memset(PB, 0, sizeof(double) * GM_CUM_N_PSI * 9);
    if (mix->nu_coef[p] == 0.0)
        return;
    pair_consts pc;
    pc.th_k = Ttr_k / mix->mass[k];
    pc.th_i = Ttr_i / mix->mass[i];
    pc.s_k = mix->rotates[k] ? Trot_k / (mix->inertia[k] * mix->mass[k]) : 0.0;
    pc.s_i = mix->rotates[i] ? Trot_i / (mix->inertia[i] * mix->mass[i]) : 0.0;
    pc.a = mix->alpha[p] / mix->mass[k];
    pc.b = mix->eta[p] / mix->mass[k];
    pc.c = mix->rotates[k] ? mix->eta[p] / (mix->inertia[k] * mix->mass[k]) : 0.0;
    const poly_index *ix = &pw->ix;
    const rules *r = &pw->r;
    int n3 = pc.s_k > 0 ? NRULE : 1, n4 = pc.s_i > 0 ? NRULE : 1;
    double one_x[1] = {0.0}, one_w[1] = {1.0};
    const double *x3 = n3 > 1 ? r->gx : one_x, *w3 = n3 > 1 ? r->gw : one_w;
    const double *x4 = n4 > 1 ? r->gx : one_x, *w4 = n4 > 1 ? r->gw : one_w;

    memset(pw->gx, 0, sizeof pw->gx);
    memset(pw->gz, 0, sizeof pw->gz);
    memset(pw->gs1, 0, sizeof pw->gs1);
    memset(pw->gs2, 0, sizeof pw->gs2);
    double Q[NV], z[4];
    /* the x group's Q are even under flipping all four of its variables, so
     * v1x takes the rule's non-negative nodes, the positive ones twice */
    for (int j0 = 0; j0 < NRULE; j0++) {
        if (r->gx[j0] < -1e-8)
            continue;
        double fold = r->gx[j0] > 1e-8 ? 2.0 : 1.0, x0 = r->gx[j0] > 1e-8 ? r->gx[j0] : 0.0;
        for (int j1 = 0; j1 < NRULE; j1++)
            for (int j2 = 0; j2 < n3; j2++)
                for (int j3 = 0; j3 < n4; j3++) {
                    double w = fold * r->gw[j0] * r->gw[j1] * w3[j2] * w4[j3];
                    z[0] = x0, z[1] = r->gx[j1], z[2] = x3[j2], z[3] = x4[j3];
                    group_x(&pc, z, Q);
                    add_node(ix, Q, w, pw->gx, pw->mono);
                }
    }
    for (int j0 = 0; j0 < NRULE; j0++)
        for (int j1 = 0; j1 < NRULE; j1++) {
            /* z group: the velocities (g, H) with Theta(t) t = (|t| + t)/2;
             * the spins along e, which the collision leaves, apart */
            z[1] = r->gx[j1], z[2] = z[3] = 0.0;
            z[0] = r->hx[j0];
            group_z(&pc, z, Q);
            add_node(ix, Q, 0.5 * r->hw[j0] * r->gw[j1], pw->gz, pw->mono);
            z[0] = r->gx[j0];
            group_z(&pc, z, Q);
            add_node(ix, Q, 0.5 * r->gw[j0] * r->gx[j0] * r->gw[j1], pw->gz, pw->mono);
        }
    /* u1z enters y1 = y1' only, u2z y2 only */
    for (int j = 0; j < n3; j++) {
        double u = sqrt(pc.s_k) * x3[j];
        double Qs[NV] = {0, sq_over(u, 2 * pc.s_k), 0, 0, 0, sq_over(u, 2 * pc.s_k)};
        add_node(ix, Qs, w3[j], pw->gs1, pw->mono);
    }
    for (int j = 0; j < n4; j++) {
        double u = sqrt(pc.s_i) * x4[j];
        double Qs[NV] = {0, 0, 0, sq_over(u, 2 * pc.s_i), 0, 0};
        add_node(ix, Qs, w4[j], pw->gs2, pw->mono);
    }
    poly_mul(ix, pw->gs1, pw->gz, pw->tmp);
    poly_mul(ix, pw->gs2, pw->tmp, pw->gz);
    poly_mul(ix, pw->gx, pw->gx, pw->gxx);
    poly_mul(ix, pw->gxx, pw->gz, pw->M);
    /* 4 pi n_i sigma^2 g2 and the scale s_g of Theta(g) g */
    double pref =
        4.0 * M_PI * mix->nu_coef[p] * 3.0 / (4.0 * sqrt(2.0 * M_PI)) * sqrt(pc.th_k + pc.th_i);
    for (int q = 0; q < ix->n; q++)
        pw->M[q] *= ix->fact[q] * pref;
    for (int psi = 0; psi < GM_CUM_N_PSI; psi++) {
        if ((psi == GM_CUM_Y || psi == GM_CUM_YY || psi == GM_CUM_XY) && pc.s_k == 0)
            continue;
        term d[2], w[4], t[8];
        int nd = psi_terms(psi, d);
        for (int wi = 0; wi < (pw->maxwell_only ? 1 : GM_CUM_N_W); wi++) {
            int kind = (wi - 1) % 3;
            if (wi != GM_CUM_W_MAXWELL && kind > 0 && (wi < GM_CUM_W_A20_2 ? pc.s_k : pc.s_i) == 0)
                continue;
            int nw = weight_terms(wi, w);
            int nt = term_product(w, nw, d, nd, t);
            P[psi][wi] = expect(ix, pw->M, t, nt);
        }
        /* the products: a cumulant of particle 1 times one of particle 2 */
        for (int q = 0; PB != NULL && !pw->maxwell_only && q < 3; q++)
            for (int q2 = 0; q2 < 3; q2++) {
                if ((q > 0 && pc.s_k == 0) || (q2 > 0 && pc.s_i == 0))
                    continue;
                term w1[4], w2[4], w12[16], t2[32];
                int n1 = weight_terms(GM_CUM_W_A20_1 + q, w1);
                int n2 = weight_terms(GM_CUM_W_A20_2 + q2, w2);
                int n12 = term_product(w1, n1, w2, n2, w12);
                int nt = term_product(w12, n12, d, nd, t2);
                PB[psi][q][q2] = expect(ix, pw->M, t2, nt);
            }
    }
}

static pair_work *pair_work_alloc_for(int maxwell_only)
{
    pair_work *pw = malloc(sizeof *pw);
    unsigned char *keep = malloc(NCODE);
    if (pw == NULL || keep == NULL) {
        free(pw);
        free(keep);
        return NULL;
    }
    pw->maxwell_only = maxwell_only;
    index_build(&pw->ix, keep, maxwell_only);
    free(keep);
    if (rules_init(&pw->r) != GM_OK) {
        free(pw);
        return NULL;
    }
    return pw;
}

static pair_work *pair_work_alloc(void) { return pair_work_alloc_for(0); }

struct gm_cumulants_maxwell_ws {
    pair_work *pw;
};

gm_cumulants_maxwell_ws *gm_cumulants_maxwell_ws_alloc(void)
{
    gm_cumulants_maxwell_ws *w = malloc(sizeof *w);
    if (w == NULL)
        return NULL;
    w->pw = pair_work_alloc_for(1);
    if (w->pw == NULL) {
        free(w);
        return NULL;
    }
    return w;
}

void gm_cumulants_maxwell_ws_free(gm_cumulants_maxwell_ws *w)
{
    if (w != NULL)
        free(w->pw);
    free(w);
}

void gm_cumulants_pair_maxwell(gm_cumulants_maxwell_ws *w, const gm_mixture *mix, size_t k,
                               size_t i, double Ttr_k, double Trot_k, double Ttr_i, double Trot_i,
                               double P[GM_CUM_N_PSI])
{
    double PW[GM_CUM_N_PSI][GM_CUM_N_W];
    pair_eval_at(w->pw, mix, k, i, Ttr_k, Ttr_i, Trot_k, Trot_i, PW, NULL);
    for (int psi = 0; psi < GM_CUM_N_PSI; psi++)
        P[psi] = PW[psi][GM_CUM_W_MAXWELL];
}

void gm_cumulants_pair(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                       const double *T_rot, double P[GM_CUM_N_PSI][GM_CUM_N_W])
{
    pair_work *pw = pair_work_alloc();
    if (pw == NULL) {
        for (int a = 0; a < GM_CUM_N_PSI; a++)
            for (int b = 0; b < GM_CUM_N_W; b++)
                P[a][b] = NAN;
        return;
    }
    pair_eval(pw, mix, k, i, T_tr, T_rot, P, NULL);
    free(pw);
}

void gm_cumulants_pair_products(const gm_mixture *mix, size_t k, size_t i, const double *T_tr,
                                const double *T_rot, double PB[GM_CUM_N_PSI][3][3])
{
    double P[GM_CUM_N_PSI][GM_CUM_N_W];
    pair_work *pw = pair_work_alloc();
    if (pw == NULL) {
        for (int a = 0; a < GM_CUM_N_PSI; a++)
            for (int q = 0; q < 9; q++)
                PB[a][q / 3][q % 3] = NAN;
        return;
    }
    pair_eval(pw, mix, k, i, T_tr, T_rot, P, PB);
    free(pw);
}

double gm_cumulants_a2_smooth(double eps)
{
    return 16.0 * (1.0 - eps) * (1.0 - 2.0 * eps * eps) /
           (81.0 - 17.0 * eps + 30.0 * eps * eps * (1.0 - eps));
}

/* ---- the coupled steady equations ------------------------------------- */

typedef struct hcs_system {
    const gm_mixture *mix;
    pair_work *pw;
    double T1, xi_ref;
    double *T_tr, *T_rot, *a20, *a02, *a11; /* current values, length n each */
    double *P;                              /* n x n x N_PSI x N_W */
    int *slot; /* 3n: cumulant -> unknown of the linear system, or -1 */
    size_t n_temps, n_cum;
    gsl_matrix *A;
    gsl_vector *b, *a;
    gsl_permutation *perm;
    double rcond; /* smallest / largest pivot of the last linear system */
    double *key;  /* n x n x 4: the temperatures each pair's P was computed at */
    double deadline;
    /* the orientation B of rough tracers (orientation.h): NULL when off;
     * O holds each pair's orientation integrals, frozen during one solve */
    double *B, *O;
    int *slotB; /* n: B -> unknown of the linear system, or -1 */
    /* the non-linear theory (products of cumulants kept): PB holds each
     * pair's product integrals (n x n x N_PSI x 3 x 3); the fourth-moment
     * balances are solved by Newton from a_start, with their Maxwellian
     * drive scaled by lambda (continuation from the Maxwellian, lambda 0) */
    int nonlinear;
    double lambda, lambda_ok; /* the drive tried, and the last one solved */
    double *PB, *dJ;          /* dJ: N_PSI x n_cum, workspace */
    gsl_vector *a_start, *F;
    gsl_matrix *Jac;
} hcs_system;

static const double *ori(const hcs_system *sys, size_t k, size_t i)
{
    return sys->O + (k * sys->mix->n + i) * GM_ORI_N_PSI * GM_ORI_N_W;
}

/* Outer unknowns: log T_tr[k] (k >= 1), then log T_rot[k] (rotating k). */
static void unpack(hcs_system *sys, const gsl_vector *x)
{
    const gm_mixture *mix = sys->mix;
    size_t n = mix->n, u = 0;
    sys->T_tr[0] = sys->T1;
    for (size_t k = 1; k < n; k++)
        sys->T_tr[k] = exp(gsl_vector_get(x, u++));
    for (size_t k = 0; k < n; k++)
        sys->T_rot[k] = mix->rotates[k] ? exp(gsl_vector_get(x, u++)) : 0.0;
}

/* Productions of species k, J[psi] and their Maxwellian parts J0[psi]. */
static void productions(const hcs_system *sys, size_t k, double J[GM_CUM_N_PSI],
                        double J0[GM_CUM_N_PSI])
{
    size_t n = sys->mix->n;
    for (int psi = 0; psi < GM_CUM_N_PSI; psi++) {
        double s = 0, s0 = 0;
        for (size_t i = 0; i < n; i++) {
            const double *P = sys->P + ((k * n + i) * GM_CUM_N_PSI + (size_t)psi) * GM_CUM_N_W;
            s0 += P[0];
            s += P[0] + sys->a20[k] * P[1] + sys->a02[k] * P[2] + sys->a11[k] * P[3] +
                 sys->a20[i] * P[4] + sys->a02[i] * P[5] + sys->a11[i] * P[6];
            if (sys->nonlinear) {
                const double *PB = sys->PB + ((k * n + i) * GM_CUM_N_PSI + (size_t)psi) * 9;
                double ak[3] = {sys->a20[k], sys->a02[k], sys->a11[k]};
                double ai[3] = {sys->a20[i], sys->a02[i], sys->a11[i]};
                for (int q = 0; q < 3; q++)
                    for (int r = 0; r < 3; r++)
                        s += ak[q] * ai[r] * PB[3 * q + r];
            }
            if (sys->B != NULL && sys->slotB[k] >= 0)
                s += sys->B[k] * ori(sys, k, i)[psi * GM_ORI_N_W + GM_ORI_W_PHI];
        }
        J[psi] = s;
        J0[psi] = s0;
    }
}

/* The fourth-moment balance c of species k, sum_psi coef[psi] J_k[psi]
 * minus the linearised a x J0 term, is linear in the cumulants; its row of
 * the linear system: A[row][slot] += ..., b[row] = -(Maxwellian part). */
static void balance_row(hcs_system *sys, size_t k, int c, size_t row)
{
    static const double coef[3][GM_CUM_N_PSI] = {
        {-5.0, 0.0, 1.0, 0.0, 0.0}, /* a20: J[xx] - 5 J[x] */
        {0.0, -5.0, 0.0, 1.0, 0.0}, /* a02: J[yy] - 5 J[y] */
        {-1.5, -1.5, 0.0, 0.0, 1.0} /* a11: J[xy] - 3/2 (J[x] + J[y]) */
    };
    const gm_mixture *mix = sys->mix;
    size_t n = mix->n;
    double rhs = 0, j0x = 0, j0y = 0;
    for (size_t i = 0; i < n; i++) {
        for (int psi = 0; psi < GM_CUM_N_PSI; psi++) {
            double w = coef[c][psi];
            if (w == 0.0)
                continue;
            const double *P = sys->P + ((k * n + i) * GM_CUM_N_PSI + (size_t)psi) * GM_CUM_N_W;
            rhs -= w * P[0];
            for (int q = 0; q < 3; q++) {
                int own = sys->slot[3 * k + (size_t)q], other = sys->slot[3 * i + (size_t)q];
                if (own >= 0)
                    *gsl_matrix_ptr(sys->A, row, (size_t)own) += w * P[1 + q];
                if (other >= 0)
                    *gsl_matrix_ptr(sys->A, row, (size_t)other) += w * P[4 + q];
            }
            if (sys->B != NULL && sys->slotB[k] >= 0)
                *gsl_matrix_ptr(sys->A, row, (size_t)sys->slotB[k]) +=
                    w * ori(sys, k, i)[psi * GM_ORI_N_W + GM_ORI_W_PHI];
        }
        const double *Px = sys->P + ((k * n + i) * GM_CUM_N_PSI + GM_CUM_X) * GM_CUM_N_W;
        const double *Py = sys->P + ((k * n + i) * GM_CUM_N_PSI + GM_CUM_Y) * GM_CUM_N_W;
        j0x += Px[0];
        j0y += Py[0];
    }
    double self = c == 0 ? -5.0 * j0x : (c == 1 ? -5.0 * j0y : -1.5 * (j0x + j0y));
    *gsl_matrix_ptr(sys->A, row, (size_t)sys->slot[3 * k + (size_t)c]) += self;
    gsl_vector_set(sys->b, row, rhs);
}

/* The orientation balance of tracer k, J[phi] = -2 xi <phi> = (5/3) B J[x]
 * (phi scales with T_tr T_rot), linearised as the others (B J -> B J0). */
static void orientation_row(hcs_system *sys, size_t k, size_t row)
{
    size_t n = sys->mix->n;
    double rhs = 0, j0x = 0;
    for (size_t i = 0; i < n; i++) {
        const double *O = ori(sys, k, i) + GM_ORI_PHI * GM_ORI_N_W;
        rhs -= O[0];
        for (int q = 0; q < 3; q++) {
            int own = sys->slot[3 * k + (size_t)q];
            if (own >= 0)
                *gsl_matrix_ptr(sys->A, row, (size_t)own) += O[1 + q];
        }
        *gsl_matrix_ptr(sys->A, row, row) += O[GM_ORI_W_PHI];
        j0x += sys->P[((k * n + i) * GM_CUM_N_PSI + GM_CUM_X) * GM_CUM_N_W];
    }
    *gsl_matrix_ptr(sys->A, row, row) -= 5.0 / 3.0 * j0x;
    gsl_vector_set(sys->b, row, rhs);
}

/* The fourth-moment balances of the non-linear theory at the current
 * temperatures, at the cumulants a (the unknowns' vector): F and its
 * Jacobian.  Per species k,
 *   F_a20 = J[xx] - 5 (1 + a20) J[x],  F_a02 = J[yy] - 5 (1 + a02) J[y],
 *   F_a11 = J[xy] - (3/2) (1 + a11) (J[x] + J[y]),
 * with J bilinear in the cumulants of the two partners, minus (1 - lambda)
 * times F at a = 0 (the Maxwellian drive). */
static void nonlinear_balances(hcs_system *sys, const gsl_vector *a, gsl_vector *F, gsl_matrix *Jac)
{
    const gm_mixture *mix = sys->mix;
    size_t n = mix->n, nc = sys->n_cum;
    double J[GM_CUM_N_PSI], *dJ = sys->dJ;
    gsl_matrix_set_zero(Jac);
    for (size_t k = 0; k < n; k++) {
        double ak[3], drive[GM_CUM_N_PSI];
        for (int q = 0; q < 3; q++) {
            int u = sys->slot[3 * k + (size_t)q];
            ak[q] = u >= 0 ? gsl_vector_get(a, (size_t)u) : 0.0;
        }
        memset(dJ, 0, GM_CUM_N_PSI * nc * sizeof *dJ);
        for (int psi = 0; psi < GM_CUM_N_PSI; psi++) {
            double s = 0, s0 = 0;
            double *d = dJ + (size_t)psi * nc;
            for (size_t i = 0; i < n; i++) {
                const double *P = sys->P + ((k * n + i) * GM_CUM_N_PSI + (size_t)psi) * GM_CUM_N_W;
                const double *PB = sys->PB + ((k * n + i) * GM_CUM_N_PSI + (size_t)psi) * 9;
                double ai[3];
                for (int r = 0; r < 3; r++) {
                    int u = sys->slot[3 * i + (size_t)r];
                    ai[r] = u >= 0 ? gsl_vector_get(a, (size_t)u) : 0.0;
                }
                s0 += P[0];
                s += P[0];
                for (int q = 0; q < 3; q++) {
                    s += ak[q] * P[1 + q] + ai[q] * P[4 + q];
                    int own = sys->slot[3 * k + (size_t)q], other = sys->slot[3 * i + (size_t)q];
                    double down = P[1 + q], dother = P[4 + q];
                    for (int r = 0; r < 3; r++) {
                        s += ak[q] * ai[r] * PB[3 * q + r];
                        down += ai[r] * PB[3 * q + r];
                        dother += ak[r] * PB[3 * r + q];
                    }
                    if (own >= 0)
                        d[own] += down;
                    if (other >= 0)
                        d[other] += dother;
                }
            }
            J[psi] = s;
            drive[psi] = s0;
        }
        static const int own_psi[3][2] = {
            {GM_CUM_XX, GM_CUM_X}, {GM_CUM_YY, GM_CUM_Y}, {GM_CUM_XY, -1}};
        for (int c = 0; c < 3; c++) {
            int row = sys->slot[3 * k + (size_t)c];
            if (row < 0)
                continue;
            double f, f0, *jr = gsl_matrix_ptr(Jac, (size_t)row, 0);
            const double *dhi = dJ + (size_t)own_psi[c][0] * nc;
            if (c < 2) {
                int lo = own_psi[c][1];
                const double *dlo = dJ + (size_t)lo * nc;
                f = J[own_psi[c][0]] - 5.0 * (1.0 + ak[c]) * J[lo];
                f0 = drive[own_psi[c][0]] - 5.0 * drive[lo];
                for (size_t u = 0; u < nc; u++)
                    jr[u] = dhi[u] - 5.0 * (1.0 + ak[c]) * dlo[u];
                jr[row] -= 5.0 * J[lo];
            } else {
                const double *dx = dJ + (size_t)GM_CUM_X * nc, *dy = dJ + (size_t)GM_CUM_Y * nc;
                double sum = J[GM_CUM_X] + J[GM_CUM_Y];
                f = J[GM_CUM_XY] - 1.5 * (1.0 + ak[2]) * sum;
                f0 = drive[GM_CUM_XY] - 1.5 * (drive[GM_CUM_X] + drive[GM_CUM_Y]);
                for (size_t u = 0; u < nc; u++)
                    jr[u] = dhi[u] - 1.5 * (1.0 + ak[2]) * (dx[u] + dy[u]);
                jr[row] -= 1.5 * sum;
            }
            gsl_vector_set(F, (size_t)row, f - (1.0 - sys->lambda) * f0);
        }
    }
}

/* Newton's method on the non-linear fourth-moment balances from a_start.
 * GSL_SUCCESS with the cumulants in sys; GSL_ESING or GSL_ENOPROG when it
 * does not converge (no root near a_start). */
static int newton_cumulants(hcs_system *sys)
{
    size_t n = sys->mix->n, nc = sys->n_cum;
    gsl_vector *a = sys->a;
    gsl_vector_memcpy(a, sys->a_start);
    int st = GSL_ENOPROG;
    for (int it = 0; it < 60; it++) {
        nonlinear_balances(sys, a, sys->F, sys->Jac);
        double worst = 0;
        for (size_t u = 0; u < nc; u++)
            worst = fmax(worst, fabs(gsl_vector_get(sys->F, u)));
        if (!isfinite(worst))
            break;
        if (worst <= 1e-14 * sys->xi_ref) {
            st = GSL_SUCCESS;
            break;
        }
        int sign;
        gsl_linalg_LU_decomp(sys->Jac, sys->perm, &sign);
        double umin = INFINITY, umax = 0;
        for (size_t q = 0; q < nc; q++) {
            double dd = fabs(gsl_matrix_get(sys->Jac, q, q));
            umin = fmin(umin, dd);
            umax = fmax(umax, dd);
        }
        sys->rcond = umax > 0 ? umin / umax : 0;
        if (!(sys->rcond > 1e-12)) {
            st = GSL_ESING;
            break;
        }
        gsl_linalg_LU_solve(sys->Jac, sys->perm, sys->F, sys->b);
        double step = 0, size = 0;
        for (size_t u = 0; u < nc; u++) {
            double du = gsl_vector_get(sys->b, u);
            gsl_vector_set(a, u, gsl_vector_get(a, u) - du);
            step = fmax(step, fabs(du));
            size = fmax(size, fabs(gsl_vector_get(a, u)));
        }
        /* a step the size of the cumulants themselves, late: no root near */
        if (!(step < 10.0 + 10.0 * size))
            break;
        if (step <= 1e-12 * (1.0 + size)) {
            /* quadratic convergence: the next step would be at rounding */
            nonlinear_balances(sys, a, sys->F, sys->Jac);
            worst = 0;
            for (size_t u = 0; u < nc; u++)
                worst = fmax(worst, fabs(gsl_vector_get(sys->F, u)));
            st = worst <= 1e-10 * sys->xi_ref ? GSL_SUCCESS : GSL_ENOPROG;
            break;
        }
    }
    if (st != GSL_SUCCESS)
        return st;
    for (size_t k = 0; k < n; k++) {
        double *dst[3] = {&sys->a20[k], &sys->a02[k], &sys->a11[k]};
        for (int c = 0; c < 3; c++) {
            int u = sys->slot[3 * k + (size_t)c];
            *dst[c] = u >= 0 ? gsl_vector_get(a, (size_t)u) : 0.0;
        }
    }
    return GSL_SUCCESS;
}

/* At the current temperatures: every pair's integrals, then the cumulants
 * from the fourth-moment balances (a linear system).  GSL_ESING when that
 * system is singular to working accuracy (the expansion has no answer). */
static int solve_cumulants(hcs_system *sys)
{
    const gm_mixture *mix = sys->mix;
    size_t n = mix->n;
    if (sys->deadline > 0 && gm_clock_seconds() > sys->deadline)
        return GSL_EMAXITER;
    /* a pair is recomputed only when its temperatures moved (a finite
     * difference in one species' temperature touches 2n - 1 of n^2 pairs) */
    for (size_t k = 0; k < n; k++)
        for (size_t i = 0; i < n; i++) {
            double *key = sys->key + 4 * (k * n + i);
            double now[4] = {sys->T_tr[k], sys->T_tr[i], sys->T_rot[k], sys->T_rot[i]};
            if (memcmp(key, now, sizeof now) == 0)
                continue;
            memcpy(key, now, sizeof now);
            pair_eval(sys->pw, mix, k, i, sys->T_tr, sys->T_rot,
                      (double(*)[GM_CUM_N_W])(sys->P + (k * n + i) * GM_CUM_N_PSI * GM_CUM_N_W),
                      sys->nonlinear ? (double(*)[3][3])(sys->PB + (k * n + i) * GM_CUM_N_PSI * 9)
                                     : NULL);
        }
    if (sys->nonlinear)
        return newton_cumulants(sys);
    gsl_matrix_set_zero(sys->A);
    for (size_t k = 0; k < n; k++)
        for (int c = 0; c < 3; c++)
            if (sys->slot[3 * k + (size_t)c] >= 0)
                balance_row(sys, k, c, (size_t)sys->slot[3 * k + (size_t)c]);
    if (sys->B != NULL)
        for (size_t k = 0; k < n; k++)
            if (sys->slotB[k] >= 0)
                orientation_row(sys, k, (size_t)sys->slotB[k]);
    int sign;
    gsl_linalg_LU_decomp(sys->A, sys->perm, &sign);
    /* pivot ratio of the LU factors: a cheap singularity test */
    double umin = INFINITY, umax = 0;
    for (size_t q = 0; q < sys->n_cum; q++) {
        double d = fabs(gsl_matrix_get(sys->A, q, q));
        umin = fmin(umin, d);
        umax = fmax(umax, d);
    }
    sys->rcond = umax > 0 ? umin / umax : 0;
    if (!(sys->rcond > 1e-12))
        return GSL_ESING;
    gsl_linalg_LU_solve(sys->A, sys->perm, sys->b, sys->a);
    for (size_t k = 0; k < n; k++) {
        double *dst[3] = {&sys->a20[k], &sys->a02[k], &sys->a11[k]};
        for (int c = 0; c < 3; c++) {
            int u = sys->slot[3 * k + (size_t)c];
            *dst[c] = u >= 0 ? gsl_vector_get(sys->a, (size_t)u) : 0.0;
        }
        if (sys->B != NULL)
            sys->B[k] = sys->slotB[k] >= 0 ? gsl_vector_get(sys->a, (size_t)sys->slotB[k]) : 0.0;
    }
    return GSL_SUCCESS;
}

/* The temperature balances, with the cumulants solved for: xi_k^tr and
 * xi_k^rot equal to xi_1^tr, relative to the paper's cooling rate. */
static int hcs_f(const gsl_vector *x, void *params, gsl_vector *f)
{
    hcs_system *sys = params;
    const gm_mixture *mix = sys->mix;
    size_t n = mix->n;
    unpack(sys, x);
    int st = solve_cumulants(sys);
    if (st != GSL_SUCCESS)
        return st;
    double J[GM_CUM_N_PSI], J0[GM_CUM_N_PSI], xi0 = 0;
    size_t ut = 0, ur = n - 1;
    int bad = 0;
    for (size_t k = 0; k < n; k++) {
        productions(sys, k, J, J0);
        double xi_tr = -2.0 / 3.0 * J[GM_CUM_X];
        if (k == 0)
            xi0 = xi_tr;
        else
            gsl_vector_set(f, ut++, (xi_tr - xi0) / sys->xi_ref);
        if (mix->rotates[k])
            gsl_vector_set(f, ur++, (-2.0 / 3.0 * J[GM_CUM_Y] - xi0) / sys->xi_ref);
    }
    for (size_t q = 0; q < sys->n_temps; q++)
        bad |= !isfinite(gsl_vector_get(f, q));
    return bad ? GSL_EBADFUNC : GSL_SUCCESS;
}

/* The species whose orientation B is solved for: rough tracers of a gas
 * with some density (their partners are the host species alone). */
static int oriented(const gm_mixture *mix, size_t k)
{
    return mix->rotates[k] && mix->density[k] == 0.0 && mix->total_density > 0.0;
}

/* One hybrid solve of the temperatures from x (the integrals O frozen). */
static int run_hybrid(hcs_system *sys, gsl_multiroot_fsolver *s, gsl_vector *x, gsl_vector *f,
                      size_t *iter, double *resid)
{
    gsl_multiroot_function F = {hcs_f, sys->n_temps, sys};
    int gs = gsl_multiroot_fsolver_set(s, &F, x);
    size_t start = *iter;
    *resid = 0;
    while (gs == GSL_SUCCESS && *iter - start < 100) {
        (*iter)++;
        gs = gsl_multiroot_fsolver_iterate(s);
        if (gs != GSL_SUCCESS || gsl_multiroot_test_residual(s->f, 1e-12) == GSL_SUCCESS)
            break;
    }
    if (gs == GSL_SUCCESS) {
        for (size_t q = 0; q < sys->n_temps; q++)
            *resid = fmax(*resid, fabs(gsl_vector_get(s->f, q)));
        gsl_vector_memcpy(x, s->x);
        gs = hcs_f(s->x, sys, f); /* leaves sys at the solution */
    }
    return gs;
}

/* The temperatures and cumulants at lambda = 1 by continuation from the
 * Maxwellian (lambda = 0: the paper's HCS, every cumulant 0): each step
 * solves the temperatures (GSL hybrids) with Newton on the cumulants from
 * the last accepted step's; a failed step is halved, down to 1/64 (below:
 * the branch from the Maxwellian folds or ends, no solution). */
static int continuation(hcs_system *sys, gsl_multiroot_fsolver *s, gsl_vector *x, gsl_vector *f,
                        size_t *iter, double *resid)
{
    size_t nt = sys->n_temps;
    gsl_vector *x_ok = nt > 0 ? gsl_vector_alloc(nt) : NULL;
    if (nt > 0 && x_ok == NULL)
        return GSL_ENOMEM;
    if (nt > 0)
        gsl_vector_memcpy(x_ok, x);
    gsl_vector_set_zero(sys->a_start);
    double lam = 0.0, h = 1.0;
    int gs = GSL_SUCCESS;
    while (lam < 1.0) {
        sys->lambda = fmin(1.0, lam + h);
        gs = nt > 0 ? run_hybrid(sys, s, x, f, iter, resid) : solve_cumulants(sys);
        if (gs == GSL_SUCCESS && !(*resid <= 1e-9))
            gs = GSL_ENOPROG;
        if (gs == GSL_EMAXITER || gs == GSL_ENOMEM)
            break;
        if (gs == GSL_SUCCESS) {
            lam = sys->lambda_ok = sys->lambda;
            gsl_vector_memcpy(sys->a_start, sys->a);
            if (nt > 0)
                gsl_vector_memcpy(x_ok, x);
            h = fmin(2.0 * h, 1.0);
            continue;
        }
        if (nt > 0)
            gsl_vector_memcpy(x, x_ok);
        h *= 0.5;
        if (h < 1.0 / 64.0)
            break;
    }
    gsl_vector_free(x_ok);
    return gs;
}

int gm_cumulants_hcs(const gm_mixture *mix, double deadline, double *T_tr, double *T_rot,
                     double *a20, double *a02, double *a11, gm_cumulants_result *res, gm_error *err)
{
    return gm_cumulants_hcs_oriented(mix, deadline, T_tr, T_rot, a20, a02, a11, NULL, res, err);
}

static int hcs_solve(const gm_mixture *mix, double deadline, double *T_tr, double *T_rot,
                     double *a20, double *a02, double *a11, double *b, int nonlinear,
                     gm_cumulants_result *res, gm_error *err);

int gm_cumulants_hcs_oriented(const gm_mixture *mix, double deadline, double *T_tr, double *T_rot,
                              double *a20, double *a02, double *a11, double *b,
                              gm_cumulants_result *res, gm_error *err)
{
    return hcs_solve(mix, deadline, T_tr, T_rot, a20, a02, a11, b, 0, res, err);
}

int gm_cumulants_hcs_nonlinear(const gm_mixture *mix, double deadline, double *T_tr, double *T_rot,
                               double *a20, double *a02, double *a11, gm_cumulants_result *res,
                               gm_error *err)
{
    return hcs_solve(mix, deadline, T_tr, T_rot, a20, a02, a11, NULL, 1, res, err);
}
/* The solver's unknowns: log T_tr of species 2..n (species 1 sets the
 * scale), then log T_rot of every rotating species. */
static void pack_log_temperatures(const gm_mixture *mix, const double *T_tr, const double *T_rot,
                                  gsl_vector *x)
{
    size_t v = 0;
    for (size_t k = 1; k < mix->n; k++)
        gsl_vector_set(x, v++, log(T_tr[k]));
    for (size_t k = 0; k < mix->n; k++)
        if (mix->rotates[k])
            gsl_vector_set(x, v++, log(T_rot[k]));
}

static int hcs_solve(const gm_mixture *mix, double deadline, double *T_tr, double *T_rot,
                     double *a20, double *a02, double *a11, double *b, int nonlinear,
                     gm_cumulants_result *res, gm_error *err)
{
    size_t n = mix->n, nrot = mix->n_rotating, nori = 0;
    if (b != NULL)
        for (size_t k = 0; k < n; k++)
            nori += (size_t)oriented(mix, k);
    hcs_system sys = {.mix = mix,
                      .T1 = T_tr[0],
                      .n_temps = (n - 1) + nrot,
                      .n_cum = n + 2 * nrot + nori,
                      .deadline = deadline,
                      .nonlinear = nonlinear,
                      .lambda = 1.0};
    size_t nt = sys.n_temps;
    sys.pw = pair_work_alloc();
    double *block = malloc((7 * n + n * n * (GM_CUM_N_PSI * GM_CUM_N_W + 4)) * sizeof *block);
    sys.slot = malloc(4 * n * sizeof *sys.slot);
    double *ori_block =
        nori > 0 ? calloc(n + n * n * GM_ORI_N_PSI * GM_ORI_N_W, sizeof(double)) : NULL;
    sys.A = gsl_matrix_alloc(sys.n_cum, sys.n_cum);
    sys.b = gsl_vector_alloc(sys.n_cum);
    sys.a = gsl_vector_alloc(sys.n_cum);
    sys.perm = gsl_permutation_alloc(sys.n_cum);
    gsl_multiroot_fsolver *s =
        nt > 0 ? gsl_multiroot_fsolver_alloc(gsl_multiroot_fsolver_hybrids, nt) : NULL;
    gsl_vector *x = nt > 0 ? gsl_vector_alloc(nt) : NULL;
    gsl_vector *f = nt > 0 ? gsl_vector_alloc(nt) : NULL;
    if (nonlinear) {
        sys.PB = malloc(n * n * GM_CUM_N_PSI * 9 * sizeof *sys.PB);
        sys.dJ = malloc(GM_CUM_N_PSI * sys.n_cum * sizeof *sys.dJ);
        sys.a_start = gsl_vector_calloc(sys.n_cum);
        sys.F = gsl_vector_alloc(sys.n_cum);
        sys.Jac = gsl_matrix_alloc(sys.n_cum, sys.n_cum);
    }
    int status = GM_OK;
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    if (sys.pw == NULL || block == NULL || sys.slot == NULL || (nori > 0 && ori_block == NULL) ||
        sys.A == NULL || sys.b == NULL || sys.a == NULL || sys.perm == NULL ||
        (nt > 0 && (s == NULL || x == NULL || f == NULL)) ||
        (nonlinear && (sys.PB == NULL || sys.dJ == NULL || sys.a_start == NULL || sys.F == NULL ||
                       sys.Jac == NULL))) {
        status = gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the non-Maxwellian HCS");
        goto done;
    }
    sys.T_tr = block;
    sys.T_rot = block + n;
    sys.a20 = block + 2 * n;
    sys.a02 = block + 3 * n;
    sys.a11 = block + 4 * n;
    double *xi_tr = block + 5 * n, *xi_rot = block + 6 * n;
    sys.P = block + 7 * n;
    sys.key = sys.P + n * n * GM_CUM_N_PSI * GM_CUM_N_W;
    for (size_t p = 0; p < 4 * n * n; p++)
        sys.key[p] = NAN; /* never equal: every pair computed once at least */
    int u = 0;
    for (size_t k = 0; k < n; k++) {
        sys.slot[3 * k] = u++;
        sys.slot[3 * k + 1] = mix->rotates[k] ? u++ : -1;
        sys.slot[3 * k + 2] = mix->rotates[k] ? u++ : -1;
    }
    if (nori > 0) {
        sys.slotB = sys.slot + 3 * n;
        sys.B = ori_block;
        sys.O = ori_block + n;
        for (size_t k = 0; k < n; k++)
            sys.slotB[k] = oriented(mix, k) ? u++ : -1;
    }
    /* the paper's cooling rate sets the residuals' scale */
    for (size_t k = 0; k < n; k++) {
        sys.T_tr[k] = T_tr[k];
        sys.T_rot[k] = mix->rotates[k] ? T_rot[k] : 0.0;
    }
    gm_cooling_rates(mix, sys.T_tr, sys.T_rot, xi_tr, xi_rot, NULL, NULL);
    sys.xi_ref = fabs(xi_tr[0]) > 0 ? fabs(xi_tr[0]) : 1.0;

    size_t iter = 0;
    double resid = 0;
    int gs = GSL_SUCCESS;
    if (nt > 0)
        pack_log_temperatures(mix, T_tr, T_rot, x);
    if (nonlinear) {
        gs = continuation(&sys, s, x, f, &iter, &resid);
    } else if (nt == 0) {
        gs = solve_cumulants(&sys);
    } else {
        gs = run_hybrid(&sys, s, x, f, &iter, &resid);
        /* the orientation integrals cost 1.4e6 nodes a pair: computed at the
         * solution, frozen through the next solve, until the tracers'
         * temperatures stand (the change is of first order in B, its
         * integrals' drift of second) */
        for (int pass = 0; nori > 0 && gs == GSL_SUCCESS && pass < 6; pass++) {
            double moved = 0;
            if (deadline > 0 && gm_clock_seconds() > deadline) {
                gs = GSL_EMAXITER;
                break;
            }
            for (size_t k = 0; k < n; k++) {
                if (sys.slotB[k] < 0)
                    continue;
                for (size_t i = 0; i < n; i++)
                    gm_orientation_pair_new(
                        mix, k, i, sys.T_tr, sys.T_rot,
                        (double(*)[GM_ORI_N_W])(sys.O + (k * n + i) * GM_ORI_N_PSI * GM_ORI_N_W));
            }
            double *Tk = malloc(2 * n * sizeof *Tk);
            if (Tk == NULL) {
                gs = GSL_ENOMEM;
                break;
            }
            memcpy(Tk, sys.T_tr, n * sizeof *Tk);
            memcpy(Tk + n, sys.T_rot, n * sizeof *Tk);
            gs = run_hybrid(&sys, s, x, f, &iter, &resid);
            for (size_t k = 0; k < n; k++)
                if (sys.slotB[k] >= 0)
                    moved = fmax(moved, fmax(fabs(sys.T_tr[k] / Tk[k] - 1),
                                             fabs(sys.T_rot[k] / Tk[n + k] - 1)));
            free(Tk);
            if (pass > 0 && moved < 1e-9)
                break;
        }
    }
    if (gs == GSL_EMAXITER) {
        status = gm_fail(err, GM_EBUDGET, -1, "",
                         "the non-Maxwellian HCS of the extended model passed the compute "
                         "deadline after %zu iterations (%zu species: its cost grows as the "
                         "square of the species count); use the paper's model or fewer species",
                         iter, n);
        goto done;
    }
    if (gs != GSL_SUCCESS || !(resid <= 1e-9)) {
        status = gm_fail(err, GM_ENOCONV, -1, "",
                         "the non-Maxwellian HCS (temperatures with the cumulants a20, a02, "
                         "a11) has no solution near the Maxwellian one: %s after %zu "
                         "iterations (residual %.2g of the cooling rate%s); the cumulant "
                         "expansion does not hold for this mixture",
                         gs == GSL_ESING     ? "the fourth-moment balances became singular"
                         : gs == GSL_SUCCESS ? "the solver did not converge"
                                             : gsl_strerror(gs),
                         iter, resid,
                         nonlinear ? "; the branch from the Maxwellian ends before the full "
                                     "inelastic drive"
                                   : "");
        if (nonlinear)
            res->lambda_reached = sys.lambda_ok;
        goto done;
    }
    double J[GM_CUM_N_PSI], J0[GM_CUM_N_PSI];
    productions(&sys, 0, J, J0);
    double largest = 0;
    int which = 0;
    for (size_t k = 0; k < n; k++) {
        double m = fabs(sys.a20[k]);
        if (mix->rotates[k])
            m = fmax(m, fmax(fabs(sys.a02[k]), fabs(sys.a11[k])));
        if (m > largest)
            largest = m, which = (int)k;
    }
    for (size_t k = 0; k < n; k++) {
        T_tr[k] = sys.T_tr[k];
        T_rot[k] = mix->rotates[k] ? sys.T_rot[k] : T_rot[k];
        a20[k] = sys.a20[k];
        a02[k] = mix->rotates[k] ? sys.a02[k] : NAN;
        a11[k] = mix->rotates[k] ? sys.a11[k] : NAN;
        if (b != NULL)
            b[k] = nori > 0 && sys.slotB[k] >= 0 ? gm_orientation_b(sys.B[k]) : NAN;
    }
    res->cooling_rate = -2.0 / 3.0 * J[GM_CUM_X];
    res->largest = largest;
    res->largest_species = which;
    res->iterations = iter;
    res->residual = resid;
    res->lambda_reached = 1.0;
done:
    gsl_set_error_handler(old);
    gsl_vector_free(x);
    gsl_vector_free(f);
    gsl_multiroot_fsolver_free(s);
    gsl_matrix_free(sys.A);
    gsl_vector_free(sys.b);
    gsl_vector_free(sys.a);
    gsl_permutation_free(sys.perm);
    free(sys.slot);
    free(ori_block);
    free(block);
    free(sys.pw);
    free(sys.PB);
    free(sys.dJ);
    gsl_vector_free(sys.a_start);
    gsl_vector_free(sys.F);
    gsl_matrix_free(sys.Jac);
    return status;
}

double gm_cumulants_negative_part(double a20, double a02, double a11)
{
    /* x = u^2: the Maxwellian density of x, 2/sqrt(pi) sqrt(x) e^-x dx,
     * becomes 4/sqrt(pi) u^2 e^-u^2 du, smooth, on [0, 6.5] (the rest is
     * below 1e-17); a midpoint sum of NU nodes, its error set by the kink
     * of max(0, .) (about 1e-4 of nu) */
    enum { NU = 320 };
    const double top = 6.5, h = top / NU, c = 4.0 / sqrt(M_PI) * h;
    double t[NU], w[NU];
    for (int p = 0; p < NU; p++) {
        double u = (p + 0.5) * h;
        t[p] = u * u;
        w[p] = c * u * u * exp(-u * u);
    }
    int rot = isfinite(a02) && isfinite(a11);
    double nu = 0;
    for (int p = 0; p < NU; p++) {
        double x = t[p], s2x = 15.0 / 8.0 - 2.5 * x + 0.5 * x * x, s1x = 1.5 - x;
        if (!rot) {
            nu += w[p] * fmax(0.0, -(1.0 + a20 * s2x));
            continue;
        }
        double base = 1.0 + a20 * s2x, row = 0;
        for (int q = 0; q < NU; q++) {
            double y = t[q], s2y = 15.0 / 8.0 - 2.5 * y + 0.5 * y * y;
            row += w[q] * fmax(0.0, -(base + a02 * s2y + a11 * s1x * (1.5 - y)));
        }
        nu += w[p] * row;
    }
    return nu;
}
