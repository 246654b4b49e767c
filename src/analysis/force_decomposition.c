/* The force decomposition of figs. 4-6 (analysis_parts.h, docs/analysis.md):
 * window means of f_y/m and v^2 at chosen depths (force_points.c), a line
 * per (group, depth), then a_z and a_v. */
#include "analysis/analysis_parts.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis_internal.h"
#include "analysis/force_points.h"
#include "core/fail.h"
#include "impactdem/fit.h"
#include "impactdem/impact.h"
#include "impactdem/model.h"
#include "util/median.h"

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

/* Run i's settling time from its z(t), and its first stop where
 * summary.json has none (runs older than the key) */
static void idm__stop_times(idm_analysis *a, int i, const idm_run *r, const idm_series *s)
{
    a->t_99_over_tau_z[i] = idm__settle_time(s, r->delta) / idm__tau_z(r);
    double t_first = NAN, z_first;
    if (isnan(a->t_first_over_tau_z[i]) && idm_series_first_stop(s->t, s->z, s->v, s->n, &t_first, &z_first) >= 0)
        a->t_first_over_tau_z[i] = t_first / idm__tau_z(r);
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
        idm__stop_times(a, i, r, &c.trajectory);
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
    /* the kept trajectory holds the rows around both crossings (force_points.c) */
    idm__stop_times(a, i, r, &c.trajectory);
    idm__cached_points_free(&c);
    *used = all && st == IDM_OK;
    return st;
}

idm_status idm__force_points(const idm_run_set *set, idm_analysis *a)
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
        idm__stop_times(a, i, r, &s);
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

idm_status idm__force_fits(const idm_run_set *set, idm_analysis *a)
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
