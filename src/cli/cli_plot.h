/* Internal to the command-line program: figures drawn by gnuplot, a program
 * the library never runs (a library someone embeds does not fork). */
#ifndef IMPACTDEM_CLI_PLOT_H
#define IMPACTDEM_CLI_PLOT_H

#include <stdbool.h>
#include <stddef.h>

/* Runs `gnuplot SCRIPT` inside folder `dir` (so the script names its data
 * and its PNG relative to the folder, and the folder can be moved), its
 * output to dir/SCRIPT.log. False, with the reason in `why`, when gnuplot
 * is not on PATH, cannot start or fails. */
bool cli_gnuplot_run(const char *dir, const char *script, char *why, size_t why_size);

/* An impact's z(t): writes dir/zt.gp, which plots dir/SERIES (series.csv:
 * t, z in SI) in mm and ms with delta and t_s marked, and draws dir/zt.png.
 * Returns false (reason in `why`) when the script cannot be written or
 * gnuplot fails; the run's results are not touched either way. */
bool cli_plot_zt(const char *dir, const char *series, const char *title, double delta, double t_s, char *why,
                 size_t why_size);

#endif
