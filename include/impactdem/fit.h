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

#endif
