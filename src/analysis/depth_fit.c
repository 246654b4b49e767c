/* Eq. (4.2) against the runs (analysis_parts.h, docs/analysis.md): a_z and
 * a_v fitted to the depths (gsl_multifit_nlinear), and the model checked
 * against every run's delta, t_s and t_99. */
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
idm_status idm__depth_fit(const idm_run_set *set, idm_analysis *a, double a_z0, double a_v0)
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

idm_status idm__model_check(const idm_run_set *set, const idm_analysis *a, double a_z, double a_v,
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
