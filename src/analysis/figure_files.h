/* Internal to src/analysis: the figures' files (figure_files.c): the CSV
 * and gnuplot scripts idm_analysis_write_figures writes (figures.c, and
 * figures_forces.c for figs. 4-6 and the paper-protocol figures), each
 * written beside its name and renamed when complete. */
#ifndef IMPACTDEM_SRC_ANALYSIS_FIGURE_FILES_H
#define IMPACTDEM_SRC_ANALYSIS_FIGURE_FILES_H

#include <stdbool.h>
#include <stdio.h>

#include "impactdem/analyze.h"

/* DIR/NAME opened for writing beside its final name (NULL, *st set, on failure) */
FILE *idm__open(const char *dir, const char *name, idm_status *st);
/* closed and renamed to DIR/NAME; or dropped */
idm_status idm__close(FILE *f, const char *dir, const char *name);
void idm__abandon(FILE *f, const char *dir, const char *name);
/* a CSV field of text, quoted */
void idm__csv_name(FILE *f, const char *s);
/* a script's terminal, output and title */
void idm__gp_header(FILE *g, const char *png, const char *title);
/* the colour range of the runs: by size (d/d_g) or by density ratio */
void idm__cb_range_by(FILE *g, const idm_run_set *set, bool by_size);
void idm__cb_range(FILE *g, const idm_run_set *set);

/* figures_forces.c: figs. 4-6, and the paper-protocol figures */
idm_status idm__fig456(const idm_run_set *set, const idm_analysis *a, const char *dir);
idm_status idm__fig_paper(const idm_analysis *a, const char *dir);

#endif
