/* The analysis of a sweep (definitions: docs/analysis.md), its parts in
 * files of their own (analysis_parts.h):
 *  - eq. (2.1) scaling: alpha (fig. 2), beta (fig. 3), the joint fit A, alpha, beta;
 *  - the force decomposition of figs. 4-6: window means of f_y/m and v^2 at
 *    chosen depths, a line per (group, depth), then a_z and a_v;
 *  - the stopping-time master curve (fig. 7) and its plateau;
 *  - eq. (4.2) solved for every run with the fitted and the paper's a_z, a_v. */
#include "impactdem/analyze.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis_internal.h"
#include "analysis/analysis_parts.h"
#include "analysis/force_points.h"
#include "core/fail.h"
#include "impactdem/fit.h"
#include "impactdem/model.h"
#include "util/median.h"


void idm_analysis_options_default(idm_analysis_options *o)
{
    memset(o, 0, sizeof *o);
    o->depths[0] = 1.0;
    o->depths[1] = 1.5;
    o->depths[2] = 2.0;
    o->n_depths = 3;
    o->depths_in_metres = false;
    o->window = IDM__DEFAULT_WINDOW;
    o->min_runs_per_depth = 3;
    o->plateau_onset = 2.0;
    o->ts_tolerance = 0.2;
    o->delta_tolerance = 0.5;
    o->d_over_dg_min = 0.0;
    o->d_over_dg_max = INFINITY;
}

void idm__est_set(idm_estimate *e, double value, double se, int n)
{
    e->ok = true;
    e->value = value;
    e->se = se;
    e->n = n;
    e->reason[0] = '\0';
    e->se_jackknife = NAN;
    e->jackknife_beds = 0;
    snprintf(e->jackknife_reason, sizeof e->jackknife_reason, "not computed");
}

void idm__est_none(idm_estimate *e, int n, const char *fmt, ...)
{
    e->ok = false;
    e->value = NAN;
    e->se = NAN;
    e->n = n;
    e->se_jackknife = NAN;
    e->jackknife_beds = 0;
    snprintf(e->jackknife_reason, sizeof e->jackknife_reason, "the estimate is undetermined");
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->reason, sizeof e->reason, fmt, ap);
    va_end(ap);
}

/* Mean and standard error of the mean (sd / sqrt(n), sd with n - 1). */
void idm__mean_sem(const double *x, int n, double *mean, double *sem)
{
    double s = 0;
    for (int i = 0; i < n; i++)
        s += x[i];
    double m = n > 0 ? s / n : NAN, ss = 0;
    for (int i = 0; i < n; i++)
        ss += (x[i] - m) * (x[i] - m);
    *mean = m;
    *sem = n > 1 ? sqrt(ss / (n - 1) / n) : NAN;
}

void idm_analysis_free(idm_analysis *a)
{
    if (!a)
        return;
    free(a->delta_over_d);
    free(a->H_over_d);
    free(a->compensated);
    free(a->v_i_over_V);
    free(a->t_s_over_tau_z);
    free(a->t_99_over_tau_z);
    free(a->t_first_over_tau_z);
    free(a->group_of_run);
    free(a->series_ok);
    if (a->series_problem)
        for (int i = 0; i < a->runs; i++)
            free(a->series_problem[i]);
    free(a->series_problem);
    free(a->groups);
    free(a->points);
    free(a->fits);
    idm_model_check *c[3] = {&a->check_fitted, &a->check_paper, &a->check_depth};
    for (int k = 0; k < 3; k++) {
        free(c[k]->t_s);
        free(c[k]->delta);
        free(c[k]->t_s_err);
        free(c[k]->delta_err);
        free(c[k]->t_99);
        free(c[k]->t_99_err);
    }
    memset(a, 0, sizeof *a);
}

double idm__depth_of(const idm_analysis_options *o, int k, double d)
{
    return o->depths_in_metres ? o->depths[k] : o->depths[k] * d;
}

/* ---- eq. (2.1) ---- */

/* ---- eq. (2.1) with d/d_g: does delta/d collapse over d? ---- */

/* ---- the rise at the end of the runs ---- */

/* ---- the settling time t_99 against t_s ---- */

/* ---- bed-to-bed scatter ---- */

/* ---- groups and the force decomposition ---- */

static idm_status idm__groups(const idm_run_set *set, idm_analysis *a)
{
    const int N = set->n;
    a->groups = calloc((size_t)(N ? N : 1), sizeof *a->groups);
    if (!a->groups)
        return idm_fail(IDM_ERR_MEMORY, "analyze: no memory for groups");
    for (int i = 0; i < N; i++) {
        const idm_run *r = &set->runs[i];
        int g = -1;
        for (int k = 0; k < a->n_groups && g < 0; k++)
            if (idm__same_value(a->groups[k].d, r->d) && idm__same_value(a->groups[k].rho_ratio, r->rho_ratio))
                g = k;
        if (g < 0) {
            g = a->n_groups++;
            a->groups[g].d = r->d;
            a->groups[g].rho_ratio = r->rho_ratio;
        }
        a->groups[g].n_runs++;
        a->group_of_run[i] = g;
    }
    /* order by (rho_ratio, d): insertion sort with the run map updated */
    for (int k = 1; k < a->n_groups; k++) {
        for (int j = k; j > 0; j--) {
            idm_run_group *p = &a->groups[j - 1], *q = &a->groups[j];
            bool swap = q->rho_ratio < p->rho_ratio || (q->rho_ratio == p->rho_ratio && q->d < p->d);
            if (!swap)
                break;
            idm_run_group t = *p;
            *p = *q;
            *q = t;
            for (int i = 0; i < N; i++) {
                if (a->group_of_run[i] == j)
                    a->group_of_run[i] = j - 1;
                else if (a->group_of_run[i] == j - 1)
                    a->group_of_run[i] = j;
            }
        }
    }
    return IDM_OK;
}

/* ---- eq. (4.2) fitted to the depths ---- */

/* ---- the uncertainty from shared packings: a jackknife over beds ---- */

/* ---- eq. (4.2) against every run ---- */

/* ---- the runs shown in figs. 1 and 4 ---- */

static void idm__chosen(const idm_run_set *set, idm_analysis *a)
{
    double best = INFINITY;
    a->fig1_run = -1;
    for (int i = 0; i < set->n; i++) {
        const idm_run *r = &set->runs[i];
        double dist = fabs(log(r->d / (30 * r->grain_diameter))) + fabs(log(r->rho_ratio)) + fabs(r->v_i - 1.0);
        if (a->series_ok[i] && dist < best) {
            best = dist;
            a->fig1_run = i;
        }
    }
    best = INFINITY;
    a->fig4_group = -1;
    for (int g = 0; g < a->n_groups; g++) {
        double dg = NAN;
        bool has_fit = false;
        for (int i = 0; i < set->n && isnan(dg); i++)
            if (a->group_of_run[i] == g)
                dg = set->runs[i].grain_diameter;
        for (int j = 0; j < a->n_fits; j++)
            if (a->fits[j].group == g && a->fits[j].ok)
                has_fit = true;
        double dist = fabs(log(a->groups[g].d / (20 * dg))) + fabs(log(a->groups[g].rho_ratio)) + (has_fit ? 0 : 100);
        if (dist < best) {
            best = dist;
            a->fig4_group = g;
        }
    }
}

idm_status idm_analysis_run(const idm_run_set *set, const idm_analysis_options *o, idm_analysis *out)
{
    memset(out, 0, sizeof *out);
    if (o->n_depths < 0 || o->n_depths > IDM_ANALYSIS_MAX_DEPTHS)
        return idm_fail(IDM_ERR_ARGUMENT, "analyze: %d depths, at most %d", o->n_depths, IDM_ANALYSIS_MAX_DEPTHS);
    for (int k = 0; k < o->n_depths; k++)
        if (!(isfinite(o->depths[k]) && o->depths[k] > 0))
            return idm_fail(IDM_ERR_ARGUMENT, "analyze: depth %d = %g must be > 0", k + 1, o->depths[k]);
    if (!(o->window > 0) || o->min_runs_per_depth < 2 || !(o->plateau_onset >= 0) || !(o->ts_tolerance > 0) ||
        !(o->delta_tolerance > 0))
        return idm_fail(IDM_ERR_ARGUMENT,
                        "analyze: window %g (> 0), runs per depth %d (>= 2), plateau onset %g (>= 0) and "
                        "tolerances %g, %g (> 0) out of range",
                        o->window, o->min_runs_per_depth, o->plateau_onset, o->ts_tolerance, o->delta_tolerance);
    out->options = *o;
    const int N = set->n;
    out->runs = N;
    out->failed = set->n_failed;
    out->skipped = set->n_skipped;
    size_t nd = (size_t)(N ? N : 1);
    out->delta_over_d = malloc(nd * sizeof(double));
    out->H_over_d = malloc(nd * sizeof(double));
    out->compensated = malloc(nd * sizeof(double));
    out->v_i_over_V = malloc(nd * sizeof(double));
    out->t_s_over_tau_z = malloc(nd * sizeof(double));
    out->t_99_over_tau_z = malloc(nd * sizeof(double));
    out->t_first_over_tau_z = malloc(nd * sizeof(double));
    out->group_of_run = calloc(nd, sizeof(int));
    out->series_ok = calloc(nd, sizeof(bool));
    out->series_problem = calloc(nd, sizeof(char *));
    double *scratch = malloc(nd * 3 * sizeof(double));
    idm_status st = IDM_OK;
    if (!out->delta_over_d || !out->H_over_d || !out->compensated || !out->v_i_over_V || !out->t_s_over_tau_z ||
        !out->t_99_over_tau_z || !out->t_first_over_tau_z || !out->group_of_run || !out->series_ok ||
        !out->series_problem || !scratch) {
        st = idm_fail(IDM_ERR_MEMORY, "analyze: no memory for %d runs", N);
        goto fail;
    }
    for (int i = 0; i < N; i++) {
        out->t_99_over_tau_z[i] = NAN; /* filled with the series */
        const idm_run *r = &set->runs[i];
        /* the summary's first stop; where it has none, the series' (idm__force_points) */
        out->t_first_over_tau_z[i] = r->t_first_stop > 0 ? r->t_first_stop / idm__tau_z(r) : NAN;
    }
    idm__scaling(set, out, scratch, scratch + nd, scratch + 2 * nd);
    idm__scatter(set, out);
    if ((st = idm__rise(set, out)) != IDM_OK)
        goto fail;
    if ((st = idm__size_fit(set, out)) != IDM_OK)
        goto fail;
    if ((st = idm__groups(set, out)) != IDM_OK)
        goto fail;
    if ((st = idm__force_points(set, out)) != IDM_OK)
        goto fail;
    if ((st = idm__force_fits(set, out)) != IDM_OK)
        goto fail;
    if ((st = idm__settling(set, out)) != IDM_OK)
        goto fail;
    if ((st = idm__model_check(set, out, IDM_MODEL_A_Z_PAPER, IDM_MODEL_A_V_PAPER, &out->check_paper)) != IDM_OK ||
        (st = idm__model_lag(set, out)) != IDM_OK)
        goto fail;
    if (out->a_z.ok && out->a_v.ok && out->a_z.value > 0 && out->a_v.value >= 0) {
        if ((st = idm__model_check(set, out, out->a_z.value, out->a_v.value, &out->check_fitted)) != IDM_OK)
            goto fail;
    } else {
        out->check_fitted.ok = false;
        out->check_fitted.a_z = out->a_z.value;
        out->check_fitted.a_v = out->a_v.value;
        snprintf(out->check_fitted.reason, sizeof out->check_fitted.reason, "%s",
                 !out->a_z.ok ? "needs a fitted a_z (undetermined)"
                 : !out->a_v.ok ? "needs a fitted a_v (undetermined)"
                                : "needs fitted a_z > 0 and a_v >= 0");
    }
    if ((st = idm__depth_fit(set, out, IDM_MODEL_A_Z_PAPER, IDM_MODEL_A_V_PAPER)) != IDM_OK)
        goto fail;
    if (out->a_z_depth.ok) {
        if ((st = idm__model_check(set, out, out->a_z_depth.value, out->a_v_depth.value, &out->check_depth)) != IDM_OK)
            goto fail;
    } else {
        out->check_depth.ok = false;
        out->check_depth.a_z = out->check_depth.a_v = NAN;
        snprintf(out->check_depth.reason, sizeof out->check_depth.reason, "the depth fit is undetermined");
    }
    if ((st = idm__jackknife(set, out)) != IDM_OK)
        goto fail;
    idm__chosen(set, out);
    free(scratch);
    return IDM_OK;
fail:
    free(scratch);
    idm_analysis_free(out);
    return st;
}
