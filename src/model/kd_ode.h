/* Internal to src/analysis: the two-force law of the penetration,
 *
 *     z'' = g - c_z z - c_v z'^2,    z(0) = 0, z'(0) = v_i >= 0,
 *
 * z the depth (down positive), until z' returns to 0 (the stop, at depth
 * delta and time t_s), after which the path holds z = delta, z' = 0. It is
 * eq. (4.2) of the paper with c_z = a_z rho_g g/(rho d), c_v = a_v rho_g/(rho
 * d) (src/model/model.c), and eq. (4.1) in the Katsuragi-Durian form with
 * c_z = k/m, c_v = 1/d_1 (src/analysis/trajectory_fit.c).
 *
 * Integration: gsl_odeiv2 rk8pd (Prince-Dormand 8(9)), adaptive, with a
 * per-component error target of IDM__KD_TOLERANCE times the component's
 * natural scale (lengths g/c_z + v_i/sqrt(c_z), times 1/sqrt(c_z)) plus the
 * same fraction of its value. The steps do not depend on the times asked
 * for: each sample is one single rk8pd step from the start of the step that
 * holds it, of the length that reaches it (no longer than the accepted step,
 * so within the tolerance). The stop is found the same way: in the step
 * where z' changes sign, the length of a single step from its start that
 * ends at z' = 0 (Brent's method), so delta and t_s are as accurate as the
 * path itself (~1e-12 relative).
 *
 * With sensitivities the state also carries the derivatives of (z, z') with
 * respect to c_z, c_v and v_i (the variational equations, integrated with
 * the path and under the same error control): the exact Jacobian of a fit.
 * After the stop the held depth's derivatives are those of z at t_s (z' = 0
 * there, so the motion of t_s does not enter).
 */
#ifndef IMPACTDEM_SRC_ANALYSIS_KD_ODE_H
#define IMPACTDEM_SRC_ANALYSIS_KD_ODE_H

#include <stdbool.h>

#include "impactdem/status.h"

#define IDM__KD_TOLERANCE 1e-12

typedef struct idm__kd_law {
    double gravity; /* g, m/s^2 (> 0)                                  */
    double c_z;     /* depth force per unit mass and depth, 1/s^2 (> 0) */
    double c_v;     /* velocity-squared force per unit mass, 1/m (>= 0) */
    double v_i;     /* speed at z = 0, m/s (>= 0)                      */
} idm__kd_law;

/* The state: z, z'; with sensitivities also d(z, z')/dc_z, d(z, z')/dc_v,
 * d(z, z')/dv_i, in that order. */
enum { IDM__KD_STATE = 2, IDM__KD_STATE_SENS = 8 };

typedef struct idm__kd_stop {
    double t_s;                    /* s from z = 0                        */
    double y[IDM__KD_STATE_SENS];  /* state at the stop (y[0] = delta, y[1] = 0) */
    double accel;                  /* z'' just before the stop (g - c_z delta < 0) */
    /* with sensitivities, d z'/d(c_z, c_v, v_i) just before the stop (the
     * held state has 0): the stop moves by dt_s/dq = -dv_dq[q] / accel */
    double dv_dq[3];
    long steps;                    /* accepted rk8pd steps                */
} idm__kd_stop;

/* The path from t = 0 to the stop; the state at the n times t[0..n-1]
 * (s, >= 0, non-decreasing) into y[n * dim], dim = IDM__KD_STATE or
 * IDM__KD_STATE_SENS (y may be NULL when n = 0); the stop into *stop (may
 * be NULL). Errors: IDM_ERR_ARGUMENT for a law outside the ranges above or
 * unsorted times, IDM_ERR_UNSTABLE if no stop after IDM__KD_MAX_STEPS
 * steps or the stepper fails, IDM_ERR_MEMORY. */
#define IDM__KD_MAX_STEPS 10000000L
idm_status idm__kd_solve(const idm__kd_law *law, bool sensitivities, const double *t, int n, double *y,
                         idm__kd_stop *stop);

/* The time (s from z = 0) at which the path first reaches `depth` > 0.
 * *delta (may be NULL) receives the depth of the stop; IDM_ERR_ARGUMENT
 * (no message: the caller words it) if the stop comes first. */
idm_status idm__kd_time_to_depth(const idm__kd_law *law, double depth, double *t, double *delta);

#endif
