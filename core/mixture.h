/* The mixture: species properties, per-pair restitution, and the derived pair
 * quantities every formula of the model uses (m_ki, q_ki, alpha_ki, eta_ki,
 * sigma_ki, phi, g2_ki).
 *
 * Life cycle: gm_mixture_alloc, gm_mixture_set_species for every species,
 * gm_mixture_set_restitution (or _set_pair_restitution per pair),
 * gm_mixture_set_pair_correlation, then gm_mixture_prepare, which validates
 * and computes the derived arrays.  After prepare the struct is read-only;
 * any set_* call marks it unprepared again. */
#ifndef GM_MIXTURE_H
#define GM_MIXTURE_H

#include <stddef.h>

#include "status.h"

typedef enum {
    GM_G2_PY = 0,    /* the paper's contact value, eq. g2full */
    GM_G2_DILUTE = 1 /* g2 = 1 */
} gm_pair_correlation;

typedef struct gm_mixture {
    size_t n; /* number of species */

    /* inputs, length n */
    double *mass, *diameter, *density, *inertia; /* inertia: q = 4I/(m sigma^2) */
    /* inputs, n x n, symmetric, row-major [k * n + i] */
    double *eps, *beta;
    gm_pair_correlation pair_correlation;

    /* derived by gm_mixture_prepare; n x n row-major unless noted */
    double packing_fraction; /* phi = (pi/6) sum n_j sigma_j^3 */
    double *m_red;           /* m_ki */
    double *q_red;           /* q_ki (0 when q_k or q_i is 0) */
    double *alpha;           /* alpha_ki = m_ki (1 + eps_ki) */
    double *eta;             /* eta_ki = m_ki q_ki (1 + beta_ki) / (1 + q_ki) */
    double *sigma_red;       /* sigma_ki */
    double *g2;              /* g2(sigma_ki) */
    double *nu_coef; /* nu_ki / sqrt(T_k/m_k + T_i/m_i) = (4 sqrt(2 pi)/3) n_i sigma_ki^2 g2_ki */
    int *rotates;    /* length n: 1 when species k exchanges rotational energy */
    size_t n_rotating;
    double total_density;
    int prepared;
} gm_mixture;

/* Allocates a mixture of n species (1..GM_MAX_SPECIES) with every species
 * mass = diameter = 1, density 0, inertia 2/5, eps = beta = 1, PY g2.
 * Returns NULL on a bad n or out of memory. */
gm_mixture *gm_mixture_alloc(size_t n);
void gm_mixture_free(gm_mixture *mix);

/* Sets species k.  Returns GM_EINVAL (mixture untouched) unless
 * mass > 0, diameter > 0, density >= 0, 0 <= inertia <= 2/3, all finite. */
int gm_mixture_set_species(gm_mixture *mix, size_t k, double mass, double diameter, double density,
                           double inertia, gm_error *err);

/* Sets eps in [0,1] and beta in [-1,1] for every pair. */
int gm_mixture_set_restitution(gm_mixture *mix, double eps, double beta, gm_error *err);

/* Sets eps_ki = eps_ik and beta_ki = beta_ik for one pair. */
int gm_mixture_set_pair_restitution(gm_mixture *mix, size_t k, size_t i, double eps, double beta,
                                    gm_error *err);

void gm_mixture_set_pair_correlation(gm_mixture *mix, gm_pair_correlation model);

/* Validates the whole mixture and computes the derived quantities.
 * GM_EINVAL: total density is 0.  GM_EDOMAIN: phi >= 1 (either g2 model). */
int gm_mixture_prepare(gm_mixture *mix, gm_error *err);

/* As gm_mixture_prepare, but with the contact values g2 (n x n) given
 * instead of computed, and no packing-fraction check: for continuation
 * methods that follow a solution along a path of artificial mixtures. */
int gm_mixture_prepare_with_g2(gm_mixture *mix, const double *g2, gm_error *err);

/* The effective reduced moment of inertia of a pair, eq. for q_ki, with its
 * q -> 0 limit (0).  Exposed for tests. */
double gm_pair_inertia(double q_k, double m_k, double q_i, double m_i);

#endif
