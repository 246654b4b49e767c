/* impactdem: the paper's phenomenological model of the penetration, eq. (4.2)
 * of Seguin et al. (EPL 2009):
 *
 *     dv/dt = g - a_z (rho_g g / (rho d)) z - a_v (rho_g / (rho d)) v^2,
 *
 * z the depth of the sphere bottom below the initial surface (down positive),
 * v = dz/dt the downward speed, from z = 0, v = v_i at first contact, until
 * v returns to 0: the stop, at depth delta and time t_s. The paper's
 * prefactors are a_z = 1 and a_v = 0.8.
 *
 * rho_g enters only through the ratio R = rho / rho_g, so the model is given
 * by (d, R, g, a_z, a_v). Scales: tau_z = sqrt(R d / g), V = sqrt(R g d),
 * tau_v = R d / v_i; in the units (R d, tau_z, V) the equation is
 * u' = 1 - a_z zeta - a_v u^2, so t_s / tau_z is a function of v_i / V only.
 *
 * Integration: gsl_odeiv2's rk8pd (Prince-Dormand 8(9)), adaptive, to a
 * relative 1e-12 of each quantity's natural scale (src/model/kd_ode.h);
 * in the step where v changes sign, the length of a single step from its
 * start that ends at v = 0 is found by Brent's method, so the stop is
 * located to the accuracy of the path (relative error ~1e-12 on t_s and
 * delta). The steps do not depend on the times sampled.
 *
 * After the stop the model holds the sphere at rest: z = delta, v = 0 (the
 * equation applies to downward motion only).
 */
#ifndef IMPACTDEM_MODEL_H
#define IMPACTDEM_MODEL_H

#include "impactdem/status.h"

#define IDM_MODEL_A_Z_PAPER 1.0
#define IDM_MODEL_A_V_PAPER 0.8

typedef struct idm_model {
    double d;         /* projectile diameter, m                    */
    double rho_ratio; /* R = rho / rho_g                           */
    double gravity;   /* g, m/s^2                                  */
    double a_z;       /* depth-force prefactor (paper: 1)          */
    double a_v;       /* velocity-squared prefactor (paper: 0.8)   */
} idm_model;

typedef struct idm_model_result {
    double delta; /* depth at the stop, m                       */
    double t_s;   /* stopping time from first contact, s        */
    long steps;   /* integrator steps taken                     */
} idm_model_result;

/* d, R and g with the paper's a_z = 1, a_v = 0.8. */
idm_model idm_model_paper(double d, double rho_ratio, double gravity);

/* tau_z = sqrt(rho d / (rho_g g)), s. */
double idm_model_tau_z(const idm_model *m);
/* V = sqrt(rho g d / rho_g), m/s. */
double idm_model_velocity_scale(const idm_model *m);
/* tau_v = rho d / (rho_g v_i), s (infinite for v_i = 0). */
double idm_model_tau_v(const idm_model *m, double v_i);

/* Checks d > 0, R > 0, g > 0, a_z > 0, a_v >= 0, all finite. */
idm_status idm_model_validate(const idm_model *m);

/* Solve from z = 0, v = v_i >= 0 to the stop. */
idm_status idm_model_solve(const idm_model *m, double v_i, idm_model_result *out);

/* The trajectory at n times t[0..n-1] (s from first contact, each >= 0, in
 * any order): z[i], v[i] (either may be NULL). Times after t_s give z = delta,
 * v = 0. `out` (may be NULL) receives the stop. */
idm_status idm_model_trajectory(const idm_model *m, double v_i, const double *t, int n, double *z,
                                double *v, idm_model_result *out);

/* The time (s from first contact) at which the sphere first reaches depth
 * `depth` (0 <= depth <= delta), located inside its integrator step by
 * Brent's method on the step length (z rises monotonically before the stop). The settling time
 * t_99 of docs/analysis.md is this at 0.99 delta. IDM_ERR_ARGUMENT if the
 * stop comes first. */
idm_status idm_model_time_to_depth(const idm_model *m, double v_i, double depth, double *t);

#endif
