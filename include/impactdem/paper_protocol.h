/* impactdem: figs. 4-7 of Seguin et al. (EPL 2009) measured the way the
 * paper measured them, beside the analysis's own definitions (analyze.h).
 *
 * The analysis fits the force decomposition at depths that scale with d
 * (1, 1.5, 2 d) and pools every group; the paper reads each figure at fixed
 * depths in millimetres and for one projectile or one density:
 *   fig. 4, 5a  d = 20 d_g, rho = rho_g, at z = 30, 40, 50 mm: d_1 per depth
 *               and their constant fit (the paper: 36.4 mm);
 *   fig. 5b     rho = rho_g, every d, at z = 20 mm: d_1 = c d (1.3);
 *   fig. 5c     d = 20 d_g, every rho, at z = 30 mm: d_1/d = c rho/rho_g (1.2);
 *   fig. 6a     d = 20 d_g, rho = rho_g: F_z/m against z, a line with a free
 *               intercept (and through the origin);
 *   fig. 6b     rho = rho_g, at z = 20 mm: F_z/m against 1/d;
 *   fig. 6c     d = 20 d_g, at z = 30 mm: F_z/(m g) against rho_g/rho;
 *   fig. 7      the plateau of t_s/tau_z over the runs planned above
 *               v_i/V = 2 (the paper's ~1.7), per (d, rho) with its trend,
 *               and the first stop (first v <= 0) beside t_s.
 * Every coefficient has a bootstrap standard error over runs (a run drawn
 * twice brings all its points twice, so points that share runs are never
 * counted as independent) beside the error of its own fit. One weighting
 * throughout: every point (run, group or depth) counts once, as in the
 * paper's plots. Definitions and the numbers they give: docs/analysis.md.
 */
#ifndef IMPACTDEM_PAPER_PROTOCOL_H
#define IMPACTDEM_PAPER_PROTOCOL_H

#include <stdbool.h>
#include <stdint.h>

#include "impactdem/analyze.h"
#include "impactdem/status.h"

/* the paper's fixed depths, m (its d_g = 1 mm) */
#define IDM_PROTOCOL_DEPTHS 4
extern const double idm_protocol_depth[IDM_PROTOCOL_DEPTHS]; /* 0.02, 0.03, 0.04, 0.05 */

typedef struct idm_protocol_options {
    double window;          /* half-width of the depth window, fraction of d (0.1, as analyze) */
    int min_runs;           /* runs behind a line of fig. 4 (3, as analyze)                    */
    double plateau_onset;   /* fig. 7: runs planned above this v_i/V (2, the paper's)          */
    int bootstrap;          /* replicates (1000)                                               */
    uint64_t seed;          /* of the bootstrap (1)                                            */
} idm_protocol_options;

void idm_protocol_options_default(idm_protocol_options *o);

typedef struct idm_protocol_value {
    bool ok;
    double value;
    double se_fit;    /* of its own fit (or sd/sqrt(n) of a mean)                  */
    double se_boot;   /* bootstrap over runs: sd of the determined replicates      */
    int n;            /* points of its last fit (depths, groups or runs)           */
    int runs;         /* distinct runs behind it                                   */
    int boot_ok;      /* replicates in which it was determined                     */
    double paper;     /* the paper's value (NaN where it gives none)               */
    const char *figure;
    char reason[160];
} idm_protocol_value;

/* one line of fig. 4: reduced acceleration = F_z/m + v^2/d_1 over the runs
 * of a group at a fixed depth */
typedef struct idm_protocol_line {
    double d, rho_ratio, depth;     /* m, -, m */
    int runs;
    bool ok;
    double fz_over_m, fz_over_m_se; /* m/s^2 */
    double d1, d1_se;               /* m (NaN unless the slope is > 0) */
} idm_protocol_line;

/* one run's window mean at a fixed depth (a point of fig. 4) */
typedef struct idm_protocol_point {
    double d, rho_ratio, depth; /* m, -, m */
    double v2, reduced_accel;   /* m^2/s^2, m/s^2 */
    char *run;                  /* the run's name (the protocol's copy) */
} idm_protocol_point;

/* the plateau of one (d, rho) group */
typedef struct idm_protocol_group_plateau {
    double d, rho_ratio;
    int runs;
    double mean, se; /* t_s/tau_z over its plateau runs; se = sd/sqrt(n) (NaN for one run) */
} idm_protocol_group_plateau;

enum {
    IDM_PROTOCOL_D1_FIG5A,      /* d_1, m: mean over z = 30, 40, 50 mm at d = 20 d_g, rho_g (36.4 mm) */
    IDM_PROTOCOL_D1_OVER_D_FIG5A, /* the same over d (1.82)                                       */
    IDM_PROTOCOL_C_FIG5B,       /* d_1 = c d at rho_g, z = 20 mm (1.3)                              */
    IDM_PROTOCOL_C_FIG5C,       /* d_1/d = c rho/rho_g at d = 20 d_g, z = 30 mm (1.2)                */
    IDM_PROTOCOL_AV_FIG5A,      /* a_v = rho d/(rho_g d_1) from fig. 5a (0.8, eq. 4.2)               */
    IDM_PROTOCOL_AV_FIG5B,      /* a_v = 1/c of fig. 5b                                              */
    IDM_PROTOCOL_AV_FIG5C,      /* a_v = 1/c of fig. 5c                                              */
    IDM_PROTOCOL_AZ_FIG6A,      /* a_z from the slope of F_z/m against z, free intercept (1)          */
    IDM_PROTOCOL_FZ0_FIG6A,     /* that line's intercept, m/s^2                                      */
    IDM_PROTOCOL_AZ_FIG6A_ORIGIN, /* a_z of the line through the origin                              */
    IDM_PROTOCOL_AZ_FIG6B,      /* a_z from F_z/m = c/d at rho_g, z = 20 mm (through the origin)     */
    IDM_PROTOCOL_AZ_FIG6C,      /* a_z from F_z/(m g) = c rho_g/rho at d = 20 d_g, z = 30 mm          */
    IDM_PROTOCOL_PLATEAU,       /* mean t_s/tau_z, planned v_i/V above the onset (1.7)                */
    IDM_PROTOCOL_PLATEAU_KAPPA, /* t_s/tau_z ~ (d/d_g)^kappa_t (rho/rho_g)^beta_t over the plateau runs */
    IDM_PROTOCOL_PLATEAU_BETA,
    IDM_PROTOCOL_FIRST_STOP_PLATEAU, /* mean t_first_stop/tau_z over the same runs as the plateau     */
    IDM_PROTOCOL_FIRST_STOP_ONSET, /* where the plateau of t_first_stop/tau_z starts (hinge, fit.h), v_i/V (2) */
    IDM_PROTOCOL_KAPPA,         /* kappa of the size fit (analyze.h) on the runs with z(0) known     */
    IDM_PROTOCOL_KAPPA_CONTACT, /* ... with delta - z(0), the depth below the point of first contact */
    IDM_PROTOCOL_VALUES
};

typedef struct idm_paper_protocol {
    idm_protocol_options options;
    double gravity; /* of the runs, m/s^2 */
    idm_protocol_value value[IDM_PROTOCOL_VALUES];
    const char *name[IDM_PROTOCOL_VALUES]; /* JSON keys */
    /* the lines behind the figures (fig. 4 and 5a: the d = 20 d_g, rho_g
     * group at every fixed depth; 5b, 6b: the rho_g groups at 20 mm; 5c,
     * 6c: the d = 20 d_g groups at 30 mm) */
    idm_protocol_line *lines;
    int n_lines;
    idm_protocol_point *points; /* the points of those lines */
    int n_points;
    idm_protocol_group_plateau *plateaus;
    int n_plateaus;
    /* eq. (4.2) with the paper's a_z, a_v against the first stop and against
     * t_s, over the runs that have a first stop: median relative error and
     * the share within 20 % (the paper's statement) */
    int model_runs;
    double model_first_stop_median, model_first_stop_within;
    double model_t_s_median, model_t_s_within;
    /* runs of the run sets: with series or cached points at the fixed depths,
     * with a first stop, with z(0) */
    int runs, extra_runs, runs_with_first_stop, runs_with_contact;
} idm_paper_protocol;

/* Measure by the paper's protocols over `set` (the runs whose depths,
 * stopping times and forces are results: the same set as idm_analysis_run's)
 * and `extra` (may be NULL: runs that only add force points at depths no run
 * of `set` of the same impact has, e.g. the same impacts again with their
 * series kept; their delta and t_s enter nothing). Series are read where
 * present and their points at the fixed depths added to force_points.json. */
idm_status idm_paper_protocol_run(const idm_run_set *set, const idm_run_set *extra, const idm_protocol_options *o,
                                  idm_paper_protocol *out);
void idm_paper_protocol_free(idm_paper_protocol *p);

/* The JSON object (cJSON *, as void * to keep cJSON out of the public headers;
 * NULL if out of memory): { name: {value, stderr (bootstrap), stderr_fit, n,
 * runs, bootstrap_replicates, paper, figure[, reason]}, ..., "lines": [...],
 * "plateau_groups": [...], "model_check_first_stop": {...} }. */
void *idm_paper_protocol_json(const idm_paper_protocol *p);

#endif
