/* One kinetic iterate of the extended model's HCS temperatures
 * (docs/theory.md 6.12), on request.
 *
 * The mixture of Maxwellians (superstat.h) closes the HCS balances of the
 * energies and their squares with an assumed shape.  Every species' own
 * distribution, though, obeys a linear kinetic equation once its partners
 * are given: a tagged particle of species k in the mixture (tracer_hcs.h,
 * gm_tracer_hcs_tagged).  With the partners drawn from the closure's state
 * -- its components exactly as the closure solved them -- the stationary
 * state of that equation is one iterate of the Boltzmann equation from the
 * closure: it has no moment to truncate, and its only approximation is the
 * partners' distribution, which enters each species' energies through the
 * partners' second moments and their correlations (and, for a light
 * species among heavies, barely at all).  Each species' T_tr and T_rot come
 * from it, in the scale of the first species; the cooling rate and the
 * cumulants stay the closure's, and its state is moved to the new
 * temperatures with its shape kept (the drag of the memory is that
 * state's).
 *
 * It costs about a second per species iterated.  On the calibration
 * simulations it was worse than the closure where a spin tail is past the
 * closure's pole (spin_tail.h: the Monte-Carlo's T_rot then has no finite
 * variance), better where the fourth moments are finite (docs/theory.md
 * 6.12), and better for a light species among heavies wherever it was
 * (6.13): the one case the request's default (light_species) applies it
 * to, since there the partners enter the species' energies almost only
 * through their temperatures, which the closure has within a per cent. */
#ifndef GM_SCENE_KINETIC_H
#define GM_SCENE_KINETIC_H

#include "scene.h"

/* Candidate events per species (0.2-0.4 us each): the samples follow from
 * the cost of one (docs/theory.md 6.12 has the error against it). */
#define GM_KINETIC_EVENTS 4e6
#define GM_KINETIC_SAMPLES_MIN 1024
#define GM_KINETIC_SAMPLES_MAX 131072
/* The seed of every iterate: answers are reproducible. */
#define GM_KINETIC_SEED 0x6b696e6574696373u
/* Where the spin's fourth moment diverges, the batch means of T_rot have
 * no finite variance, and their spread understates the error: over six
 * seeds on the paper's Fig. 2 mixture the spread of the light species'
 * T_rot/T_tr was 1.8 times the batches' standard error.  The reported
 * error is the batches' times this. */
#define GM_KINETIC_ERROR_INFLATION 2.0

/* A light species among heavies (gm_scene_is_light_among_heavies): at
 * least this fraction of its collision rate with partners at least this
 * many times heavier.  Written down with docs/theory.md 6.13's conditions,
 * before the simulations that judged it were run. */
#define GM_KINETIC_LIGHT_MASS_RATIO 10.0
#define GM_KINETIC_LIGHT_RATE_FRACTION 0.75

/* The solve itself is declared in scene.h's internal section (scene.c
 * calls them): gm_scene_heavy_spin_tail, gm_scene_is_light_among_heavies,
 * gm_scene_kinetic_species, gm_scene_needs_kinetic_iterate,
 * gm_scene_kinetic_iterate, gm_scene_kinetic_report. */

#endif
