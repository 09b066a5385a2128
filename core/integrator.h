/* The ODE integrators the numerical path offers (GSL's odeiv2 steppers).
 * Its own header because the temperature integrator (evolve) and the scene
 * both name it, and evolve sits below the scene. */
#ifndef GM_INTEGRATOR_H
#define GM_INTEGRATOR_H

typedef enum {
    GM_INTEGRATOR_RK8PD = 0,
    GM_INTEGRATOR_RKF45 = 1,
    GM_INTEGRATOR_RKCK = 2
} gm_integrator;

#endif
