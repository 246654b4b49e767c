/* The scalings of a sweep (analysis_parts.h, docs/analysis.md): eq. (2.1)
 * (alpha of fig. 2, beta of fig. 3, the joint fit, the size term kappa),
 * the stopping-time master curve of fig. 7 and its plateau, the settling
 * time, the rise at the end, and the scatter of repeated impacts. */
#include "analysis/analysis_parts.h"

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

/* Where the plateau of t[i] (t_s/tau_z or t_99/tau_z) against v_i/V starts,
 * over the runs with both > 0 and finite, leaving out those with skip[i]
 * (NULL: none); scratch holds 2 N doubles. */
void idm__plateau_start(const idm_analysis *a, int N, const double *t, const bool *skip, double *scratch,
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

void idm__scaling(const idm_run_set *set, idm_analysis *a, double *xa, double *xb, double *xc)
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

idm_status idm__size_fit(const idm_run_set *set, idm_analysis *a)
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

idm_status idm__rise(const idm_run_set *set, idm_analysis *a)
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

double idm__tau_z(const idm_run *r)
{
    return sqrt(r->rho_ratio * r->d / r->gravity);
}

/* Mean of a stopping time over tau_z (t_99, the first stop) over the runs
 * above the plateau onset that have one (`what` names it in the reason),
 * leaving out those with skip[i] (NULL: none); scratch holds N doubles. */
void idm__stop_plateau(const idm_analysis *a, int N, const double *t_over_tau_z, const char *what, const bool *skip,
                       double *scratch, idm_estimate *out)
{
    int m = 0;
    for (int i = 0; i < N; i++)
        if (!(skip && skip[i]) && a->v_i_over_V[i] > a->options.plateau_onset && isfinite(t_over_tau_z[i]))
            scratch[m++] = t_over_tau_z[i];
    if (m < 2) {
        idm__est_none(out, m, "needs >= 2 runs with v_i/V > %g and %s; found %d", a->options.plateau_onset, what, m);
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

idm_status idm__settling(const idm_run_set *set, idm_analysis *a)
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
    idm__stop_plateau(a, N, a->t_99_over_tau_z, "a t_99", NULL, lag + N, &a->t99_plateau);
    idm__stop_plateau(a, N, a->t_first_over_tau_z, "a first stop", NULL, lag + N, &a->first_stop_plateau);
    idm__plateau_start(a, N, a->t_99_over_tau_z, NULL, lag, &a->t99_start); /* the lags are done with */
    free(lag);
    return IDM_OK;
}

/* Eq. (4.2)'s own lag t_s - t_99 with the paper's a_z, a_v over the same
 * runs (its last percent of depth takes time too: the runs' lag beyond it
 * is the creep). After the paper's model check. */
idm_status idm__model_lag(const idm_run_set *set, idm_analysis *a)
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
void idm__scatter(const idm_run_set *set, idm_analysis *a)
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
