/* A tracer's HCS from its own kinetic equation: tracer_hcs.h. */
#include "tracer_hcs.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "clock.h"
#include "dsmc.h"
#include "rng.h"

/* Why a window: between collisions |c| grows as e^(s/tau0), so the rate
 * bound of the thinning holds only over a bounded stretch; over this share
 * of tau0 it is at most 5 % above the rate at the window's start. */
#define WINDOW_OF_TAU0 0.05

/* One bath species as the thinning sees it. */
typedef struct bath {
    gm_dsmc_pair pair;
    double K;          /* n_i pi sigma_ki^2 g2_ki: rate = K |V - c| */
    double sd_v, sd_w; /* per-component standard deviations of c and w */
    double mean_speed; /* <|c|> = sqrt(8 T/(pi m)), over the components */
    /* a bath species given as components (0: one Maxwellian, sd_v, sd_w):
     * cumulative weights for drawing from f and from |c| f, and each
     * component's standard deviations */
    size_t nc;
    double cum_f[GM_TRACER_HCS_MAX_COMPONENTS], cum_speed[GM_TRACER_HCS_MAX_COMPONENTS];
    double comp_sd_v[GM_TRACER_HCS_MAX_COMPONENTS], comp_sd_w[GM_TRACER_HCS_MAX_COMPONENTS];
} bath;

/* A component drawn with the cumulative weights cum[0..nc). */
static size_t pick_component(gm_rng *rng, const double *cum, size_t nc)
{
    double u = gm_rng_uniform(rng) * cum[nc - 1];
    size_t j = 0;
    while (j + 1 < nc && u >= cum[j])
        j++;
    return j;
}

/* Sums per batch, turned into means and standard errors at the end. */
typedef struct batch_sums {
    double c2, w2, obs_time; /* time integrals of |c|^2, |w|^2 and the time */
    double cR;               /* sum of c(origin).(R(origin + u_D) - R(origin)) */
    double *r2;              /* sum of |R(s_j)|^2, nt entries */
} batch_sums;

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Mean and standard error of GM_TRACER_HCS_BATCHES batch values. */
static void mean_err(const double *x, double *mean, double *se)
{
    const int B = GM_TRACER_HCS_BATCHES;
    double m = 0.0, v = 0.0;
    for (int b = 0; b < B; b++)
        m += x[b];
    m /= B;
    for (int b = 0; b < B; b++)
        v += (x[b] - m) * (x[b] - m);
    *mean = m;
    *se = sqrt(v / ((double)B * (B - 1)));
}

/* The free flight over d (reduced time): the scaled velocity and spin grow
 * by e^(d/tau0), the displacement by int c ds; with observe, the time
 * integrals of |c|^2 and |w|^2 too.  inv_tau0 = xi/2 (0: no cooling). */
static void fly(double d, double inv_tau0, double V[3], double W[3], double R[3], int observe,
                batch_sums *sums)
{
    double x = d * inv_tau0;
    double em1 = expm1(x), grow = 1.0 + em1;
    /* int_0^d e^(u/tau0) du and int_0^d e^(2u/tau0) du, exact as x -> 0
     * (e^(2x) - 1 = (e^x - 1)(e^x + 1): one transcendental call) */
    double i1 = x > 0 ? em1 / inv_tau0 : d;
    double i2 = x > 0 ? 0.5 * em1 * (grow + 1.0) / inv_tau0 : d;
    if (observe) {
        for (int c = 0; c < 3; c++)
            R[c] += V[c] * i1;
        sums->c2 += dot3(V, V) * i2;
        sums->w2 += dot3(W, W) * i2;
        sums->obs_time += d;
    }
    for (int c = 0; c < 3; c++) {
        V[c] *= grow;
        W[c] *= grow;
    }
}

/* A partner of the bath species b for a test particle of velocity V, at the
 * candidate rate K (|V|_bound + <|c|>): with probability |V|/(...) from the
 * Maxwellian f, with <|c|>/(...) from |c| f / <|c|>; accepted with
 * |V - c|/(|V| + |c|).  Accepted partners then have the density K |V - c| f
 * (the sum of the two proposals is K (|V| + |c|) f).  Returns 1 and fills
 * c, w when the candidate is a collision; 0 for a null event (including
 * the bound's excess |V|_bound - |V|). */
static int draw_partner(gm_rng *rng, const bath *bt, const double V[3], double v_bound, double c[3],
                        double w[3])
{
    double speed = sqrt(dot3(V, V));
    double u = gm_rng_uniform(rng) * (v_bound + bt->mean_speed);
    double sd_v = bt->sd_v, sd_w = bt->sd_w;
    if (u < v_bound) {
        if (u >= speed)
            return 0;
        if (bt->nc > 0) {
            size_t j = pick_component(rng, bt->cum_f, bt->nc);
            sd_v = bt->comp_sd_v[j];
            sd_w = bt->comp_sd_w[j];
        }
        for (int k = 0; k < 3; k++)
            c[k] = sd_v * gm_rng_normal(rng);
    } else {
        /* with components: one drawn by its share of <|c|> (w_j sqrt(theta_j)),
         * then the speed-weighted Maxwellian of that component */
        if (bt->nc > 0) {
            size_t j = pick_component(rng, bt->cum_speed, bt->nc);
            sd_v = bt->comp_sd_v[j];
            sd_w = bt->comp_sd_w[j];
        }
        /* speed-weighted Maxwellian: |c|^2 = 2 a (E1 + E2), a = sd_v^2 (the
         * speed density c^3 e^(-c^2/2a) is Gamma(2) in c^2/2a), direction
         * uniform */
        double e1 = -log(gm_rng_uniform_pos(rng)), e2 = -log(gm_rng_uniform_pos(rng));
        double cs = sd_v * sqrt(2.0 * (e1 + e2));
        double z[3], zz;
        do {
            for (int k = 0; k < 3; k++)
                z[k] = gm_rng_normal(rng);
            zz = dot3(z, z);
        } while (zz < 1e-300);
        zz = sqrt(zz);
        for (int k = 0; k < 3; k++)
            c[k] = cs * z[k] / zz;
    }
    double g[3] = {V[0] - c[0], V[1] - c[1], V[2] - c[2]};
    double cs = sqrt(dot3(c, c)), gs = sqrt(dot3(g, g));
    if (!(gs > 0) || gm_rng_uniform(rng) * (speed + cs) >= gs)
        return 0;
    for (int k = 0; k < 3; k++)
        w[k] = sd_w * gm_rng_normal(rng); /* the spin of the same component */
    return 1;
}

/* Runs one test particle from (V, W), left at its last state: warm-up, then
 * the observation to the last stop.
 * The stops are the MSD times s_times and the D grid: time origins every
 * u_D/GM_TRACER_HCS_LAG_SLOTS, each closed u_D later with c(origin).(R -
 * R(origin)) added to sums->cR (GM_TRACER_HCS_ORIGINS origins; many origins
 * per particle amortise its warm-up).  Returns GM_OK. */
static int run_particle(gm_rng *rng, const bath *baths, size_t nb, double inv_tau0, double V[3],
                        double W[3], const double *s_times, size_t nt, double u_D, double warmup,
                        batch_sums *sums, double *collisions, double *events)
{
    enum { SLOTS = GM_TRACER_HCS_LAG_SLOTS, ORIGINS = GM_TRACER_HCS_ORIGINS };
    double R[3] = {0, 0, 0};
    double slot_c[SLOTS][3], slot_R[SLOTS][3];
    double window = inv_tau0 > 0 ? WINDOW_OF_TAU0 / inv_tau0 : INFINITY;
    double grow_window = exp(window * inv_tau0);
    double delta = u_D / SLOTS;
    double s = -warmup;
    size_t j = 0; /* next MSD stop */
    int m = 0;    /* next D grid point, at m delta */
    for (;;) {
        double stop;
        if (s < 0)
            stop = 0.0;
        else {
            double next_t = j < nt ? s_times[j] : INFINITY;
            double next_g = m < ORIGINS + SLOTS ? m * delta : INFINITY;
            stop = next_t < next_g ? next_t : next_g;
            if (!isfinite(stop))
                return GM_OK;
        }
        double h = stop - s < window ? stop - s : window;
        double v_bound = sqrt(dot3(V, V)) * (h == window ? grow_window : exp(h * inv_tau0));
        double rate = 0.0;
        for (size_t b = 0; b < nb; b++)
            rate += baths[b].K * (v_bound + baths[b].mean_speed);
        double dt = -log(gm_rng_uniform_pos(rng)) / rate;
        int observe = s >= 0;
        if (dt >= h) {
            fly(h, inv_tau0, V, W, R, observe, sums);
            s = h == stop - s ? stop : s + h;
            if (s != stop || stop < 0)
                continue;
            while (j < nt && s_times[j] <= s) {
                sums->r2[j] += dot3(R, R);
                j++;
            }
            while (m < ORIGINS + SLOTS && m * delta <= s) {
                int slot = m % SLOTS;
                if (m >= SLOTS) { /* origin m - SLOTS closes */
                    double d[3] = {R[0] - slot_R[slot][0], R[1] - slot_R[slot][1],
                                   R[2] - slot_R[slot][2]};
                    sums->cR += dot3(slot_c[slot], d);
                }
                if (m < ORIGINS) {
                    memcpy(slot_c[slot], V, sizeof slot_c[slot]);
                    memcpy(slot_R[slot], R, sizeof slot_R[slot]);
                }
                m++;
            }
            continue;
        }
        fly(dt, inv_tau0, V, W, R, observe, sums);
        s += dt;
        ++*events;
        /* which bath species: in proportion to its share of the rate */
        double u = gm_rng_uniform(rng) * rate;
        size_t b = 0;
        while (b + 1 < nb && u >= baths[b].K * (v_bound + baths[b].mean_speed)) {
            u -= baths[b].K * (v_bound + baths[b].mean_speed);
            b++;
        }
        double c[3], w[3];
        if (!draw_partner(rng, &baths[b], V, v_bound, c, w))
            continue;
        double g[3] = {V[0] - c[0], V[1] - c[1], V[2] - c[2]}, e[3];
        gm_dsmc_sample_contact(rng, g, e);
        gm_dsmc_collide(&baths[b].pair, e, V, W, c, w, 0);
        ++*collisions;
    }
}

/* Bath species i as its comp->n components: the cumulative weights, each
 * component's standard deviations and the mean speed over them (a species
 * the bath set-up gave no spin keeps none).  Returns 0 when the components
 * are not a distribution (a weight or temperature not finite and >= 0). */
static int set_components(bath *bt, const gm_mixture *mix, size_t i,
                          const gm_tracer_bath_components *comp, double I_i)
{
    size_t nc = comp->n, off = i * nc;
    double f = 0.0, sp = 0.0;
    for (size_t c = 0; c < nc; c++) {
        double w = comp->weight[off + c], tv = comp->theta_v[off + c];
        double tw = comp->theta_w != NULL ? comp->theta_w[off + c] : NAN;
        if (!(w >= 0) || !(tv > 0) || !isfinite(w) || !isfinite(tv))
            return 0;
        f += w;
        sp += w * sqrt(tv);
        bt->cum_f[c] = f;
        bt->cum_speed[c] = sp;
        bt->comp_sd_v[c] = sqrt(tv / mix->mass[i]);
        bt->comp_sd_w[c] = bt->sd_w > 0 && tw > 0 && isfinite(tw) ? sqrt(tw / I_i) : 0.0;
    }
    if (!(f > 0))
        return 0;
    bt->nc = nc;
    bt->mean_speed = sqrt(8.0 / (M_PI * mix->mass[i])) * sp / f;
    return 1;
}

static int solve(const gm_mixture *mix, size_t k, const gm_tracer_bath_components *comp,
                 const double *T_tr, const double *T_rot, double xi, const double *s_times,
                 size_t nt, const gm_tracer_hcs_options *opt, gm_tracer_hcs_result *res,
                 double *msd, double *msd_err, gm_error *err);

double gm_tracer_hcs_event_rate(const gm_mixture *mix, size_t k, const double *T_tr)
{
    size_t n = mix->n;
    double rate = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (mix->density[i] <= 0.0)
            continue;
        double s_ki = mix->sigma_red[k * n + i];
        double K = mix->density[i] * M_PI * s_ki * s_ki * mix->g2[k * n + i];
        rate +=
            K * (sqrt(3.0 * T_tr[k] / mix->mass[k]) + sqrt(8.0 * T_tr[i] / (M_PI * mix->mass[i])));
    }
    return 1.2 *
           rate; /* the window's bound is up to 5 % above the rate, and |V| above sqrt(3T/m) */
}

int gm_tracer_hcs(const gm_mixture *mix, size_t k, const double *T_tr, const double *T_rot,
                  double xi, const double *s_times, size_t nt, const gm_tracer_hcs_options *opt,
                  gm_tracer_hcs_result *res, double *msd, double *msd_err, gm_error *err)
{
    if (k >= mix->n || mix->density[k] != 0.0)
        return gm_fail(err, GM_EINVAL, (int)k, "density", "the tracer solve needs density 0");
    return solve(mix, k, NULL, T_tr, T_rot, xi, s_times, nt, opt, res, msd, msd_err, err);
}

int gm_tracer_hcs_tagged(const gm_mixture *mix, size_t k, const gm_tracer_bath_components *comp,
                         const double *T_tr, const double *T_rot, double xi, const double *s_times,
                         size_t nt, const gm_tracer_hcs_options *opt, gm_tracer_hcs_result *res,
                         double *msd, double *msd_err, gm_error *err)
{
    if (k >= mix->n)
        return gm_fail(err, GM_EINVAL, -1, "", "tagged-particle solve: no such species");
    if (comp != NULL && (comp->n == 0 || comp->n > GM_TRACER_HCS_MAX_COMPONENTS ||
                         comp->weight == NULL || comp->theta_v == NULL))
        return gm_fail(err, GM_EINVAL, (int)k, "", "tagged-particle solve: bad components");
    return solve(mix, k, comp, T_tr, T_rot, xi, s_times, nt, opt, res, msd, msd_err, err);
}

static int solve(const gm_mixture *mix, size_t k, const gm_tracer_bath_components *comp,
                 const double *T_tr, const double *T_rot, double xi, const double *s_times,
                 size_t nt, const gm_tracer_hcs_options *opt, gm_tracer_hcs_result *res,
                 double *msd, double *msd_err, gm_error *err)
{
    const int B = GM_TRACER_HCS_BATCHES;
    size_t n = mix->n;
    if (opt == NULL || opt->samples == 0 || opt->samples % B != 0 || !(opt->warmup > 0) ||
        !(opt->rewarm > 0) || !(opt->u_D > 0) || !(xi >= 0) || !isfinite(xi))
        return gm_fail(err, GM_EINVAL, (int)k, "", "tracer solve: bad options");
    for (size_t j = 0; j < nt; j++)
        if (!(s_times[j] >= 0) || !isfinite(s_times[j]) || (j > 0 && s_times[j] < s_times[j - 1]))
            return gm_fail(err, GM_EINVAL, -1, "times", "tracer solve: times not ascending");
    bath *baths = malloc(n * sizeof *baths);
    double *sums_block = calloc((size_t)B * nt + 1, sizeof *sums_block);
    if (baths == NULL || sums_block == NULL) {
        free(baths);
        free(sums_block);
        return gm_fail(err, GM_ENOMEM, -1, "", "out of memory for the tracer solve");
    }
    size_t nb = 0;
    for (size_t i = 0; i < n; i++) {
        if (mix->density[i] <= 0.0)
            continue;
        bath *bt = &baths[nb++];
        gm_dsmc_pair_init(mix, k, i, &bt->pair);
        double s_ki = mix->sigma_red[k * n + i];
        bt->K = mix->density[i] * M_PI * s_ki * s_ki * mix->g2[k * n + i];
        bt->sd_v = sqrt(T_tr[i] / mix->mass[i]);
        double I_i = mix->inertia[i] * mix->mass[i] * mix->diameter[i] * mix->diameter[i] / 4.0;
        bt->sd_w = mix->rotates[i] && I_i > 0 && isfinite(T_rot[i]) ? sqrt(T_rot[i] / I_i) : 0.0;
        bt->mean_speed = sqrt(8.0 * T_tr[i] / (M_PI * mix->mass[i]));
        bt->nc = 0;
        if (comp != NULL && !set_components(bt, mix, i, comp, I_i)) {
            free(baths);
            free(sums_block);
            return gm_fail(err, GM_EINVAL, (int)i, "",
                           "tagged-particle solve: the bath's components are not a distribution");
        }
    }
    if (nb == 0) {
        free(baths);
        free(sums_block);
        return gm_fail(err, GM_EINVAL, (int)k, "density", "a tracer needs a gas of density > 0");
    }
    double I_k = mix->inertia[k] * mix->mass[k] * mix->diameter[k] * mix->diameter[k] / 4.0;
    int rot = mix->rotates[k] && I_k > 0;
    double sd_v0 = sqrt(T_tr[k] / mix->mass[k]);
    double sd_w0 = rot && isfinite(T_rot[k]) ? sqrt(T_rot[k] / I_k) : 0.0;
    double inv_tau0 = 0.5 * xi;
    double per_batch[3][GM_TRACER_HCS_BATCHES]; /* T_tr, T_rot, D */
    double collisions = 0.0, events = 0.0;
    size_t per = opt->samples / (size_t)B;
    int status = GM_OK;
    for (int b = 0; b < B && status == GM_OK; b++) {
        batch_sums sums = {0, 0, 0, 0, sums_block + (size_t)b * nt};
        gm_rng rng;
        gm_rng_seed(&rng, opt->seed, (uint64_t)b); /* batch b: stream b */
        /* the batch's particles are one chain: the first starts Maxwellian
         * and warms up in full, each next one starts where the last ended
         * (in the stationary state already) after a short re-warm; the
         * batches stay independent, so their spread is still the error */
        double V[3], W[3];
        for (int c = 0; c < 3; c++) {
            V[c] = sd_v0 * gm_rng_normal(&rng);
            W[c] = sd_w0 * gm_rng_normal(&rng);
        }
        for (size_t p = 0; p < per; p++) {
            if (opt->fresh_starts && p > 0)
                for (int c = 0; c < 3; c++) {
                    V[c] = sd_v0 * gm_rng_normal(&rng);
                    W[c] = sd_w0 * gm_rng_normal(&rng);
                }
            status = run_particle(&rng, baths, nb, inv_tau0, V, W, s_times, nt, opt->u_D,
                                  p == 0 || opt->fresh_starts ? opt->warmup : opt->rewarm, &sums,
                                  &collisions, &events);
            if (opt->deadline > 0 && (p & 63) == 63 && gm_clock_seconds() > opt->deadline)
                status = GM_EBUDGET;
            if (status != GM_OK)
                break;
        }
        per_batch[0][b] = mix->mass[k] * sums.c2 / (3.0 * sums.obs_time);
        per_batch[1][b] = I_k * sums.w2 / (3.0 * sums.obs_time);
        per_batch[2][b] = sums.cR / (3.0 * (double)per * GM_TRACER_HCS_ORIGINS);
        for (size_t j = 0; j < nt; j++)
            sums.r2[j] /= (double)per;
    }
    if (status != GM_OK) {
        free(baths);
        free(sums_block);
        return status == GM_EBUDGET
                   ? gm_fail(err, GM_EBUDGET, (int)k, "", "the tracer solve ran out of time")
                   : status;
    }
    mean_err(per_batch[0], &res->T_tr, &res->T_tr_err);
    if (rot)
        mean_err(per_batch[1], &res->T_rot, &res->T_rot_err);
    else
        res->T_rot = res->T_rot_err = NAN;
    mean_err(per_batch[2], &res->D, &res->D_err);
    for (size_t j = 0; j < nt; j++) {
        double x[GM_TRACER_HCS_BATCHES];
        for (int b = 0; b < B; b++)
            x[b] = sums_block[(size_t)b * nt + j];
        mean_err(x, &msd[j], &msd_err[j]);
    }
    res->collisions = collisions;
    res->events = events;
    free(baths);
    free(sums_block);
    return GM_OK;
}
