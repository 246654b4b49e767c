/* impactdem: REPORT.md, the paper's numbers beside the reproduction's
 * (src/analysis/report.c, report_tables.c, paper_compare.c): for each quantity Seguin et al. (EPL 2009)
 * state, the paper's value, the reproduced one with its standard error and
 * the runs behind it, and whether the two agree within the combined error;
 * the side study (mass_model = sphere) and its collapse in fig. 2's axes
 * (side_study.csv and the gnuplot script side_study.gp); the runs' table,
 * the binaries that made them, the configuration. Written whole to a
 * temporary name and renamed. The program (`impactdem reproduce`) runs the
 * sweeps and the analysis and hands their results here.
 */
#ifndef IMPACTDEM_PAPER_REPORT_H
#define IMPACTDEM_PAPER_REPORT_H

#include <stdbool.h>

#include "impactdem/analyze.h"
#include "impactdem/status.h"
#include "impactdem/sweep.h"

/* A scale of the reproduction (paper, quick, tiny). */
typedef struct idm_paper_scale {
    const char *name;
    const char *cost_text;    /* what the scale gives up (NULL: the paper's grid) */
    double fit_lo, fit_hi;    /* the main sweep's fits: runs with fit_lo <= d/d_g <= fit_hi */
} idm_paper_scale;

typedef struct idm_paper_report {
    const char *dir;          /* the reproduction's folder: REPORT.md, side_study.{csv,gp} */
    idm_paper_scale scale;
    const idm_sweep_plan *main_plan, *side_plan;
    const idm_sweep_report *main_state, *side_state;
    const idm_run_set *main_runs;    /* inside the fits' range            */
    const idm_run_set *main_outside; /* the main sweep's runs outside it  */
    const idm_run_set *side_runs;
    const idm_analysis *main_analysis;
    double wall_seconds;      /* of this invocation                           */
    bool report_only;         /* the runs the folder holds now, marked partial */
} idm_paper_report;

/* Write DIR/REPORT.md, DIR/side_study.csv and DIR/side_study.gp (the
 * program draws side_study.png from it). */
idm_status idm_paper_report_write(const idm_paper_report *report);

#endif
