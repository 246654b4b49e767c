/* Internal to src/analysis: the force points of a run (force_points.c):
 * the window means of its series at the depths analysed, and their cache
 * beside it. */
#ifndef IMPACTDEM_SRC_ANALYSIS_FORCE_POINTS_H
#define IMPACTDEM_SRC_ANALYSIS_FORCE_POINTS_H

#include <stdbool.h>

#include "impactdem/runs.h"

/* force_points.json beside a run: the window means of its series
 * at the depths analysed (absolute, m) and its z(t), v(t) thinned to ~400
 * rows. A campaign commits these and not the series (MBs a run), so the
 * force decomposition and fig. 1 of runs finished in an earlier checkout
 * stay what they were. */
#define IDM__POINTS_FILE "force_points.json"

typedef struct idm__cached_points {
    double depths[4 * IDM_ANALYSIS_MAX_DEPTHS]; /* every depth tried, m */
    int n_depths;
    idm_force_point *points; /* the depths with rows in the window */
    int n_points;
    idm_series trajectory; /* t, z, v only; n = 0 when absent */
} idm__cached_points;

/* The window mean of series s of run r at depth z (m) with half-width
 * window * d (docs/analysis.md, "Window"): false if r never reaches z or no
 * row lies in the window. Sets every field of p but run, group, depth_index. */
bool idm__window_point(const idm_series *s, const idm_run *r, double z, double window, idm_force_point *p);

idm_status idm__points_save(const idm_run *run, double window, const double *depths, int n_depths,
                            const idm_force_point *points, int n_points, const idm_series *s);
/* Errors: no file (IDM_ERR_IO), another format or window (IDM_ERR_FORMAT;
 * window NaN takes any). */
idm_status idm__points_load(const idm_run *run, double window, idm__cached_points *out);
void idm__cached_points_free(idm__cached_points *c);

#endif
