/* Monte-Carlo states of a colliding pair for the unit tests that check an
 * exact collision integral against an average of the collision rule. */
#ifndef GM_TEST_MC_PAIR_H
#define GM_TEST_MC_PAIR_H

#include <math.h>

#include "core/rng.h"

/* One pre-collision state of a pair (k, i): Maxwellian velocities v
 * (species k) and c (species i) of variance thk and thi per component,
 * Maxwellian spins w1 and w2 of standard deviation swk and swi per
 * component, and a contact vector e uniform on the unit sphere, drawn
 * component by component in that order (the suites' seeds fix their
 * samples).  Returns the approach speed (v - c).e: the pair collides when
 * it is positive, and the kernel of the integrals is its positive part. */
static inline double mc_pair_state(gm_rng *r, double thk, double thi, double swk, double swi,
                                   double v[3], double c[3], double w1[3], double w2[3],
                                   double e[3])
{
    double un = 0, ne = 0;
    for (int a = 0; a < 3; a++) {
        v[a] = sqrt(thk) * gm_rng_normal(r);
        c[a] = sqrt(thi) * gm_rng_normal(r);
        w1[a] = swk * gm_rng_normal(r);
        w2[a] = swi * gm_rng_normal(r);
        e[a] = gm_rng_normal(r);
        ne += e[a] * e[a];
    }
    ne = sqrt(ne);
    for (int a = 0; a < 3; a++) {
        e[a] /= ne;
        un += (v[a] - c[a]) * e[a];
    }
    return un;
}

#endif
