/* impactdem: analysis of a sweep of impact runs, reproducing figs. 1-7 and
 * eqs. (2.1), (4.2) of Seguin et al. (EPL 2009). Every definition (windows,
 * thresholds, fits, error estimates) is in docs/analysis.md.
 *
 * Input: the runs of a directory tree (runs.h).
 *
 * Every estimate is an idm_estimate: value, standard error, number of runs
 * (or points) behind it, and ok = false with a reason when there were too few
 * data; a quantity that could not be fitted is never given a number.
 */
#ifndef IMPACTDEM_ANALYZE_H
#define IMPACTDEM_ANALYZE_H

#include <stdbool.h>
#include <stdio.h>

#include "impactdem/runs.h"
#include "impactdem/status.h"

typedef struct idm_analysis_options {
    double depths[IDM_ANALYSIS_MAX_DEPTHS]; /* force decomposition depths       */
    int n_depths;
    bool depths_in_metres;  /* false: depths are multiples of each group's d (default 1, 1.5, 2) */
    double window;          /* half-width of the depth window, fraction of d (0.1) */
    int min_runs_per_depth; /* a depth is used if reached by this many runs of the group (3) */
    double plateau_onset;   /* t_s plateau: runs with v_i / V above this (2)    */
    double ts_tolerance;    /* model check: |relative error of t_s| within (0.2) */
    double delta_tolerance; /* model check: |relative error of delta| within (0.5) */
    /* the range of d/d_g the caller kept the runs to (idm_runs_split_by_size),
     * recorded in the JSON; the analysis itself uses every run it is given
     * (default 0, INFINITY) */
    double d_over_dg_min, d_over_dg_max;
} idm_analysis_options;

void idm_analysis_options_default(idm_analysis_options *o);

/* A run "rises" at its end when the rise is at least this fraction of delta. */
#define IDM_ANALYSIS_RISE_THRESHOLD 0.01

/* The settling time t_99 of a run: when its depth first reaches this
 * fraction of delta. Unlike t_s (the time of the maximum depth, the paper's
 * definition) it does not move with the slow creep of the last few tenths of
 * a percent of delta that a frictionless bed allows (docs/analysis.md). */
#define IDM_ANALYSIS_SETTLE_FRACTION 0.99

typedef struct idm_estimate {
    bool ok;
    double value, se; /* se: standard error                         */
    int n;            /* runs (or points) used                      */
    char reason[200]; /* why not ok                                 */
    /* The standard error of a delete-one-packing jackknife: the estimate
     * made again without the runs of each bed (and x0) in turn, over the
     * beds whose runs it uses. Runs on one bed share the packing under the
     * impact point, which `se` (from the scatter about the fit) cannot see.
     * NaN with jackknife_reason when fewer than 3 beds enter the estimate
     * or leaving one out leaves it undetermined. */
    double se_jackknife;
    int jackknife_beds;
    char jackknife_reason[120];
} idm_estimate;

/* Fit of reduced_accel = F_z/m + v^2 / d_1 over the runs of one group at one depth. */
typedef struct idm_force_fit {
    int group, depth_index;
    double depth; /* m */
    int n;        /* runs */
    bool ok;
    char reason[160];
    double fz_over_m, fz_over_m_se; /* intercept, m/s^2 */
    double inv_d1, inv_d1_se;       /* slope, 1/m       */
    double d1, d1_se;               /* 1/slope (NaN unless slope > 0), m */
    double x_az;                    /* rho_g g z / (rho d), m/s^2 */
    double x_av;                    /* rho_g / (rho d), 1/m       */
} idm_force_fit;

typedef struct idm_run_group {
    double d, rho_ratio;
    int n_runs;
    idm_estimate d1_over_d; /* mean over the group's depths */
} idm_run_group;

/* Eq. (4.2) solved for every run and compared. */
typedef struct idm_model_check {
    bool ok;
    char reason[160];
    double a_z, a_v;
    double *t_s, *delta;           /* model, per run (NaN where not solved)   */
    double *t_s_err, *delta_err;   /* (model - run) / run, per run (NaN: unusable) */
    int n;                         /* runs compared                           */
    double t_s_median, t_s_median_abs, t_s_max_abs, t_s_within;
    double delta_median, delta_median_abs, delta_max_abs, delta_within;
    /* the settling time: the model's t_99 (when it reaches 0.99 of its own
     * delta) against the run's, over the n_t99 runs that have a t_99 */
    double *t_99, *t_99_err;
    int n_t99;
    double t_99_median, t_99_median_abs, t_99_max_abs, t_99_within;
} idm_model_check;

/* Where a stopping time's plateau starts: the hinge ln(t/tau_z) = c + s
 * min(ln(v_i/V) - ln x_on, 0) fitted in log-log over the runs
 * (idm_fit_plateau_onset): x_on (se: the half width of its profile
 * interval [lo, hi], at_edge when that met an end of the scan), and the
 * hinge's own plateau exp(c) and slope s below the onset. */
typedef struct idm_plateau_start {
    idm_estimate onset;
    double lo, hi, plateau, slope;
    bool at_edge;
} idm_plateau_start;

typedef struct idm_analysis {
    idm_analysis_options options;
    int runs, failed, skipped;
    idm_estimate alpha, beta, A, alpha_joint, beta_joint;
    /* the density of the runs alpha (fig. 2) is fitted over: rho_g, or
     * when no run has it and all share one density, that one (NaN: none) */
    double alpha_rho_ratio;
    /* Eq. (2.1) with the grain scale as a fourth variable, the test of the
     * collapse over d: log(delta/d) = log A + beta log(rho/rho_g) + alpha
     * log(H/d) + kappa log(d/d_g); eq. (2.1) holds for kappa = 0. */
    idm_estimate size_A, size_alpha, size_beta, size_kappa;
    idm_estimate a_z, a_v, d1_over_d, ts_plateau;
    /* Where the plateau starts, measured (the paper: "beyond v_i/V ~ 2"),
     * for t_s over every run with t_s > 0 and for t_99 over every run with
     * one (idm_plateau_start) */
    idm_plateau_start ts_start, t99_start;
    /* Eq. (4.2) fitted to the runs' depths instead of to the forces: the
     * a_z, a_v whose solutions best give every run's delta (least squares
     * on ln delta, Gauss-Newton), and the rms of ln(model/run) there. */
    idm_estimate a_z_depth, a_v_depth;
    double depth_fit_rms;
    /* Bed-to-bed scatter: runs that repeat one impact (same d, rho/rho_g,
     * requested v_i and mass model) on other beds or at other x0 are
     * realisations of it; the pooled relative standard deviation of delta
     * and of t_s over such sets (n: runs in them, 0 when the plan has none) */
    idm_estimate delta_scatter, ts_scatter;
    int realisation_sets;
    /* The rise at the end of a run (the paper on fig. 1: "a small rise of the
     * sphere, of typically a few percent of the total penetration, is
     * observed at the end of most of the runs"): of the rise_runs runs with
     * delta > 0, the rising_runs whose rise (delta - final depth) is at least
     * IDM_ANALYSIS_RISE_THRESHOLD delta; their share with its binomial
     * standard error, and the median rise/delta over them (NaN if none). */
    int rise_runs, rising_runs;
    double rising_share, rising_share_se, rise_median;
    /* The settling time (IDM_ANALYSIS_SETTLE_FRACTION): per run t_99/tau_z
     * (t_99_over_tau_z, NaN where the run has neither series.csv nor a
     * trajectory in force_points.json), over settle_runs runs; its mean over
     * v_i/V > plateau_onset; and the lag of the maximum depth behind it,
     * (t_s - t_99)/tau_z, median over the runs at or below the onset (n_low)
     * and above it (n_high), NaN where there are none; model_lag_*: the same
     * medians of eq. (4.2)'s own lag (paper a_z, a_v) over the same runs. */
    int settle_runs;
    idm_estimate t99_plateau;
    /* The first stop (first v <= 0, summary.json's t_first_stop or else
     * from the z(t)) over tau_z: per run in t_first_over_tau_z, its mean
     * over the plateau's runs. A run can creep after it (friction). */
    idm_estimate first_stop_plateau;
    double settle_lag_low, settle_lag_high;
    int settle_lag_n_low, settle_lag_n_high;
    double model_lag_low, model_lag_high;
    /* per run (length runs); NaN where undefined */
    double *delta_over_d, *H_over_d, *compensated; /* compensated: (delta/d)(H/d)^-alpha */
    double *v_i_over_V, *t_s_over_tau_z, *t_99_over_tau_z, *t_first_over_tau_z;
    int *group_of_run;
    bool *series_ok;
    char **series_problem; /* per run: NULL or why series.csv was not used */
    idm_run_group *groups;
    int n_groups;
    idm_force_point *points;
    int n_points;
    idm_force_fit *fits;
    int n_fits;
    idm_model_check check_fitted, check_paper, check_depth; /* force fit, paper, depth fit */
    int fig1_run;   /* run closest to d = 30 d_g, rho = rho_g, v_i = 1 m/s; -1 if none */
    /* figs. 4-7 by the paper's protocols (paper_protocol.h), set by the
     * caller after idm_analysis_run and owned by it (NULL: not measured):
     * the JSON then has it as "paper_protocol" and the figures add
     * fig4_paper, fig5_paper and fig6_paper */
    const struct idm_paper_protocol *protocol;
    int fig4_group; /* group closest to d = 20 d_g, rho = rho_g; -1 if none */
} idm_analysis;

/* Everything above from a loaded run set (series are read one run at a time). */
idm_status idm_analysis_run(const idm_run_set *set, const idm_analysis_options *o, idm_analysis *out);
void idm_analysis_free(idm_analysis *a);

/* The analysis as a JSON document (malloc'd, free() it; NULL if out of memory). */
char *idm_analysis_json(const idm_run_set *set, const idm_analysis *a);

/* A readable report. */
void idm_analysis_print(const idm_run_set *set, const idm_analysis *a, FILE *out);

/* Write fig1.csv ... fig7.csv, the gnuplot scripts fig1.gp ... fig7.gp
 * and analysis.json into `outdir` (created if missing). Notes go to `log`
 * (may be NULL). The library runs no program: drawing the PNGs from the
 * scripts is the caller's (the impactdem program runs gnuplot). */
idm_status idm_analysis_write_figures(const idm_run_set *set, const idm_analysis *a, const char *outdir, FILE *log);
/* The names NAME of the scripts NAME.gp idm_analysis_write_figures writes
 * for `a` (static strings); returns how many. */
int idm_analysis_figure_names(const idm_analysis *a, const char *const **names);

#endif
