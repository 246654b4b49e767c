/* impactdem: the friction campaign's REPORT.md (src/analysis/friction_report.c,
 * docs/friction/plan.md): what friction does to the paper's results.
 *
 * Part 1 (the sweeps `mu` and `mu_flat`): delta/d, t_s, the first stop
 * (summary.json's t_first_stop) and rise/delta per
 * case (a series of the `mu` plan), coefficient and kind of bed (prepared
 * with that mu, or frictionless), with delta(mu) fitted as Uehara et al.'s
 * power law and as the paper's weak correction delta_0 (1 + c mu), each
 * with its standard error and a bed jackknife; the frictional beds' phi and
 * coordination. Parts 2-4 (the sweep `exponents`): eq. (2.1)'s alpha, beta,
 * A, the force decomposition and the t_s plateau at mu = 0 and at the
 * plan's coefficient, and the rise at the end; and each part 1 run's own
 * force law (eq. (4.1) fitted to its z(t), idm_trajectory_fit: a_z, a_v
 * against mu per case), from the run's force_points.json, written from
 * its series when missing. Also delta_mu.csv and its
 * gnuplot script delta_mu.gp (the program draws delta_mu.png). Written
 * whole to temporary names and renamed. The program (`impactdem reproduce
 * --scale friction`) runs the sweeps and the analyses and hands their
 * results here.
 */
#ifndef IMPACTDEM_FRICTION_REPORT_H
#define IMPACTDEM_FRICTION_REPORT_H

#include <stdbool.h>

#include "impactdem/analyze.h"
#include "impactdem/status.h"
#include "impactdem/sweep.h"

/* The campaign's three sweeps, each in its folder DIR/<name>. */
enum { IDM_FRICTION_MU, IDM_FRICTION_FLAT, IDM_FRICTION_EXPONENTS, IDM_FRICTION_PARTS };
extern const char *const idm_friction_part_names[IDM_FRICTION_PARTS]; /* "mu", "mu_flat", "exponents" */

typedef struct idm_friction_report {
    const char *dir;          /* the campaign's folder: REPORT.md, delta_mu.csv, delta_mu.gp */
    const char *scale;        /* the scale's name (friction, friction-tiny)  */
    const char *cost_text;    /* what the scale gives up (NULL: the campaign as designed) */
    const idm_sweep_plan *plans[IDM_FRICTION_PARTS];
    const idm_sweep_report *states[IDM_FRICTION_PARTS];
    const idm_run_set *mu_runs, *flat_runs; /* the runs of DIR/mu and DIR/mu_flat */
    double exponents_mu;      /* part 2's frictional coefficient             */
    const idm_analysis *plain, *rough; /* DIR/exponents' runs at mu = 0 and at exponents_mu */
    double window;            /* the analyses' depth window (idm_analysis_options), for the runs' force_points.json */
    bool report_only;         /* the runs the folders hold now, marked partial */
    const idm_run_set *exponents_runs[2]; /* DIR/exponents' runs at mu = 0 and at exponents_mu (NULL: none) */
} idm_friction_report;

/* The coefficient of the `exponents` plan's frictional series (NaN: none). */
double idm_friction_exponents_mu(const idm_sweep_plan *exponents);

/* Write DIR/REPORT.md, DIR/delta_mu.csv and DIR/delta_mu.gp. */
idm_status idm_friction_report_write(const idm_friction_report *report);

#endif
