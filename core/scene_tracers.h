/* The extended model's HCS of a mixture with tracers (docs/theory.md 6.11):
 * the species of positive density (the hosts) first, by themselves -- a
 * tracer does not act on them, so this is exact -- and then each tracer
 * from its own kinetic equation in their bath (tracer_hcs.h), without a
 * closure.  The solve itself (gm_scene_hcs_with_tracers) is declared in
 * scene.h, which calls it; here are its settings and its model-error
 * estimate. */
#ifndef GM_SCENE_TRACERS_H
#define GM_SCENE_TRACERS_H

#include "calibration.h"
#include "scene.h"

/* Test-particle samples of a tracer solve (a multiple of the batches) and
 * its length in the paper's units: the warm-up in relaxation times of the
 * paper's HCS (docs/theory.md 6.11: the heavy tracer's MSD settles past
 * about 30; each batch's chain warms up so once, and re-warms for one
 * relaxation time between samples), the Green-Kubo length in the
 * tracer's paper tau_v. */
#define GM_TRACER_SAMPLES 2048
#define GM_TRACER_WARMUP_RELAXATIONS 32.0
#define GM_TRACER_GREEN_KUBO_TAU_V 8.0
/* Candidate events a tracer solve may take (0.1-0.2 us each): past
 * this, fewer samples, down to GM_TRACER_SAMPLES_MIN; past that, the
 * closure's answer is kept and says so. */
#define GM_TRACER_EVENTS_MAX 2e7
#define GM_TRACER_SAMPLES_MIN 256
/* The seed of every tracer solve: answers are reproducible. */
#define GM_TRACER_SEED 0x6772616e6d6978u

/* The expected deviation of a kinetic tracer's answer from the simulation
 * beyond its statistical error (temperatures, D, MSD): what the bath's
 * Maxwellian shape and the finite warm-up leave out, the largest measured
 * on the two tracer cases of docs/validation.md in their own HCS
 * (docs/theory.md 6.11), rounded up: temperature ratios +0.7 % and +0.5 %,
 * MSD -3.4 % and -3.5 %, D -3.9 % (the m = 10 tracer; the heavy one's
 * simulated D is known only to about 30 %).  The held-out tracer
 * simulations test it (tests/scripts/test_tracer.sh). */
#define GM_TRACER_DEVIATION_T 0.01
#define GM_TRACER_DEVIATION_D 0.05
#define GM_TRACER_DEVIATION_MSD 0.035

/* The warm-up (collisions per host particle) a simulation needs to check a
 * kinetic tracer in its own HCS: its own collisions count too, and 3000 is
 * about 9 of the heavy tracer's relaxation times, 12000 about 36. */
#define GM_TRACER_CHECK_WARMUP 12000

/* The model-error estimate of a kinetic tracer (calibration.h's form):
 * the deviation above and one standard error rel_err[0..3) (temperatures,
 * D, MSD) added in quadrature, uncertain by as much again. */
void gm_tracer_estimate(const double rel_err[3], gm_cal_estimate *est);

#endif
