/* The figures' files (figure_files.h). */
#include "analysis/figure_files.h"

#include <cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "analysis/analysis_internal.h"
#include "analysis/figure_files.h"
#include "analysis/force_points.h"
#include "core/fail.h"
#include "io/io_internal.h"
#include "impactdem/fit.h"
#include "impactdem/paper_protocol.h"
#include "impactdem/model.h"

/* Every output is written to a temporary name and renamed over the old one
 * when whole (io_internal.h): a full disk or a crash leaves the previous
 * figures and analysis.json as they were, never half of a new one. */
FILE *idm__open(const char *dir, const char *name, idm_status *st)
{
    char *p = idm__path_join(dir, name), tmp[PATH_MAX + 32];
    if (!p) {
        *st = idm_fail(IDM_ERR_MEMORY, "no memory for paths");
        return NULL;
    }
    FILE *f;
    idm_status s = idm__temp_fopen(p, "analysis output", tmp, sizeof tmp, &f);
    if (s != IDM_OK)
        *st = s;
    free(p);
    return f;
}

idm_status idm__close(FILE *f, const char *dir, const char *name)
{
    char *p = idm__path_join(dir, name), tmp[PATH_MAX + 32];
    if (!p || !idm__temp_path(p, tmp, sizeof tmp)) {
        fclose(f);
        free(p);
        return idm_fail(IDM_ERR_MEMORY, "no memory for paths");
    }
    idm_status st = idm__temp_fclose_commit(f, tmp, p, "analysis output");
    free(p);
    return st;
}

/* Drop an output opened by idm__open after an error elsewhere. */
void idm__abandon(FILE *f, const char *dir, const char *name)
{
    char *p = idm__path_join(dir, name), tmp[PATH_MAX + 32];
    if (p && idm__temp_path(p, tmp, sizeof tmp))
        idm__temp_abandon(f, tmp);
    else
        fclose(f);
    free(p);
}

/* Run names in CSV: commas and quotes replaced so that fields stay simple. */
void idm__csv_name(FILE *f, const char *s)
{
    for (; *s; s++)
        fputc(*s == ',' || *s == '"' || *s == '\n' ? '_' : *s, f);
}

void idm__gp_header(FILE *g, const char *png, const char *title)
{
    fprintf(g, "# gnuplot script written by impactdem analyze; run: gnuplot %.*s.gp\n", (int)(strlen(png) - 4), png);
    fprintf(g, "set terminal pngcairo size 900,650 enhanced font ',11'\n");
    fprintf(g, "set output '%s'\n", png);
    fprintf(g, "set datafile separator ','\n");
    fprintf(g, "set datafile missing 'nan'\n");
    fprintf(g, "set title \"%s\" noenhanced\n", title);
    fprintf(g, "set key top left box opaque\n");
    fprintf(g, "set grid\n");
}

/* The colour range of a quantity of the runs (rho/rho_g, or d/d_g with
 * by_size), explicit: gnuplot refuses an empty range ("empty cb range")
 * when every run has one value, and then draws no point. A single value
 * gets a factor 2 either side. */
void idm__cb_range_by(FILE *g, const idm_run_set *set, bool by_size)
{
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < set->n; i++) {
        const idm_run *r = &set->runs[i];
        const double v = by_size ? r->d / r->grain_diameter : r->rho_ratio;
        lo = fmin(lo, v);
        hi = fmax(hi, v);
    }
    if (!(lo > 0) || !isfinite(hi))
        return;
    if (hi < lo * 1.01) {
        lo /= 2;
        hi *= 2;
    }
    fprintf(g, "set cbrange [%.9g:%.9g]\n", lo, hi);
}

void idm__cb_range(FILE *g, const idm_run_set *set)
{
    idm__cb_range_by(g, set, false);
}
