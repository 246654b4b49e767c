/* impactdem: the run folders of a sweep, read for the analysis
 * (src/analysis/runs.c): a run's summary.json, its series.csv, and the
 * window means at a depth that the force decomposition works on.
 *
 * Input: a directory tree; each folder holding summary.json is one run
 * (series.csv beside it), each folder holding failed.json and no summary.json
 * is one failed run. Folders that hold neither are searched (depth <= 12,
 * symbolic links followed); a run folder is not searched further.
 */
#ifndef IMPACTDEM_RUNS_H
#define IMPACTDEM_RUNS_H

#include <stdbool.h>

#include "impactdem/status.h"

/* The most depths a run is measured at (idm_analysis_options.depths). */
#define IDM_ANALYSIS_MAX_DEPTHS 16

/* One run: the numbers of its summary.json. */
typedef struct idm_run {
    char *dir;  /* folder, as found under the analysed directory */
    char *name; /* folder relative to the analysed directory     */
    double delta, t_s, v_i, h, H, rise;  /* m, s, m/s, m, m, m      */
    double d, rho_ratio;                 /* m, rho / rho_g         */
    double grain_density, grain_diameter, gravity, projectile_mass; /* kg/m^3, m, m/s^2, kg */
    char mass_model[16];
    /* what tells realisations of one impact apart (optional keys): */
    double v_i_requested;  /* m/s (v_i when absent)                   */
    double x0;             /* fraction of the width (NaN when absent) */
    double bed_seed;       /* bed.seed (NaN when absent)              */
    char bed[96];          /* the bed file's name, without its folder ("" when absent) */
    /* friction: the run's grain-grain coefficient (parameters friction.mu;
     * 0 when absent) and its bed's preparation's (bed.friction_mu; 0 for a
     * frictionless bed) */
    double mu, bed_mu;
    char program_commit[32]; /* source commit of the binary that finished it ("" when absent) */
    /* the first stop (first v <= 0 after contact) and the depth at contact
     * (optional keys t_first_stop, z_first_stop, z_contact: NaN when absent;
     * the analysis then takes them from the trajectory of force_points.json
     * where it has one) */
    double t_first_stop, z_first_stop, z_contact;
    bool stopped; /* the stop rule ended it (false: impact.max_time did; its delta and t_s are not final) */
    int binaries;            /* entries of its program_commits: the binaries that made it (0: not recorded) */
} idm_run;

/* A folder that could not be used, and why. */
typedef struct idm_run_problem {
    char *dir;
    char *reason;
} idm_run_problem;

typedef struct idm_run_set {
    idm_run *runs;
    int n;
    char **failed; /* folders with failed.json */
    int n_failed;
    idm_run_problem *skipped; /* unreadable or invalid summary.json */
    int n_skipped;
} idm_run_set;

/* The columns of series.csv the analysis uses (rows in file order). */
typedef struct idm_series {
    int n;
    double *t, *z, *v, *a, *f_y;
} idm_series;

/* Find and read every run under `dir`. A broken summary.json is not an error:
 * the folder is listed in `skipped` with the reason. Errors: `dir` unreadable,
 * out of memory. */
idm_status idm_runs_load(const char *dir, idm_run_set *out);
void idm_runs_free(idm_run_set *s);

/* Move every run of `src` to the end of `dst` (src is freed, whatever the
 * outcome; its failed and skipped lists are dropped). Errors: out of memory
 * (dst as it was). */
idm_status idm_runs_append(idm_run_set *dst, idm_run_set *src);

/* Move the runs whose d / d_g lies outside [lo, hi] (bounds inclusive, to a
 * relative 1e-6) from `set` into `outside` (a new set holding runs only; its
 * failed and skipped lists are empty). Both keep the load order. A fit over
 * the paper's range of projectiles (20-100 d_g) is a fit over `set` after
 * this. Errors: lo > hi or either NaN, out of memory
 * (both sets then as they were). */
idm_status idm_runs_split_by_size(idm_run_set *set, double lo, double hi, idm_run_set *outside);

/* The same for the runs planned faster than max_vi_over_V (v_i_requested
 * over V = sqrt(rho g d / rho_g), more than 1 % above it). */
idm_status idm_runs_split_by_speed(idm_run_set *set, double max_vi_over_V, idm_run_set *outside);

/* Read one run folder's summary.json (IDM_ERR_IO / IDM_ERR_FORMAT naming file and key). */
idm_status idm_run_load(const char *run_dir, idm_run *out);
void idm_run_free(idm_run *r);

/* Read <run->dir>/series.csv (columns by header name; t, z, v, f_y required). */
idm_status idm_series_load(const idm_run *run, idm_series *out);
void idm_series_free(idm_series *s);

/* One run at one depth: the window means of fig. 4. */
typedef struct idm_force_point {
    int run, group, depth_index;
    double depth;         /* m                                       */
    double v2;            /* mean v^2 in the window, m^2/s^2         */
    double reduced_accel; /* mean f_y / m = g - dv/dt, m/s^2         */
    double z_mean;        /* mean depth of the rows used, m          */
    int rows;
} idm_force_point;

#endif
