/* The analysis of a sweep (definitions: docs/analysis.md):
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
#include "analysis/force_points.h"
#include "core/fail.h"
#include "impactdem/fit.h"
#include "impactdem/model.h"
#include "util/median.h"

/* The depth window's half-width, fraction of d, that campaigns record. */
#define IDM__DEFAULT_WINDOW 0.1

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

static void idm__est_set(idm_estimate *e, double value, double se, int n)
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

static void idm__est_none(idm_estimate *e, int n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void idm__est_none(idm_estimate *e, int n, const char *fmt, ...)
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
static void idm__mean_sem(const double *x, int n, double *mean, double *sem)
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

static double idm__depth_of(const idm_analysis_options *o, int k, double d)
{
    return o->depths_in_metres ? o->depths[k] : o->depths[k] * d;
}

/* ---- eq. (2.1) ---- */

/* Where the plateau of t[i] (t_s/tau_z or t_99/tau_z) against v_i/V starts,
 * over the runs with both > 0 and finite, leaving out those with skip[i]
 * (NULL: none); scratch holds 2 N doubles. */
static void idm__plateau_start(const idm_analysis *a, int N, const double *t, const bool *skip, double *scratch,
                               idm_plateau_start *out)
{
    double *x = scratch, *y = scratch + N;
    int m = 0;
    for (int i = 0; i < N; i++)
        if (!(skip && skip[i]) && a->v_i_over_V[i] > 0 && t[i] > 0 && isfinite(t[i])) {
            x[m] = a->v_i_over_V[i];
            y[m] = t[i];
            m++;
        }
    memset(out, 0, sizeof *out);
    idm_onset_fit f;
    if (idm_fit_plateau_onset(x, y, m, &f) != IDM_OK) {
        idm__est_none(&out->onset, m, "%s", idm_last_error());
        return;
    }
    idm__est_set(&out->onset, f.onset, f.onset_se, m);
    out->lo = f.onset_lo;
    out->hi = f.onset_hi;
    out->at_edge = f.onset_at_edge;
    out->plateau = f.plateau;
    out->slope = f.slope;
}

static void idm__scaling(const idm_run_set *set, idm_analysis *a, double *xa, double *xb, double *xc)
{
    const int N = set->n;
    for (int i = 0; i < N; i++) {
        const idm_run *r = &set->runs[i];
        a->delta_over_d[i] = r->delta > 0 ? r->delta / r->d : NAN;
        a->H_over_d[i] = r->H > 0 ? r->H / r->d : NAN;
        a->compensated[i] = NAN;
        double tau = sqrt(r->rho_ratio * r->d / r->gravity), V = sqrt(r->rho_ratio * r->gravity * r->d);
        a->v_i_over_V[i] = r->v_i / V;
        a->t_s_over_tau_z[i] = r->t_s / tau;
    }
    /* alpha: rho = rho_g only (or the one density of a set without rho_g),
     * log(delta/d) on log(H/d) */
    bool any_g = false, single = true;
    double only = NAN;
    for (int i = 0; i < N; i++) {
        const double R = set->runs[i].rho_ratio;
        any_g |= idm__same_value(R, 1.0);
        if (isnan(only))
            only = R;
        else if (!idm__same_value(R, only))
            single = false;
    }
    a->alpha_rho_ratio = any_g ? 1.0 : single ? only : NAN;
    int m = 0, excluded = 0;
    for (int i = 0; i < N; i++) {
        if (!idm__same_value(set->runs[i].rho_ratio, a->alpha_rho_ratio))
            continue;
        if (isnan(a->delta_over_d[i]) || isnan(a->H_over_d[i])) {
            excluded++;
            continue;
        }
        xa[m] = a->H_over_d[i];
        xb[m] = a->delta_over_d[i];
        m++;
    }
    if (m < 3) {
        if (isnan(a->alpha_rho_ratio))
            idm__est_none(&a->alpha, 0, "needs >= 3 runs at rho/rho_g = 1 (or at a single density); none at 1");
        else
            idm__est_none(&a->alpha, m,
                          "needs >= 3 runs with rho/rho_g = %g and delta, H > 0; found %d (%d more with delta or H <= 0)",
                          a->alpha_rho_ratio, m, excluded);
    } else {
        idm_power_fit pf;
        if (idm_fit_power(xa, xb, m, &pf) == IDM_OK)
            idm__est_set(&a->alpha, pf.exponent, pf.exponent_se, m);
        else
            idm__est_none(&a->alpha, m, "%s", idm_last_error());
    }
    /* beta: all runs, log[(delta/d)(H/d)^-alpha] on log(rho/rho_g) */
    m = 0;
    for (int i = 0; i < N; i++) {
        if (isnan(a->delta_over_d[i]) || isnan(a->H_over_d[i]))
            continue;
        if (a->alpha.ok)
            a->compensated[i] = a->delta_over_d[i] * pow(a->H_over_d[i], -a->alpha.value);
        xa[m] = set->runs[i].rho_ratio;
        xb[m] = a->compensated[i];
        m++;
    }
    if (!a->alpha.ok) {
        idm__est_none(&a->beta, m, "needs alpha, which is undetermined");
    } else if (m < 3) {
        idm__est_none(&a->beta, m, "needs >= 3 runs with delta, H > 0; found %d", m);
    } else {
        idm_power_fit pf;
        if (idm_fit_power(xa, xb, m, &pf) == IDM_OK)
            idm__est_set(&a->beta, pf.exponent, pf.exponent_se, m);
        else
            idm__est_none(&a->beta, m, "%s (are all runs at one density ratio?)", idm_last_error());
    }
    /* joint fit of eq. (2.1) */
    m = 0;
    for (int i = 0; i < N; i++) {
        if (isnan(a->delta_over_d[i]) || isnan(a->H_over_d[i]))
            continue;
        xa[m] = a->delta_over_d[i];
        xb[m] = set->runs[i].rho_ratio;
        xc[m] = a->H_over_d[i];
        m++;
    }
    idm_scaling_fit sf;
    if (m < 4) {
        const char *why = "needs >= 4 runs with delta, H > 0";
        idm__est_none(&a->A, m, "%s; found %d", why, m);
        idm__est_none(&a->alpha_joint, m, "%s; found %d", why, m);
        idm__est_none(&a->beta_joint, m, "%s; found %d", why, m);
    } else if (idm_fit_scaling(xa, xb, xc, m, &sf) == IDM_OK) {
        idm__est_set(&a->A, sf.A, sf.A_se, m);
        idm__est_set(&a->alpha_joint, sf.alpha, sf.alpha_se, m);
        idm__est_set(&a->beta_joint, sf.beta, sf.beta_se, m);
    } else {
        char why[200];
        snprintf(why, sizeof why, "%s", idm_last_error());
        idm__est_none(&a->A, m, "%s", why);
        idm__est_none(&a->alpha_joint, m, "%s", why);
        idm__est_none(&a->beta_joint, m, "%s", why);
    }
    /* stopping-time plateau */
    m = 0;
    for (int i = 0; i < N; i++)
        if (a->v_i_over_V[i] > a->options.plateau_onset && set->runs[i].t_s > 0)
            xa[m++] = a->t_s_over_tau_z[i];
    if (m < 2) {
        idm__est_none(&a->ts_plateau, m, "needs >= 2 runs with v_i/V > %g and t_s > 0; found %d",
                      a->options.plateau_onset, m);
    } else {
        double mean, sem;
        idm__mean_sem(xa, m, &mean, &sem);
        idm__est_set(&a->ts_plateau, mean, sem, m);
    }
    idm__plateau_start(a, N, a->t_s_over_tau_z, NULL, xb, &a->ts_start);
}

/* ---- eq. (2.1) with d/d_g: does delta/d collapse over d? ---- */

static idm_status idm__size_fit(const idm_run_set *set, idm_analysis *a)
{
    const int N = set->n;
    double *X = malloc((size_t)(N ? N : 1) * 4 * sizeof *X), *y = malloc((size_t)(N ? N : 1) * sizeof *y);
    if (!X || !y) {
        free(X);
        free(y);
        return idm_fail(IDM_ERR_MEMORY, "analyze: no memory");
    }
    int m = 0;
    for (int i = 0; i < N; i++) {
        const idm_run *r = &set->runs[i];
        if (isnan(a->delta_over_d[i]) || isnan(a->H_over_d[i]))
            continue;
        X[4 * m] = 1.0;
        X[4 * m + 1] = log(r->rho_ratio);
        X[4 * m + 2] = log(a->H_over_d[i]);
        X[4 * m + 3] = log(r->d / r->grain_diameter);
        y[m++] = log(a->delta_over_d[i]);
    }
    idm_fit f;
    if (m < 6) {
        idm__est_none(&a->size_kappa, m, "needs >= 6 runs with delta, H > 0; found %d", m);
    } else if (idm_fit_ols(X, y, m, 4, &f) != IDM_OK) {
        idm__est_none(&a->size_kappa, m, "%s (are all runs at one d, or one density ratio?)", idm_last_error());
    } else {
        const double A = exp(f.coef[0]);
        idm__est_set(&a->size_A, A, A * f.se[0], m);
        idm__est_set(&a->size_beta, f.coef[1], f.se[1], m);
        idm__est_set(&a->size_alpha, f.coef[2], f.se[2], m);
        idm__est_set(&a->size_kappa, f.coef[3], f.se[3], m);
    }
    if (!a->size_kappa.ok) {
        a->size_A = a->size_alpha = a->size_beta = a->size_kappa;
    }
    free(X);
    free(y);
    return IDM_OK;
}

/* ---- the rise at the end of the runs ---- */

static idm_status idm__rise(const idm_run_set *set, idm_analysis *a)
{
    const int N = set->n;
    double *q = malloc((size_t)(N ? N : 1) * sizeof *q);
    if (!q)
        return idm_fail(IDM_ERR_MEMORY, "analyze: no memory");
    a->rise_runs = a->rising_runs = 0;
    for (int i = 0; i < N; i++) {
        const idm_run *r = &set->runs[i];
        if (!(r->delta > 0))
            continue;
        a->rise_runs++;
        if (r->rise >= IDM_ANALYSIS_RISE_THRESHOLD * r->delta)
            q[a->rising_runs++] = r->rise / r->delta;
    }
    const double n = a->rise_runs, p = n > 0 ? a->rising_runs / n : NAN;
    a->rising_share = p;
    a->rising_share_se = n > 0 ? sqrt(p * (1 - p) / n) : NAN;
    qsort(q, (size_t)a->rising_runs, sizeof *q, idm__cmp_double);
    a->rise_median = a->rising_runs > 0 ? idm__median_sorted(q, a->rising_runs) : NAN;
    free(q);
    return IDM_OK;
}

/* ---- the settling time t_99 against t_s ---- */

static double idm__tau_z(const idm_run *r)
{
    return sqrt(r->rho_ratio * r->d / r->gravity);
}

/* Mean of t_99/tau_z over the runs above the plateau onset that have one,
 * leaving out those with skip[i] (NULL: none); scratch holds N doubles. */
static void idm__t99_plateau(const idm_analysis *a, int N, const bool *skip, double *scratch, idm_estimate *out)
{
    int m = 0;
    for (int i = 0; i < N; i++)
        if (!(skip && skip[i]) && a->v_i_over_V[i] > a->options.plateau_onset && isfinite(a->t_99_over_tau_z[i]))
            scratch[m++] = a->t_99_over_tau_z[i];
    if (m < 2) {
        idm__est_none(out, m, "needs >= 2 runs with v_i/V > %g and a t_99; found %d", a->options.plateau_onset, m);
        return;
    }
    double mean, sem;
    idm__mean_sem(scratch, m, &mean, &sem);
    idm__est_set(out, mean, sem, m);
}

/* Median of lag[i] (NaN: left out) over the runs that have a t_99 and lie
 * above the plateau onset (above) or at or below it; scratch holds N
 * doubles, n (if not NULL) gets the count. */
static double idm__lag_median(const idm_analysis *a, int N, const double *lag, bool above, double *scratch, int *n)
{
    int m = 0;
    for (int i = 0; i < N; i++)
        if (isfinite(a->t_99_over_tau_z[i]) && isfinite(lag[i]) && (a->v_i_over_V[i] > a->options.plateau_onset) == above)
            scratch[m++] = lag[i];
    qsort(scratch, (size_t)m, sizeof *scratch, idm__cmp_double);
    if (n)
        *n = m;
    return idm__median_sorted(scratch, m);
}

static idm_status idm__settling(const idm_run_set *set, idm_analysis *a)
{
    const int N = set->n;
    double *lag = malloc((size_t)(N ? N : 1) * 2 * sizeof *lag);
    if (!lag)
        return idm_fail(IDM_ERR_MEMORY, "analyze: no memory");
    a->settle_runs = 0;
    for (int i = 0; i < N; i++) {
        a->settle_runs += isfinite(a->t_99_over_tau_z[i]);
        lag[i] = a->t_s_over_tau_z[i] - a->t_99_over_tau_z[i];
    }
    a->settle_lag_low = idm__lag_median(a, N, lag, false, lag + N, &a->settle_lag_n_low);
    a->settle_lag_high = idm__lag_median(a, N, lag, true, lag + N, &a->settle_lag_n_high);
    idm__t99_plateau(a, N, NULL, lag + N, &a->t99_plateau);
    idm__plateau_start(a, N, a->t_99_over_tau_z, NULL, lag, &a->t99_start); /* the lags are done with */
    free(lag);
    return IDM_OK;
}

/* Eq. (4.2)'s own lag t_s - t_99 with the paper's a_z, a_v over the same
 * runs (its last percent of depth takes time too: the runs' lag beyond it
 * is the creep). After the paper's model check. */
static idm_status idm__model_lag(const idm_run_set *set, idm_analysis *a)
{
    const int N = set->n;
    const idm_model_check *c = &a->check_paper;
    a->model_lag_low = a->model_lag_high = NAN;
    if (!c->ok)
        return IDM_OK;
    double *lag = malloc((size_t)(N ? N : 1) * 2 * sizeof *lag);
    if (!lag)
        return idm_fail(IDM_ERR_MEMORY, "analyze: no memory");
    for (int i = 0; i < N; i++)
        lag[i] = (c->t_s[i] - c->t_99[i]) / idm__tau_z(&set->runs[i]);
    a->model_lag_low = idm__lag_median(a, N, lag, false, lag + N, NULL);
    a->model_lag_high = idm__lag_median(a, N, lag, true, lag + N, NULL);
    free(lag);
    return IDM_OK;
}

/* ---- bed-to-bed scatter ---- */

/* Runs that repeat one impact: same d, rho/rho_g and requested v_i (to 1e-9
 * relative) and mass model. */
static bool same_impact(const idm_run *a, const idm_run *b)
{
    return fabs(a->d - b->d) <= 1e-9 * a->d && fabs(a->rho_ratio - b->rho_ratio) <= 1e-9 * a->rho_ratio &&
           fabs(a->v_i_requested - b->v_i_requested) <= 1e-9 * fabs(a->v_i_requested) &&
           strcmp(a->mass_model, b->mass_model) == 0;
}

/* Pooled relative standard deviation over the sets of repeated impacts:
 * s^2 = sum over sets of sum ((x - mean) / mean)^2 / sum (n_set - 1), with
 * the standard error s / sqrt(2 dof) of a normal sample. */
static void idm__scatter(const idm_run_set *set, idm_analysis *a)
{
    const int N = set->n;
    double ss_delta = 0, ss_ts = 0;
    int dof = 0, in_sets = 0, sets = 0;
    for (int i = 0; i < N; i++) {
        bool first = true;
        for (int j = 0; j < i && first; j++)
            first = !same_impact(&set->runs[j], &set->runs[i]);
        if (!first)
            continue;
        int n = 0;
        double md = 0, mt = 0;
        for (int j = i; j < N; j++)
            if (same_impact(&set->runs[i], &set->runs[j]) && set->runs[j].delta > 0 && set->runs[j].t_s > 0) {
                md += set->runs[j].delta;
                mt += set->runs[j].t_s;
                n++;
            }
        if (n < 2)
            continue;
        md /= n;
        mt /= n;
        for (int j = i; j < N; j++)
            if (same_impact(&set->runs[i], &set->runs[j]) && set->runs[j].delta > 0 && set->runs[j].t_s > 0) {
                const double ed = (set->runs[j].delta - md) / md, et = (set->runs[j].t_s - mt) / mt;
                ss_delta += ed * ed;
                ss_ts += et * et;
            }
        dof += n - 1;
        in_sets += n;
        sets++;
    }
    a->realisation_sets = sets;
    if (dof < 1) {
        idm__est_none(&a->delta_scatter, 0, "no impact is repeated on another bed or at another x0");
        idm__est_none(&a->ts_scatter, 0, "no impact is repeated on another bed or at another x0");
        return;
    }
    const double sd = sqrt(ss_delta / dof), st = sqrt(ss_ts / dof);
    idm__est_set(&a->delta_scatter, sd, sd / sqrt(2.0 * dof), in_sets);
    idm__est_set(&a->ts_scatter, st, st / sqrt(2.0 * dof), in_sets);
}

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

static idm_status idm__add_point(idm_analysis *a, int *cap, const idm_force_point *p)
{
    if (a->n_points == *cap) {
        int nc = *cap ? 2 * *cap : 64;
        idm_force_point *q = realloc(a->points, (size_t)nc * sizeof *q);
        if (!q)
            return idm_fail(IDM_ERR_MEMORY, "analyze: no memory for force points");
        a->points = q;
        *cap = nc;
    }
    a->points[a->n_points++] = *p;
    return IDM_OK;
}

/* The first time z reaches IDM_ANALYSIS_SETTLE_FRACTION delta, linear
 * between the row before and the row that does (NaN if none does). */
static double idm__settle_time(const idm_series *s, double delta)
{
    const double target = IDM_ANALYSIS_SETTLE_FRACTION * delta;
    if (!(delta > 0))
        return NAN;
    for (int j = 0; j < s->n; j++) {
        if (s->t[j] < 0 || s->z[j] < target)
            continue;
        if (j == 0 || s->t[j - 1] < 0 || !(s->z[j] > s->z[j - 1]))
            return s->t[j];
        const double f = (target - s->z[j - 1]) / (s->z[j] - s->z[j - 1]);
        return s->t[j - 1] + f * (s->t[j] - s->t[j - 1]);
    }
    return NAN;
}

/* Run i's points from its force_points.json (the series is gone): every
 * depth asked for must have been tried there, with the same window. */
static idm_status idm__cached_force_points(const idm_run_set *set, idm_analysis *a, int i, int *cap, bool *used,
                                          bool *drawable)
{
    const idm_analysis_options *o = &a->options;
    const idm_run *r = &set->runs[i];
    idm__cached_points c;
    *used = *drawable = false;
    idm_status st = idm__points_load(r, o->window, &c);
    if (st == IDM_ERR_FORMAT && idm__points_load(r, NAN, &c) == IDM_OK) {
        /* kept with another window: its points do not serve, its z(t) does */
        a->t_99_over_tau_z[i] = idm__settle_time(&c.trajectory, r->delta) / idm__tau_z(r);
        idm__cached_points_free(&c);
        return IDM_OK;
    }
    if (st != IDM_OK)
        return st == IDM_ERR_MEMORY ? st : IDM_OK;
    bool all = true;
    for (int k = 0; k < o->n_depths && all; k++) {
        bool tried = false;
        for (int q = 0; q < c.n_depths; q++)
            tried |= idm__same_value(c.depths[q], idm__depth_of(o, k, r->d));
        all = tried;
    }
    for (int k = 0; all && k < o->n_depths && st == IDM_OK; k++) {
        const double z = idm__depth_of(o, k, r->d);
        for (int q = 0; q < c.n_points && st == IDM_OK; q++)
            if (idm__same_value(c.points[q].depth, z) && r->delta >= z) {
                idm_force_point p = c.points[q];
                p.run = i;
                p.group = a->group_of_run[i];
                p.depth_index = k;
                p.depth = z;
                st = idm__add_point(a, cap, &p);
            }
    }
    *drawable = all && c.trajectory.n > 0;
    /* the kept trajectory is thinned to ~400 rows: t_99 to within one of them */
    a->t_99_over_tau_z[i] = idm__settle_time(&c.trajectory, r->delta) / idm__tau_z(r);
    idm__cached_points_free(&c);
    *used = all && st == IDM_OK;
    return st;
}

static idm_status idm__force_points(const idm_run_set *set, idm_analysis *a)
{
    const idm_analysis_options *o = &a->options;
    const int N = set->n;
    int cap = 0;
    for (int i = 0; i < N; i++) {
        const idm_run *r = &set->runs[i];
        idm_series s;
        idm_status st = idm_series_load(r, &s);
        if (st == IDM_ERR_MEMORY)
            return st;
        if (st != IDM_OK) {
            char *why = idm__strdup(idm_last_error());
            bool cached = false, drawable = false;
            st = idm__cached_force_points(set, a, i, &cap, &cached, &drawable);
            if (st != IDM_OK || !why) {
                free(why);
                return st != IDM_OK ? st : idm_fail(IDM_ERR_MEMORY, "analyze: no memory");
            }
            if (cached) {
                a->series_ok[i] = drawable; /* fig. 1 needs a z(t) */
                free(why);
            } else {
                a->series_problem[i] = why;
            }
            continue;
        }
        a->series_ok[i] = true;
        a->t_99_over_tau_z[i] = idm__settle_time(&s, r->delta) / idm__tau_z(r);
        const int first = a->n_points;
        double tried[IDM_ANALYSIS_MAX_DEPTHS];
        for (int k = 0; k < o->n_depths; k++) {
            const double z = idm__depth_of(o, k, r->d);
            tried[k] = z;
            idm_force_point p;
            if (!idm__window_point(&s, r, z, o->window, &p))
                continue; /* depth not reached, or no row in the window */
            p.run = i;
            p.group = a->group_of_run[i];
            p.depth_index = k;
            if ((st = idm__add_point(a, &cap, &p)) != IDM_OK) {
                idm_series_free(&s);
                return st;
            }
        }
        /* kept beside the run: the series is not committed with a campaign
         * (a folder that cannot be written only loses the cache). Only with
         * the default window: another is a study of the series, which must
         * not replace the record a campaign commits. */
        st = o->window == IDM__DEFAULT_WINDOW
                 ? idm__points_save(r, o->window, tried, o->n_depths, a->points + first, a->n_points - first, &s)
                 : IDM_OK;
        idm_series_free(&s);
        if (st == IDM_ERR_MEMORY)
            return st;
    }
    return IDM_OK;
}

static idm_status idm__force_fits(const idm_run_set *set, idm_analysis *a)
{
    const idm_analysis_options *o = &a->options;
    const int G = a->n_groups, K = o->n_depths;
    a->fits = calloc((size_t)(G * K > 0 ? G * K : 1), sizeof *a->fits);
    double *x = malloc((size_t)(a->n_points + 1) * 2 * sizeof *x);
    if (!a->fits || !x) {
        free(x);
        return idm_fail(IDM_ERR_MEMORY, "analyze: no memory for force fits");
    }
    double *y = x + a->n_points + 1;
    for (int g = 0; g < G; g++) {
        double gravity = NAN;
        for (int i = 0; i < set->n && isnan(gravity); i++)
            if (a->group_of_run[i] == g)
                gravity = set->runs[i].gravity;
        const idm_run_group *gr = &a->groups[g];
        for (int k = 0; k < K; k++) {
            idm_force_fit *f = &a->fits[a->n_fits++];
            f->group = g;
            f->depth_index = k;
            f->depth = idm__depth_of(o, k, gr->d);
            f->x_az = gravity * f->depth / (gr->rho_ratio * gr->d);
            f->x_av = 1.0 / (gr->rho_ratio * gr->d);
            f->fz_over_m = f->fz_over_m_se = f->inv_d1 = f->inv_d1_se = f->d1 = f->d1_se = NAN;
            int n = 0;
            for (int j = 0; j < a->n_points; j++)
                if (a->points[j].group == g && a->points[j].depth_index == k) {
                    x[n] = a->points[j].v2;
                    y[n] = a->points[j].reduced_accel;
                    n++;
                }
            f->n = n;
            if (n < o->min_runs_per_depth) {
                snprintf(f->reason, sizeof f->reason,
                         "only %d run(s) of the group reach z = %g m while moving down (%d needed)", n, f->depth,
                         o->min_runs_per_depth);
                continue;
            }
            idm_line_fit lf;
            if (idm_fit_line(x, y, n, &lf) != IDM_OK) {
                snprintf(f->reason, sizeof f->reason, "%s", idm_last_error());
                continue;
            }
            f->ok = true;
            f->fz_over_m = lf.intercept;
            f->fz_over_m_se = lf.intercept_se;
            f->inv_d1 = lf.slope;
            f->inv_d1_se = lf.slope_se;
            if (lf.slope > 0) {
                f->d1 = 1.0 / lf.slope;
                f->d1_se = lf.slope_se / (lf.slope * lf.slope);
            } else {
                snprintf(f->reason, sizeof f->reason, "slope 1/d_1 = %g <= 0: d_1 undefined", lf.slope);
            }
        }
    }
    /* d_1/d per group: mean over its depths */
    for (int g = 0; g < G; g++) {
        int m = 0;
        double single_se = NAN;
        for (int j = 0; j < a->n_fits; j++) {
            const idm_force_fit *f = &a->fits[j];
            if (f->group == g && f->ok && isfinite(f->d1)) {
                x[m++] = f->d1 / a->groups[g].d;
                single_se = f->d1_se / a->groups[g].d;
            }
        }
        if (m == 0) {
            idm__est_none(&a->groups[g].d1_over_d, 0, "no depth with a fit and d_1 > 0");
        } else {
            double mean, sem;
            idm__mean_sem(x, m, &mean, &sem);
            idm__est_set(&a->groups[g].d1_over_d, mean, m > 1 ? sem : single_se, m);
        }
    }
    /* d_1/d at rho = rho_g: mean over those groups */
    {
        int m = 0;
        double single_se = NAN;
        for (int g = 0; g < G; g++)
            if (idm__same_value(a->groups[g].rho_ratio, 1.0) && a->groups[g].d1_over_d.ok) {
                x[m++] = a->groups[g].d1_over_d.value;
                single_se = a->groups[g].d1_over_d.se;
            }
        if (m == 0) {
            idm__est_none(&a->d1_over_d, 0, "no group with rho/rho_g = 1 has a d_1 estimate");
        } else {
            double mean, sem;
            idm__mean_sem(x, m, &mean, &sem);
            idm__est_set(&a->d1_over_d, mean, m > 1 ? sem : single_se, m);
        }
    }
    /* a_z: F_z/m = a_z (rho_g g z/(rho d)); a_v: 1/d_1 = a_v rho_g/(rho d); lines through the origin */
    for (int which = 0; which < 2; which++) {
        int m = 0;
        for (int j = 0; j < a->n_fits; j++) {
            const idm_force_fit *f = &a->fits[j];
            if (!f->ok)
                continue;
            x[m] = which == 0 ? f->x_az : f->x_av;
            y[m] = which == 0 ? f->fz_over_m : f->inv_d1;
            m++;
        }
        idm_estimate *e = which == 0 ? &a->a_z : &a->a_v;
        idm_line_fit lf;
        if (m < 2)
            idm__est_none(e, m, "needs >= 2 (group, depth) force fits; found %d", m);
        else if (idm_fit_proportional(x, y, m, &lf) != IDM_OK)
            idm__est_none(e, m, "%s", idm_last_error());
        else
            idm__est_set(e, lf.slope, lf.slope_se, m);
    }
    free(x);
    return IDM_OK;
}

/* ---- eq. (4.2) fitted to the depths ---- */

/* ln(delta of eq. (4.2) / delta of run r) at a_z = exp(la), a_v = exp(lb). */
static bool idm__log_depth_ratio(const idm_run *r, double la, double lb, double *out)
{
    const idm_model m = {r->d, r->rho_ratio, r->gravity, exp(la), exp(lb)};
    idm_model_result res;
    if (idm_model_solve(&m, r->v_i, &res) != IDM_OK || !(res.delta > 0))
        return false;
    *out = log(res.delta / r->delta);
    return true;
}

/* d r / d(ln a_z), d r / d(ln a_v) of run r by central differences (the
 * solutions are accurate to ~1e-10); false if a solve fails. */
static bool idm__depth_jacobian_row(const idm_run *r, double la, double lb, double j[2])
{
    const double h = 1e-5;
    double rp, rm;
    if (!idm__log_depth_ratio(r, la + h, lb, &rp) || !idm__log_depth_ratio(r, la - h, lb, &rm))
        return false;
    j[0] = (rp - rm) / (2 * h);
    if (!idm__log_depth_ratio(r, la, lb + h, &rp) || !idm__log_depth_ratio(r, la, lb - h, &rm))
        return false;
    j[1] = (rp - rm) / (2 * h);
    return true;
}

/* Residuals of every used run at (la, lb); false if a solve fails. */
static bool idm__depth_residuals(const idm_run_set *set, const int *use, int m, double la, double lb, double *r,
                                 double *rss)
{
    *rss = 0;
    for (int k = 0; k < m; k++) {
        if (!idm__log_depth_ratio(&set->runs[use[k]], la, lb, &r[k]))
            return false;
        *rss += r[k] * r[k];
    }
    return true;
}

/* The box the depth fit searches: beyond it a solution of eq. (4.2) costs
 * ever more steps, and no campaign of this model comes near it. */
#define IDM__DEPTH_FIT_BOUND 1e3

/* (ln a_z, ln a_v) on the edge of the box |ln| <= bound. */
static bool idm__at_edge(double la, double lb, double bound)
{
    return fabs(la) >= bound * (1 - 1e-9) || fabs(lb) >= bound * (1 - 1e-9);
}

/* Least squares on ln delta over (ln a_z, ln a_v), from (a_z0, a_v0):
 * Gauss-Newton, the Jacobian by central differences (the solutions are
 * accurate to ~1e-10), steps halved until the sum of squares falls; the
 * standard errors from the last linearisation, s^2 (J^T J)^-1. */
static idm_status idm__depth_fit(const idm_run_set *set, idm_analysis *a, double a_z0, double a_v0)
{
    const int N = set->n;
    int *use = malloc((size_t)(N ? N : 1) * sizeof *use);
    double *r = malloc((size_t)(N ? N : 1) * 4 * sizeof *r);
    if (!use || !r) {
        free(use);
        free(r);
        return idm_fail(IDM_ERR_MEMORY, "analyze: no memory for the depth fit");
    }
    double *J = r + N, *rt = J + 2 * N;
    int m = 0;
    bool speeds = false; /* more than one v_i/V */
    for (int i = 0; i < N; i++)
        if (set->runs[i].delta > 0 && set->runs[i].v_i >= 0) {
            const double u = a->v_i_over_V[i], u0 = a->v_i_over_V[m ? use[0] : i];
            speeds |= fabs(u - u0) > 1e-6 * fabs(u0);
            use[m++] = i;
        }
    a->depth_fit_rms = NAN;
    const double bound = log(IDM__DEPTH_FIT_BOUND);
    double la = log(a_z0), lb = log(a_v0), rss = 0;
    const char *why = NULL;
    idm_fit f;
    if (m < 3) {
        why = "needs >= 3 runs with delta > 0";
    } else if (!speeds) {
        why = "needs runs at more than one v_i/V (a_z and a_v act apart only over a range of speeds)";
    } else if (!idm__depth_residuals(set, use, m, la, lb, r, &rss)) {
        why = "eq. (4.2) could not be solved for every run";
    } else {
        for (int it = 0; it < 30 && !why; it++) {
            for (int k = 0; k < m && !why; k++) {
                if (!idm__depth_jacobian_row(&set->runs[use[k]], la, lb, J + 2 * k))
                    why = "eq. (4.2) could not be solved near the fit";
                rt[k] = -r[k];
            }
            if (why || idm_fit_ols(J, rt, m, 2, &f) != IDM_OK) {
                why = why ? why : "the depths do not determine both a_z and a_v";
                break;
            }
            double lambda = 1, rss_new = INFINITY;
            /* at most a factor e per step, and never out of the box */
            const double big = fmax(fabs(f.coef[0]), fabs(f.coef[1]));
            if (big > 1)
                lambda = 1 / big;
            for (; lambda > 1e-3; lambda *= 0.5) {
                const double la_new = fmin(fmax(la + lambda * f.coef[0], -bound), bound);
                const double lb_new = fmin(fmax(lb + lambda * f.coef[1], -bound), bound);
                if (idm__depth_residuals(set, use, m, la_new, lb_new, rt, &rss_new) && rss_new <= rss) {
                    la = la_new;
                    lb = lb_new;
                    break;
                }
            }
            if (lambda <= 1e-3)
                break; /* no descent left along Gauss-Newton's direction: at the minimum */
            const bool converged = idm__at_edge(la, lb, bound) || rss - rss_new <= 1e-12 * rss ||
                                   (fabs(lambda * f.coef[0]) < 1e-10 && fabs(lambda * f.coef[1]) < 1e-10);
            memcpy(r, rt, (size_t)m * sizeof *r); /* the accepted step's residuals */
            rss = rss_new;
            if (converged)
                break;
        }
    }
    if (!why && idm__at_edge(la, lb, bound))
        why = "the fit runs to the edge of its box (a_z or a_v at 1e-3 or 1e3): eq. (4.2) does not describe these depths";
    /* the standard errors: s^2 (J^T J)^-1 with J at the fit */
    double s00 = 0, s01 = 0, s11 = 0;
    for (int k = 0; k < m && !why; k++) {
        double j[2];
        if (!idm__depth_jacobian_row(&set->runs[use[k]], la, lb, j)) {
            why = "eq. (4.2) could not be solved near the fit";
            break;
        }
        s00 += j[0] * j[0];
        s01 += j[0] * j[1];
        s11 += j[1] * j[1];
    }
    const double det = s00 * s11 - s01 * s01;
    if (!why && !(det > 1e-12 * s00 * s11))
        why = "the depths do not determine both a_z and a_v";
    if (why) {
        idm__est_none(&a->a_z_depth, m, "%s", why);
        idm__est_none(&a->a_v_depth, m, "%s", why);
    } else {
        const double s2 = rss / (m - 2);
        const double se_la = sqrt(s2 * s11 / det), se_lb = sqrt(s2 * s00 / det);
        idm__est_set(&a->a_z_depth, exp(la), exp(la) * se_la, m);
        idm__est_set(&a->a_v_depth, exp(lb), exp(lb) * se_lb, m);
        a->depth_fit_rms = sqrt(rss / m);
    }
    free(use);
    free(r);
    return IDM_OK;
}

/* ---- the uncertainty from shared packings: a jackknife over beds ---- */

/* Runs thrown on one bed at one x0 share the packing under the impact
 * point. Without a bed name each run is its own packing. */
static bool idm__same_packing(const idm_run *a, const idm_run *b)
{
    if (a == b)
        return true;
    if (!a->bed[0] || !b->bed[0] || strcmp(a->bed, b->bed) != 0)
        return false;
    return isnan(a->x0) ? isnan(b->x0) : idm__same_value(a->x0, b->x0);
}

/* The estimates the jackknife gives a second standard error. */
static idm_estimate *idm__jackknifed(idm_analysis *a, int k)
{
    idm_estimate *e[] = {&a->alpha,      &a->beta,       &a->A,          &a->alpha_joint, &a->beta_joint,
                         &a->size_A,     &a->size_alpha, &a->size_beta,  &a->size_kappa,  &a->a_z,
                         &a->a_v,        &a->d1_over_d,  &a->ts_plateau, &a->t99_plateau, &a->a_z_depth,
                         &a->a_v_depth,  &a->ts_start.onset, &a->t99_start.onset};
    return k < (int)(sizeof e / sizeof e[0]) ? e[k] : NULL;
}

/* Every estimate of eq. (2.1), figs. 4-7 made again from the runs outside
 * packing c: the same functions on the subset (the force points of the
 * left-out runs dropped, not recomputed). */
static idm_status idm__estimates_without(const idm_run_set *set, const idm_analysis *a, const int *packing, int c,
                                         idm_analysis *t)
{
    const int N = set->n;
    memset(t, 0, sizeof *t);
    t->options = a->options;
    idm_run_set sub = {0};
    sub.runs = malloc((size_t)(N ? N : 1) * sizeof *sub.runs);
    const size_t nd = (size_t)(N ? N : 1);
    t->delta_over_d = malloc(nd * sizeof(double));
    t->H_over_d = malloc(nd * sizeof(double));
    t->compensated = malloc(nd * sizeof(double));
    t->v_i_over_V = malloc(nd * sizeof(double));
    t->t_s_over_tau_z = malloc(nd * sizeof(double));
    t->groups = malloc((size_t)(a->n_groups ? a->n_groups : 1) * sizeof *t->groups);
    t->points = malloc((size_t)(a->n_points ? a->n_points : 1) * sizeof *t->points);
    double *scratch = malloc(nd * 3 * sizeof(double));
    bool *left_out = malloc(nd * sizeof *left_out);
    idm_status st = IDM_OK;
    if (!sub.runs || !t->delta_over_d || !t->H_over_d || !t->compensated || !t->v_i_over_V || !t->t_s_over_tau_z ||
        !t->groups || !t->points || !scratch || !left_out) {
        st = idm_fail(IDM_ERR_MEMORY, "analyze: no memory for the jackknife");
        goto done;
    }
    for (int i = 0; i < N; i++)
        if (packing[i] != c)
            sub.runs[sub.n++] = set->runs[i]; /* shallow: the strings stay the set's */
    t->runs = sub.n;
    idm__scaling(&sub, t, scratch, scratch + nd, scratch + 2 * nd);
    /* started from the whole set's fit, which the subset's is near */
    const bool warm = a->a_z_depth.ok && a->a_v_depth.ok;
    if ((st = idm__size_fit(&sub, t)) != IDM_OK ||
        (st = idm__depth_fit(&sub, t, warm ? a->a_z_depth.value : IDM_MODEL_A_Z_PAPER,
                             warm ? a->a_v_depth.value : IDM_MODEL_A_V_PAPER)) != IDM_OK)
        goto done;
    /* the force fits run over the whole set's groups, with the points of the runs kept */
    memcpy(t->groups, a->groups, (size_t)a->n_groups * sizeof *t->groups);
    t->n_groups = a->n_groups;
    t->group_of_run = a->group_of_run;
    for (int j = 0; j < a->n_points; j++)
        if (packing[a->points[j].run] != c)
            t->points[t->n_points++] = a->points[j];
    st = idm__force_fits(set, t);
    t->group_of_run = NULL;
    if (st != IDM_OK)
        goto done;
    for (int i = 0; i < N; i++)
        left_out[i] = packing[i] == c;
    idm__t99_plateau(a, N, left_out, scratch, &t->t99_plateau);
    idm__plateau_start(a, N, a->t_99_over_tau_z, left_out, scratch, &t->t99_start);
done:
    free(left_out);
    free(sub.runs);
    free(scratch);
    return st;
}

static void idm__estimates_free(idm_analysis *t)
{
    free(t->delta_over_d);
    free(t->H_over_d);
    free(t->compensated);
    free(t->v_i_over_V);
    free(t->t_s_over_tau_z);
    free(t->groups);
    free(t->points);
    free(t->fits);
    memset(t, 0, sizeof *t);
}

/* se_J^2 = (B - 1)/B sum_b (theta_b - mean theta_b)^2 over the B packings
 * whose removal changes the estimate (its value, its n or whether it is
 * determined): a packing none of whose runs enters it is not a sample of it. */
static idm_status idm__jackknife(const idm_run_set *set, idm_analysis *a)
{
    const int N = set->n;
    int *packing = malloc((size_t)(N ? N : 1) * sizeof *packing);
    if (!packing)
        return idm_fail(IDM_ERR_MEMORY, "analyze: no memory for the jackknife");
    int B = 0;
    for (int i = 0; i < N; i++) {
        packing[i] = -1;
        for (int j = 0; j < i && packing[i] < 0; j++)
            if (idm__same_packing(&set->runs[i], &set->runs[j]))
                packing[i] = packing[j];
        if (packing[i] < 0)
            packing[i] = B++;
    }
    int K = 0;
    while (idm__jackknifed(a, K))
        K++;
    double *theta = malloc((size_t)(B ? B : 1) * (size_t)K * sizeof *theta);
    signed char *state = malloc((size_t)(B ? B : 1) * (size_t)K); /* 0 unchanged, 1 changed, -1 undetermined */
    idm_status st = IDM_OK;
    if (!theta || !state) {
        st = idm_fail(IDM_ERR_MEMORY, "analyze: no memory for the jackknife");
        goto done;
    }
    for (int c = 0; c < B && st == IDM_OK; c++) {
        idm_analysis t;
        st = idm__estimates_without(set, a, packing, c, &t);
        for (int k = 0; k < K && st == IDM_OK; k++) {
            const idm_estimate *full = idm__jackknifed(a, k), *part = idm__jackknifed(&t, k);
            theta[c * K + k] = part->value;
            state[c * K + k] = !part->ok ? -1
                               : (part->n != full->n || memcmp(&part->value, &full->value, sizeof(double)) != 0) ? 1
                                                                                                                   : 0;
        }
        idm__estimates_free(&t);
    }
    for (int k = 0; k < K && st == IDM_OK; k++) {
        idm_estimate *e = idm__jackknifed(a, k);
        if (!e->ok)
            continue;
        int used = 0, lost = 0;
        double mean = 0;
        for (int c = 0; c < B; c++) {
            used += state[c * K + k] != 0;
            lost += state[c * K + k] < 0;
            if (state[c * K + k] > 0)
                mean += theta[c * K + k];
        }
        e->jackknife_beds = used;
        if (lost > 0) {
            snprintf(e->jackknife_reason, sizeof e->jackknife_reason,
                     "leaving out %d of the %d beds it uses leaves it undetermined", lost, used);
            continue;
        }
        if (used < 3) {
            snprintf(e->jackknife_reason, sizeof e->jackknife_reason, "needs >= 3 beds; its runs are on %d", used);
            continue;
        }
        mean /= used;
        double ss = 0;
        for (int c = 0; c < B; c++)
            if (state[c * K + k] > 0)
                ss += (theta[c * K + k] - mean) * (theta[c * K + k] - mean);
        e->se_jackknife = sqrt((used - 1.0) / used * ss);
        e->jackknife_reason[0] = '\0';
    }
done:
    free(packing);
    free(theta);
    free(state);
    return st;
}

/* ---- eq. (4.2) against every run ---- */

static void idm__summarise(const double *err, int N, double tol, double *median, double *median_abs, double *max_abs,
                           double *within, int *n_out, double *scratch)
{
    int n = 0;
    for (int i = 0; i < N; i++)
        if (isfinite(err[i]))
            scratch[n++] = err[i];
    *n_out = n;
    qsort(scratch, (size_t)n, sizeof *scratch, idm__cmp_double);
    *median = idm__median_sorted(scratch, n);
    int inside = 0;
    double mx = n ? 0 : NAN;
    for (int i = 0; i < n; i++) {
        scratch[i] = fabs(scratch[i]);
        if (scratch[i] > mx)
            mx = scratch[i];
        if (scratch[i] <= tol)
            inside++;
    }
    qsort(scratch, (size_t)n, sizeof *scratch, idm__cmp_double);
    *median_abs = idm__median_sorted(scratch, n);
    *max_abs = mx;
    *within = n ? (double)inside / n : NAN;
}

static idm_status idm__model_check(const idm_run_set *set, const idm_analysis *a, double a_z, double a_v,
                                   idm_model_check *c)
{
    const idm_analysis_options *o = &a->options;
    const int N = set->n;
    size_t sz = (size_t)(N ? N : 1) * sizeof(double);
    c->a_z = a_z;
    c->a_v = a_v;
    c->t_s = malloc(sz);
    c->delta = malloc(sz);
    c->t_s_err = malloc(sz);
    c->delta_err = malloc(sz);
    c->t_99 = malloc(sz);
    c->t_99_err = malloc(sz);
    double *scratch = malloc(sz);
    if (!c->t_s || !c->delta || !c->t_s_err || !c->delta_err || !c->t_99 || !c->t_99_err || !scratch) {
        free(scratch);
        return idm_fail(IDM_ERR_MEMORY, "analyze: no memory for the model check");
    }
    for (int i = 0; i < N; i++) {
        const idm_run *r = &set->runs[i];
        idm_model m = {.d = r->d, .rho_ratio = r->rho_ratio, .gravity = r->gravity, .a_z = a_z, .a_v = a_v};
        idm_model_result res;
        c->t_s[i] = c->delta[i] = c->t_s_err[i] = c->delta_err[i] = c->t_99[i] = c->t_99_err[i] = NAN;
        if (idm_model_solve(&m, r->v_i, &res) != IDM_OK)
            continue;
        double t99;
        if (idm_model_time_to_depth(&m, r->v_i, IDM_ANALYSIS_SETTLE_FRACTION * res.delta, &t99) == IDM_OK) {
            c->t_99[i] = t99;
            const double run_t99 = a->t_99_over_tau_z[i] * idm__tau_z(r);
            if (run_t99 > 0)
                c->t_99_err[i] = (t99 - run_t99) / run_t99;
        }
        c->t_s[i] = res.t_s;
        c->delta[i] = res.delta;
        if (r->t_s > 0)
            c->t_s_err[i] = (res.t_s - r->t_s) / r->t_s;
        if (r->delta > 0)
            c->delta_err[i] = (res.delta - r->delta) / r->delta;
    }
    int n1, n2;
    idm__summarise(c->t_s_err, N, o->ts_tolerance, &c->t_s_median, &c->t_s_median_abs, &c->t_s_max_abs,
                   &c->t_s_within, &n1, scratch);
    idm__summarise(c->delta_err, N, o->delta_tolerance, &c->delta_median, &c->delta_median_abs, &c->delta_max_abs,
                   &c->delta_within, &n2, scratch);
    idm__summarise(c->t_99_err, N, o->ts_tolerance, &c->t_99_median, &c->t_99_median_abs, &c->t_99_max_abs,
                   &c->t_99_within, &c->n_t99, scratch);
    free(scratch);
    c->n = n1 > n2 ? n1 : n2;
    c->ok = c->n > 0;
    if (!c->ok)
        snprintf(c->reason, sizeof c->reason, "no run with t_s > 0 or delta > 0 to compare");
    return IDM_OK;
}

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
    out->group_of_run = calloc(nd, sizeof(int));
    out->series_ok = calloc(nd, sizeof(bool));
    out->series_problem = calloc(nd, sizeof(char *));
    double *scratch = malloc(nd * 3 * sizeof(double));
    idm_status st = IDM_OK;
    if (!out->delta_over_d || !out->H_over_d || !out->compensated || !out->v_i_over_V || !out->t_s_over_tau_z || !out->t_99_over_tau_z ||
        !out->group_of_run || !out->series_ok || !out->series_problem || !scratch) {
        st = idm_fail(IDM_ERR_MEMORY, "analyze: no memory for %d runs", N);
        goto fail;
    }
    for (int i = 0; i < N; i++)
        out->t_99_over_tau_z[i] = NAN; /* filled with the series */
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
