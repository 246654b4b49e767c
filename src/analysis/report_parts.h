/* Internal to src/analysis: the parts of REPORT.md (paper_report.h):
 * report.c writes it, with its tables from report_tables.c and the
 * comparisons with the paper that are not an analysis of their own from
 * paper_compare.c (the d_1 slope of fig. 5c, the side study's collapse). */
#ifndef IMPACTDEM_SRC_ANALYSIS_REPORT_PARTS_H
#define IMPACTDEM_SRC_ANALYSIS_REPORT_PARTS_H

#include <stdbool.h>
#include <stdio.h>

#include "impactdem/analyze.h"
#include "impactdem/sweep.h"

/* Fig. 2's collapse over a set of runs (paper_compare.c) */
typedef struct idm__collapse {
    int n;
    bool ok;
    double alpha, alpha_se, scatter; /* fig. 2's power law: rms residual of ln(delta/d) against H/d */
    int n_d;
    double d[8], offset[8];           /* mean residual per diameter (ln) */
    int count[8];
    /* delta/d of the largest d over that of the smallest at equal h/d,
     * measured and by eq. (2.1) at the model's effective density ratio */
    int pairs;
    double separation, separation_lo, separation_hi, separation_eq21;
} idm__collapse;

/* paper_compare.c */
/* d_1/d = c rho/rho_g over the groups (fig. 5c). */
idm_estimate idm__paper_d1_slope(const idm_analysis *a);
/* The collapse of the runs of `s` and `more` (NULL: none) at the diameters
 * ds in fig. 2's axes, each run a row of `csv` under `model`. */
idm__collapse idm__paper_collapse(const idm_run_set *s, const idm_run_set *more, const double *ds, int nds,
                                  const idm_params *p, FILE *csv, const char *model);

/* report_tables.c: sections of REPORT.md */
void idm__report_without_fast(FILE *f, const char *dir, double lo, double hi, const idm_analysis *ma);
void idm__report_protocol(FILE *f, const idm_analysis *ma);
void idm__report_check_row(FILE *f, const char *quantity, const char *paper, const idm_model_check *c, bool t_s,
                           double tol);
void idm__report_rise_row(FILE *f, const idm_analysis *a);
void idm__report_rise_by_density(FILE *f, const idm_run_set *set, const idm_analysis *a);
void idm__report_depth_fit(FILE *f, const idm_analysis *a);
void idm__report_settling(FILE *f, const idm_analysis *a);
void idm__report_collapse(FILE *f, const char *model, const idm__collapse *c);
void idm__report_commits(FILE *f, const idm_run_set *const *sets, int n_sets);
void idm__report_count_stops(const idm_run_set *s, int *time_limit, int *floor_hits);
void idm__report_config(FILE *f, const idm_sweep_plan *plan);
idm_status idm__report_side_figure(const char *dir, const double *ds, int nds);

#endif
