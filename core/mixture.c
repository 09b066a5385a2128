/* The mixture and its derived pair quantities (the paper's eqs. for m_ki,
 * q_ki, eta_ki and g2full). */
#include "mixture.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "limits.h"

/* nu_ki = NU_PREFACTOR n_i sigma_ki^2 g2_ki sqrt(T_k/m_k + T_i/m_i) */
#define NU_PREFACTOR (4.0 * sqrt(2.0 * M_PI) / 3.0)

gm_mixture *gm_mixture_alloc(size_t n)
{
    if (n == 0 || n > GM_MAX_SPECIES)
        return NULL;
    gm_mixture *mix = calloc(1, sizeof *mix);
    if (mix == NULL)
        return NULL;
    mix->n = n;
    size_t nn = n * n;
    /* One block for all arrays: 4 per-species inputs, 2 pair inputs, 7 derived pair arrays. */
    double *block = calloc(4 * n + 9 * nn, sizeof *block);
    mix->rotates = calloc(n, sizeof *mix->rotates);
    if (block == NULL || mix->rotates == NULL) {
        free(block);
        free(mix->rotates);
        free(mix);
        return NULL;
    }
    mix->mass = block;
    mix->diameter = mix->mass + n;
    mix->density = mix->diameter + n;
    mix->inertia = mix->density + n;
    mix->eps = mix->inertia + n;
    mix->beta = mix->eps + nn;
    mix->m_red = mix->beta + nn;
    mix->q_red = mix->m_red + nn;
    mix->alpha = mix->q_red + nn;
    mix->eta = mix->alpha + nn;
    mix->sigma_red = mix->eta + nn;
    mix->g2 = mix->sigma_red + nn;
    mix->nu_coef = mix->g2 + nn;
    for (size_t k = 0; k < n; k++) {
        mix->mass[k] = 1.0;
        mix->diameter[k] = 1.0;
        mix->inertia[k] = 0.4;
    }
    for (size_t p = 0; p < nn; p++) {
        mix->eps[p] = 1.0;
        mix->beta[p] = 1.0;
    }
    mix->pair_correlation = GM_G2_PY;
    return mix;
}

void gm_mixture_free(gm_mixture *mix)
{
    if (mix == NULL)
        return;
    free(mix->mass); /* the block */
    free(mix->rotates);
    free(mix);
}

int gm_mixture_set_species(gm_mixture *mix, size_t k, double mass, double diameter, double density,
                           double inertia, gm_error *err)
{
    if (k >= mix->n)
        return gm_fail(err, GM_EINVAL, -1, "", "species index %zu out of range", k);
    int sp = (int)k;
    if (!(isfinite(mass) && mass > 0))
        return gm_fail(err, GM_EINVAL, sp, "mass", "mass must be a finite number > 0");
    if (!(isfinite(diameter) && diameter > 0))
        return gm_fail(err, GM_EINVAL, sp, "diameter", "diameter must be a finite number > 0");
    if (!(isfinite(density) && density >= 0))
        return gm_fail(err, GM_EINVAL, sp, "density", "density must be a finite number >= 0");
    if (!(isfinite(inertia) && inertia >= 0 && inertia <= GM_INERTIA_MAX))
        return gm_fail(err, GM_EINVAL, sp, "inertia", "inertia q must lie in [0, 2/3]");
    mix->mass[k] = mass;
    mix->diameter[k] = diameter;
    mix->density[k] = density;
    mix->inertia[k] = inertia;
    mix->prepared = 0;
    return GM_OK;
}

static int check_restitution(double eps, double beta, gm_error *err)
{
    if (!(isfinite(eps) && eps >= 0 && eps <= 1))
        return gm_fail(err, GM_EINVAL, -1, "normal", "normal restitution must lie in [0, 1]");
    if (!(isfinite(beta) && beta >= -1 && beta <= 1))
        return gm_fail(err, GM_EINVAL, -1, "tangential",
                       "tangential restitution must lie in [-1, 1]");
    return GM_OK;
}

int gm_mixture_set_restitution(gm_mixture *mix, double eps, double beta, gm_error *err)
{
    int status = check_restitution(eps, beta, err);
    if (status != GM_OK)
        return status;
    for (size_t p = 0; p < mix->n * mix->n; p++) {
        mix->eps[p] = eps;
        mix->beta[p] = beta;
    }
    mix->prepared = 0;
    return GM_OK;
}

int gm_mixture_set_pair_restitution(gm_mixture *mix, size_t k, size_t i, double eps, double beta,
                                    gm_error *err)
{
    if (k >= mix->n || i >= mix->n)
        return gm_fail(err, GM_EINVAL, -1, "", "pair (%zu, %zu) out of range", k, i);
    int status = check_restitution(eps, beta, err);
    if (status != GM_OK)
        return status;
    mix->eps[k * mix->n + i] = mix->eps[i * mix->n + k] = eps;
    mix->beta[k * mix->n + i] = mix->beta[i * mix->n + k] = beta;
    mix->prepared = 0;
    return GM_OK;
}

void gm_mixture_set_pair_correlation(gm_mixture *mix, gm_pair_correlation model)
{
    mix->pair_correlation = model;
    mix->prepared = 0;
}

/* q_ki = q_k q_i (m_k + m_i) / (q_k m_k + q_i m_i).  Written as
 * 1 / (w_k / q_i + w_i / q_k) with w = m / (m_k + m_i) it has no overflow for
 * extreme masses; either q = 0 gives 0 (the tangential impulse on a particle
 * without moment of inertia vanishes). */
double gm_pair_inertia(double q_k, double m_k, double q_i, double m_i)
{
    if (q_k <= 0 || q_i <= 0)
        return 0.0;
    double w_k = m_k / (m_k + m_i), w_i = m_i / (m_k + m_i);
    return 1.0 / (w_k / q_i + w_i / q_k);
}

static int derive(gm_mixture *mix, const double *g2_given, gm_error *err);

int gm_mixture_prepare(gm_mixture *mix, gm_error *err) { return derive(mix, NULL, err); }

int gm_mixture_prepare_with_g2(gm_mixture *mix, const double *g2, gm_error *err)
{
    return derive(mix, g2, err);
}

/* Validates and computes the derived arrays; with g2_given, uses those
 * contact values instead of the model's and skips the packing check. */
static int derive(gm_mixture *mix, const double *g2_given, gm_error *err)
{
    size_t n = mix->n;
    double total = 0, sum2 = 0, sum3 = 0;
    for (size_t j = 0; j < n; j++) {
        total += mix->density[j];
        sum2 += mix->density[j] * mix->diameter[j] * mix->diameter[j];
        sum3 += mix->density[j] * mix->diameter[j] * mix->diameter[j] * mix->diameter[j];
    }
    if (!(total > 0))
        return gm_fail(err, GM_EINVAL, -1, "density",
                       "the total number density must be > 0 (every species has density 0)");
    double phi = M_PI / 6.0 * sum3;
    if (!isfinite(phi) || !isfinite(sum2))
        return gm_fail(err, GM_EDOMAIN, -1, "density",
                       "the packing fraction overflows the double range");
    /* phi >= 1 is more volume than space (hard spheres jam at 0.64 and
     * cannot exceed 0.74); the PY contact value diverges there too.  The
     * dilute model does not use phi but the mixture is still impossible. */
    if (phi >= 1.0 && g2_given == NULL && mix->pair_correlation == GM_G2_DILUTE)
        return gm_fail(err, GM_EDOMAIN, -1, "density",
                       "packing fraction phi = (pi/6) sum n_j sigma_j^3 = %.6g >= 1 is not a "
                       "valid packing: the particles would fill more than all of space (hard "
                       "spheres cannot exceed 0.74); reduce the densities or diameters",
                       phi);
    if (phi >= 1.0 && g2_given == NULL)
        return gm_fail(err, GM_EDOMAIN, -1, "density",
                       "packing fraction phi = (pi/6) sum n_j sigma_j^3 = %.6g >= 1: more "
                       "particle volume than space, and the contact value g2 diverges; "
                       "reduce the densities or diameters",
                       phi);

    for (size_t k = 0; k < n; k++) {
        mix->rotates[k] = 0;
        for (size_t i = 0; i < n; i++) {
            size_t p = k * n + i;
            double mk = mix->mass[k], mi = mix->mass[i];
            /* m_k m_i / (m_k + m_i) without overflow of the product */
            double m_red = mk / (mk + mi) * mi;
            double q_red = gm_pair_inertia(mix->inertia[k], mk, mix->inertia[i], mi);
            double sigma_red = 0.5 * (mix->diameter[k] + mix->diameter[i]);
            double g2 = 1.0;
            if (g2_given != NULL) {
                g2 = g2_given[p];
            } else if (mix->pair_correlation == GM_G2_PY) {
                double one_minus = 1.0 - phi;
                g2 = 1.0 / one_minus + mix->diameter[k] * mix->diameter[i] * M_PI * sum2 /
                                           (4.0 * sigma_red * one_minus * one_minus);
            }
            /* the rates multiply two reduced masses (alpha^2 V): past 1e+-150
             * that under- or overflows, and the mass unit must change */
            if (!(m_red >= 1e-150 && m_red <= 1e150))
                return gm_fail(err, GM_EDOMAIN, (int)k, "mass",
                               "the reduced mass of species %zu and %zu is %.3g, outside "
                               "[1e-150, 1e150] where products of masses stay in the double "
                               "range; express the masses in a unit closer to them",
                               k + 1, i + 1, m_red);
            mix->m_red[p] = m_red;
            mix->q_red[p] = q_red;
            mix->alpha[p] = m_red * (1.0 + mix->eps[p]);
            mix->eta[p] = m_red * q_red * (1.0 + mix->beta[p]) / (1.0 + q_red);
            mix->sigma_red[p] = sigma_red;
            mix->g2[p] = g2;
            mix->nu_coef[p] = NU_PREFACTOR * mix->density[i] * sigma_red * sigma_red * g2;
            if (!isfinite(mix->nu_coef[p]))
                return gm_fail(err, GM_EDOMAIN, (int)k, "density",
                               "the collision frequency of species %zu with %zu overflows", k, i);
        }
    }
    /* Species k carries rotational energy when some pair with a tangential
     * impulse (eta_ki > 0) involves it and actually collides (a partner
     * with density, or k itself having density so that the partner's
     * collisions with k matter).  Otherwise T_rot is absent. */
    mix->n_rotating = 0;
    for (size_t k = 0; k < n; k++) {
        for (size_t i = 0; i < n; i++) {
            if (mix->eta[k * n + i] > 0 && (mix->density[i] > 0 || mix->density[k] > 0)) {
                mix->rotates[k] = 1;
                break;
            }
        }
        mix->n_rotating += (size_t)mix->rotates[k];
    }
    mix->packing_fraction = phi;
    mix->total_density = total;
    mix->prepared = 1;
    return GM_OK;
}
