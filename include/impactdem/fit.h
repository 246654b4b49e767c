/* impactdem: ordinary least squares with standard errors, for the scaling
 * fits of the analysis (docs/analysis.md).
 *
 * y = X b + e, X an n x p design matrix (p <= IDM_FIT_MAX_P), solved by a QR
 * factorisation of X (modified Gram-Schmidt; the normal equations are not
 * formed). Residual variance sigma^2 = RSS / (n - p);
 * covariance of b = sigma^2 (X^T X)^-1; standard error = sqrt of its
 * diagonal. A fit needs n > p (at least one degree of freedom) and a design
 * of full column rank; otherwise IDM_ERR_ARGUMENT with the reason. A perfect
 * fit (RSS = 0) gives standard errors 0.
 */
#ifndef IMPACTDEM_FIT_H
#define IMPACTDEM_FIT_H

#include <stdbool.h>

#include "impactdem/status.h"

#define IDM_FIT_MAX_P 4

typedef struct idm_fit {
    int n, p, dof;                              /* dof = n - p                */
    double coef[IDM_FIT_MAX_P];                 /* b                          */
    double se[IDM_FIT_MAX_P];                   /* standard errors of b       */
    double cov[IDM_FIT_MAX_P][IDM_FIT_MAX_P];   /* covariance of b            */
    double rss, sigma2;                         /* RSS, RSS / dof             */
    double r2;                                  /* 1 - RSS / TSS (centred TSS)*/
} idm_fit;

/* General OLS. X row-major, n rows of p values. */
idm_status idm_fit_ols(const double *X, const double *y, int n, int p, idm_fit *out);

/* Straight line y = intercept + slope x. */
typedef struct idm_line_fit {
    double slope, slope_se, intercept, intercept_se;
    double sigma; /* residual standard deviation */
    int n, dof;
} idm_line_fit;
idm_status idm_fit_line(const double *x, const double *y, int n, idm_line_fit *out);

/* Line through the origin y = slope x (intercept 0, intercept_se 0). */
idm_status idm_fit_proportional(const double *x, const double *y, int n, idm_line_fit *out);

/* Power law y = prefactor x^exponent, as a line of log y on log x (x, y > 0).
 * prefactor_se = prefactor * se(log prefactor) (delta method). */
typedef struct idm_power_fit {
    double prefactor, prefactor_se, exponent, exponent_se;
    double log_prefactor, log_prefactor_se;
    int n, dof;
} idm_power_fit;
idm_status idm_fit_power(const double *x, const double *y, int n, idm_power_fit *out);

/* Eq. (2.1): delta/d = A (rho/rho_g)^beta (H/d)^alpha, fitted as
 * log(delta/d) = log A + beta log(rho/rho_g) + alpha log(H/d); all inputs > 0.
 * A_se = A * se(log A) (delta method). */
typedef struct idm_scaling_fit {
    double A, A_se, log_A, log_A_se;
    double alpha, alpha_se, beta, beta_se;
    double cov_alpha_beta;
    int n, dof;
} idm_scaling_fit;
idm_status idm_fit_scaling(const double *delta_over_d, const double *rho_ratio, const double *H_over_d, int n,
                           idm_scaling_fit *out);

/* Where a decreasing power law meets a plateau (fig. 7: t_s/tau_z against
 * v_i/V): the hinge ln y = c + s min(ln x - ln x_on, 0), fitted in
 * log-log by least squares over the onset x_on (a scan of IDM_FIT_ONSET_GRID
 * values of ln x_on, with c and s linear at each), for x, y > 0. x_on is
 * identified only with at least two distinct x below it and one at or
 * above it: the scan runs over (x_(2), x_(k)] of the k >= 3 distinct x
 * (more than IDM_FIT_ONSET_DISTINCT apart in ln x: runs planned at one
 * v_i/V realise it to a few 0.1 %, and a cluster is one value of the
 * design), and n >= 4 (one degree of freedom beyond c, s, x_on). The interval
 * [onset_lo, onset_hi] holds the x_on whose residual sum of squares is
 * within sigma^2 = RSS/(n - 3) of the least (the profile's delta chi^2 = 1,
 * ~68 % for one parameter); onset_se is its half width, and
 * onset_at_edge says it reached an end of the scan (the interval is then
 * cut there). plateau = exp(c), its se and slope_se at the fitted x_on. */
enum { IDM_FIT_ONSET_GRID = 4000 };
#define IDM_FIT_ONSET_DISTINCT 0.01
typedef struct idm_onset_fit {
    double onset, onset_lo, onset_hi, onset_se;
    bool onset_at_edge;
    double plateau, plateau_se, slope, slope_se;
    double rss;
    int n, dof;
} idm_onset_fit;
idm_status idm_fit_plateau_onset(const double *x, const double *y, int n, idm_onset_fit *out);

#endif
