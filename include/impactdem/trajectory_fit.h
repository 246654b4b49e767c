/* impactdem: the force law of a measured impact trajectory.
 *
 * Eq. (4.1) of Seguin et al. (EPL 2009) in the Katsuragi-Durian form,
 *
 *     m z'' = m g - k z - m z'^2 / d_1,
 *
 * fitted by least squares to a measured depth z(t) (a camera track, an
 * integrated accelerometer, or impactdem's own series.csv). z is the depth of
 * the sphere's bottom below the initial surface, down positive; the law holds
 * from the contact (time t_0, z = 0, z' = v_i) to the stop (z' = 0), after
 * which the model holds z = delta. Before t_0 the model is free fall,
 * z = v_i tau + g tau^2 / 2 (tau = t - t_0 < 0), so rows recorded before the
 * contact count too. Free parameters: k (N/m), d_1 (m), and v_i (m/s) and
 * t_0 (s) unless given. In the paper's terms (eq. 4.2), with R = rho/rho_g:
 *     a_z = k R d / (m g),    a_v = R d / d_1.
 *
 * The fit window: the rows from the first to the first row at the data's
 * maximum depth (the data's own stop; a later rise is not the law's). The
 * residuals are model - data on z itself, never on a differentiated signal.
 * Solver: gsl_multifit_nlinear (Levenberg-Marquardt trust region, More
 * scaling) in the parameters ln k, ln d_1, v_i, t_0, with the exact
 * Jacobian from the law's variational equations (src/model/kd_ode.h).
 * Start: v_i, t_0 from a parabola through the rows within 0.3 delta of the
 * surface; then, on a grid of d_1, the k whose law stops exactly at the
 * data's maximum depth (closed form from v^2(z)), the grid point with the
 * least squares taken.
 *
 * Errors, both reported:
 *  - stderr: sqrt(diag(sigma^2 (J^T J)^-1)) at the optimum, sigma^2 =
 *    RSS/(n - p), carried to k, d_1, a_z, a_v by the delta method. It assumes
 *    independent residuals of equal variance.
 *  - se_bootstrap: a moving-block bootstrap over the residuals (fitted curve
 *    plus the centred residuals resampled in blocks of `block` rows, refitted
 *    from the optimum), half the width of the central 68 % of the replicates.
 *    Block length: the first lag at which the residuals' autocorrelation falls
 *    below 1/e, and at least n^(1/3), at most n/4. Seeded: reproducible.
 * Docs: docs/fit.md.
 */
#ifndef IMPACTDEM_TRAJECTORY_FIT_H
#define IMPACTDEM_TRAJECTORY_FIT_H

#include <stdbool.h>

#include "impactdem/status.h"

/* A measured trajectory: rows in time order, SI units. */
typedef struct idm_trajectory {
    char source[256]; /* the file's name, for messages ("FILE:LINE: ...") */
    int n;
    double *t, *z; /* s, m */
    double *v, *a; /* m/s, m/s^2 (down positive); NULL when the file has none */
    int *line;     /* the file's line of each row */
} idm_trajectory;

/* Read a CSV trajectory. The first line that is not blank or a '#' comment
 * is the header; columns by name (case-insensitive, surrounding spaces and
 * quotes ignored): t (or time), z (or depth), optional v (speed, velocity)
 * and a (acceleration); other columns are ignored. A name may carry its unit
 * in brackets, "t (s)", "z [m]", which must then be the SI one. Fields are
 * separated by commas, else semicolons, else tabs or spaces (as the header
 * is). Refused with "FILE:LINE: ..." (IDM_ERR_FORMAT): a missing t or z
 * column, a row with another number of fields than the header, a field that
 * is not a finite number, a time not after the previous row's, a depth
 * beyond IDM_TRAJECTORY_MAX_DEPTH m, rows spanning more than
 * IDM_TRAJECTORY_MAX_SPAN s, no data row. IDM_ERR_IO if it cannot be read. */
#define IDM_TRAJECTORY_MAX_DEPTH 10.0
#define IDM_TRAJECTORY_MAX_SPAN 100.0
idm_status idm_trajectory_load_csv(const char *path, idm_trajectory *out);
void idm_trajectory_free(idm_trajectory *tr);

typedef struct idm_trajectory_fit_options {
    double d;         /* projectile diameter, m (> 0)                            */
    double mass;      /* projectile mass, kg (> 0): k = m (k/m)                  */
    double rho_ratio; /* rho / rho_g for a_z, a_v; NaN: not known (not reported) */
    double gravity;   /* g, m/s^2 (9.8)                                          */
    double t0;        /* contact time, s; NaN: fitted (default)                  */
    double v_i;       /* impact speed, m/s; NaN: fitted (default)                */
    int bootstrap;    /* replicates of the block bootstrap (300; 0: none)        */
    int block;        /* its block length in rows (0: from the residuals)        */
    unsigned long seed; /* of the bootstrap (1)                                  */
} idm_trajectory_fit_options;

void idm_trajectory_fit_options_default(idm_trajectory_fit_options *o);

/* A fitted quantity: value, standard error from the Jacobian, and from the
 * bootstrap (NaN without one, or for a quantity given rather than fitted:
 * then both errors are 0). */
typedef struct idm_trajectory_estimate {
    double value, se, se_bootstrap;
} idm_trajectory_estimate;

/* The fit needs at least this many rows in its window. */
#define IDM_TRAJECTORY_MIN_POINTS 10

typedef struct idm_trajectory_fit_result {
    idm_trajectory_estimate k;   /* N/m                                     */
    idm_trajectory_estimate d_1; /* m                                       */
    idm_trajectory_estimate v_i; /* m/s                                     */
    idm_trajectory_estimate t_0; /* s, on the file's clock                  */
    idm_trajectory_estimate a_z, a_v; /* NaN when rho_ratio is not known    */
    bool v_i_fixed, t_0_fixed;
    /* the fitted law's stop (t_s from t_0) with errors from the Jacobian,
     * beside the data's: its maximum depth and when (from the fitted t_0) */
    idm_trajectory_estimate delta, t_s;
    double delta_data, t_s_data;
    double rms;         /* residual rms over the window, m          */
    int points;         /* rows in the window                       */
    int first, last;    /* the window: rows first..last             */
    bool max_is_last;   /* the deepest row is the file's last: the data may end before the stop */
    int parameters;     /* fitted parameters (2-4)                  */
    int iterations;     /* of the solver                            */
    int block;          /* bootstrap block length used (rows)       */
    int replicates;     /* bootstrap replicates that converged      */
    double gravity, mass, d, rho_ratio; /* as fitted                */
} idm_trajectory_fit_result;

/* Fit the law to tr. Errors (IDM_ERR_ARGUMENT, the message naming the file
 * and line where a row is at fault): bad options, fewer than
 * IDM_TRAJECTORY_MIN_POINTS rows in the window, data that never go below
 * the surface, depths beyond 100 d or a penetration lasting beyond
 * 100 (d/g)^(1/2) (units that are not SI), a window whose data do not
 * determine k and d_1, a solver that does not converge. */
idm_status idm_trajectory_fit(const idm_trajectory *tr, const idm_trajectory_fit_options *o,
                              idm_trajectory_fit_result *out);

/* The fitted law on the file's clock at n times (any order, any sign):
 * z (m), v (m/s), a (m/s^2); each may be NULL. */
idm_status idm_trajectory_fit_curve(const idm_trajectory_fit_result *f, const double *t, int n, double *z, double *v,
                                    double *a);

#endif
