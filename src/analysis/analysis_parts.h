/* Internal to src/analysis: the parts of idm_analysis_run (analyze.h,
 * analysis_run.c), each a file of its own: scaling.c (eq. (2.1), the
 * stopping time and the rise), force_decomposition.c (figs. 4-6),
 * depth_fit.c (eq. (4.2) fitted to the depths, and checked against the
 * runs) and jackknife.c (the bed jackknife). */
#ifndef IMPACTDEM_SRC_ANALYSIS_ANALYSIS_PARTS_H
#define IMPACTDEM_SRC_ANALYSIS_ANALYSIS_PARTS_H

#include <stdbool.h>

#include "impactdem/analyze.h"

/* The depth window's half-width, fraction of d, that campaigns record. */
#define IDM__DEFAULT_WINDOW 0.1

/* analysis_run.c: estimates, means, depths */
void idm__est_set(idm_estimate *e, double value, double se, int n);
void idm__est_none(idm_estimate *e, int n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
void idm__mean_sem(const double *x, int n, double *mean, double *sem);
double idm__depth_of(const idm_analysis_options *o, int k, double d);

/* scaling.c */
void idm__plateau_start(const idm_analysis *a, int N, const double *t, const bool *skip, double *scratch,
                        idm_plateau_start *out);
void idm__scaling(const idm_run_set *set, idm_analysis *a, double *xa, double *xb, double *xc);
idm_status idm__size_fit(const idm_run_set *set, idm_analysis *a);
idm_status idm__rise(const idm_run_set *set, idm_analysis *a);
double idm__tau_z(const idm_run *r);
/* the mean of t_over_tau_z (NaN: none) over the plateau's runs not skipped */
void idm__stop_plateau(const idm_analysis *a, int N, const double *t_over_tau_z, const char *what, const bool *skip,
                       double *scratch, idm_estimate *out);
idm_status idm__settling(const idm_run_set *set, idm_analysis *a);
idm_status idm__model_lag(const idm_run_set *set, idm_analysis *a);
void idm__scatter(const idm_run_set *set, idm_analysis *a);

/* force_decomposition.c */
idm_status idm__force_points(const idm_run_set *set, idm_analysis *a);
idm_status idm__force_fits(const idm_run_set *set, idm_analysis *a);

/* depth_fit.c */
idm_status idm__depth_fit(const idm_run_set *set, idm_analysis *a, double a_z0, double a_v0);
idm_status idm__model_check(const idm_run_set *set, const idm_analysis *a, double a_z, double a_v,
                            idm_model_check *c);

/* jackknife.c */
idm_status idm__jackknife(const idm_run_set *set, idm_analysis *a);

#endif
