/* Figs. 4-7 by the paper's own protocols (include/impactdem/paper_protocol.h;
 * definitions in docs/analysis.md, "The paper's protocols").
 *
 * Every run is reduced once to what the figures use: its window means at the
 * four fixed depths (from series.csv, or from force_points.json when the
 * series is gone), t_s, the first stop and z(0). Every coefficient is then a
 * function of those per-run records and of a multiplicity per run, so the
 * bootstrap is that same function at resampled multiplicities: a run drawn
 * twice brings all of its points twice. The rejected alternative, resampling
 * points, would treat the points a run gives at several depths (and a line's
 * points shared by two figures) as independent, which is what made the
 * analysis's n count (group, depth) pairs instead of runs.
 */
#include "impactdem/paper_protocol.h"

#include <cJSON.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_sort_double.h>
#include <gsl/gsl_statistics_double.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis_internal.h"
#include "analysis/force_points.h"
#include "core/fail.h"
#include "impactdem/fit.h"
#include "impactdem/impact.h"
#include "impactdem/model.h"

const double idm_protocol_depth[IDM_PROTOCOL_DEPTHS] = {0.02, 0.03, 0.04, 0.05};

/* depth indices of the figures */
enum { Z20 = 0, Z30 = 1, Z40 = 2, Z50 = 3 };

/* planned v_i/V within this relative distance of a bound count as on it: a
 * plan's vi_over_V is realised to 4 significant digits (docs/sweeps.md) */
#define PLANNED_TOLERANCE 0.01

void idm_protocol_options_default(idm_protocol_options *o)
{
    o->window = 0.1;
    o->min_runs = 3;
    o->plateau_onset = 2.0;
    o->bootstrap = 1000;
    o->seed = 1;
}

static const struct {
    const char *name, *figure;
    double paper;
} VALUES[IDM_PROTOCOL_VALUES] = {
    [IDM_PROTOCOL_D1_FIG5A] = {"d1_fig5a", "fig. 4, 5a", 0.0364},
    [IDM_PROTOCOL_D1_OVER_D_FIG5A] = {"d1_over_d_fig5a", "fig. 4, 5a", 1.82},
    [IDM_PROTOCOL_C_FIG5B] = {"c_fig5b", "fig. 5b", 1.3},
    [IDM_PROTOCOL_C_FIG5C] = {"c_fig5c", "fig. 5c", 1.2},
    [IDM_PROTOCOL_AV_FIG5A] = {"a_v_fig5a", "fig. 5a", 0.8},
    [IDM_PROTOCOL_AV_FIG5B] = {"a_v_fig5b", "fig. 5b", 0.8},
    [IDM_PROTOCOL_AV_FIG5C] = {"a_v_fig5c", "fig. 5c", 0.8},
    [IDM_PROTOCOL_AZ_FIG6A] = {"a_z_fig6a", "fig. 6a", 1.0},
    [IDM_PROTOCOL_FZ0_FIG6A] = {"fz0_fig6a", "fig. 6a", NAN},
    [IDM_PROTOCOL_AZ_FIG6A_ORIGIN] = {"a_z_fig6a_origin", "fig. 6a", 1.0},
    [IDM_PROTOCOL_AZ_FIG6B] = {"a_z_fig6b", "fig. 6b", 1.0},
    [IDM_PROTOCOL_AZ_FIG6C] = {"a_z_fig6c", "fig. 6c", 1.0},
    [IDM_PROTOCOL_PLATEAU] = {"ts_plateau", "fig. 7", 1.7},
    [IDM_PROTOCOL_PLATEAU_KAPPA] = {"ts_plateau_kappa", "fig. 7", NAN},
    [IDM_PROTOCOL_PLATEAU_BETA] = {"ts_plateau_beta", "fig. 7", NAN},
    [IDM_PROTOCOL_FIRST_STOP_PLATEAU] = {"first_stop_plateau", "fig. 7", NAN},
    [IDM_PROTOCOL_FIRST_STOP_ONSET] = {"first_stop_plateau_start", "fig. 7", 2.0},
    [IDM_PROTOCOL_KAPPA] = {"kappa", "fig. 2b", NAN},
    [IDM_PROTOCOL_KAPPA_CONTACT] = {"kappa_below_contact", "fig. 2b", NAN},
};

/* One run as the figures see it. */
typedef struct prun {
    double d, R, g, dg, delta, H, h, v_i, t_s, tau_z, planned;
    double t_first, z_contact;
    bool main;                             /* of `set` (false: of `extra`) */
    const char *name;
    bool known[IDM_PROTOCOL_DEPTHS];        /* whether it has a point there is known */
    bool has[IDM_PROTOCOL_DEPTHS];
    double v2[IDM_PROTOCOL_DEPTHS], acc[IDM_PROTOCOL_DEPTHS];
    int group;
} prun;

typedef struct pgroup {
    double d, R;
} pgroup;

typedef struct ctx {
    const idm_protocol_options *o;
    prun *r;
    int n;
    pgroup *g;
    int ng;
    /* scratch: rows of the fits */
    double *x, *y, *x2;
    int cap;
} ctx;

static bool is_d20(const ctx *c, const pgroup *g, double dg)
{
    (void)c;
    return idm__same_value(g->d, 20.0 * dg);
}

/* ---------------------------------------------------------------- reduction */

static idm_status reduce_run(const idm_run *run, const idm_protocol_options *o, bool main, prun *p)
{
    memset(p, 0, sizeof *p);
    p->d = run->d;
    p->R = run->rho_ratio;
    p->g = run->gravity;
    p->dg = run->grain_diameter;
    p->delta = run->delta;
    p->H = run->H;
    p->h = run->h;
    p->v_i = run->v_i;
    p->t_s = run->t_s;
    p->tau_z = sqrt(run->rho_ratio * run->d / run->gravity);
    p->planned = run->v_i_requested / sqrt(run->rho_ratio * run->gravity * run->d);
    p->t_first = run->t_first_stop;
    p->z_contact = run->z_contact;
    p->main = main;
    p->name = run->name;
    idm_series s;
    idm_status st = idm_series_load(run, &s);
    if (st == IDM_ERR_MEMORY)
        return st;
    if (st == IDM_OK) {
        double tried[IDM_PROTOCOL_DEPTHS];
        idm_force_point pts[IDM_PROTOCOL_DEPTHS];
        int np = 0;
        for (int k = 0; k < IDM_PROTOCOL_DEPTHS; k++) {
            idm_force_point q;
            tried[k] = idm_protocol_depth[k];
            p->known[k] = true;
            if (idm__window_point(&s, run, idm_protocol_depth[k], o->window, &q)) {
                p->has[k] = true;
                p->v2[k] = q.v2;
                p->acc[k] = q.reduced_accel;
                pts[np++] = q;
            }
        }
        if (isnan(p->t_first)) {
            double zs;
            idm_series_first_stop(s.t, s.z, s.v, s.n, &p->t_first, &zs);
        }
        if (isnan(p->z_contact) && s.n > 0 && s.t[0] == 0.0)
            p->z_contact = s.z[0];
        /* kept beside the run with the analysis's (the record adds depths) */
        st = idm__points_save(run, o->window, tried, IDM_PROTOCOL_DEPTHS, pts, np, &s);
        idm_series_free(&s);
        return st == IDM_ERR_MEMORY ? st : IDM_OK;
    }
    idm__cached_points c;
    st = idm__points_load(run, o->window, &c);
    if (st == IDM_ERR_MEMORY)
        return st;
    if (st != IDM_OK) {
        for (int k = 0; k < IDM_PROTOCOL_DEPTHS; k++)
            p->known[k] = run->delta < idm_protocol_depth[k]; /* it cannot have reached it */
        return IDM_OK;
    }
    for (int k = 0; k < IDM_PROTOCOL_DEPTHS; k++) {
        const double z = idm_protocol_depth[k];
        bool tried = run->delta < z;
        for (int q = 0; q < c.n_depths; q++)
            tried |= idm__same_value(c.depths[q], z);
        p->known[k] = tried;
        for (int q = 0; tried && q < c.n_points; q++)
            if (idm__same_value(c.points[q].depth, z) && run->delta >= z) {
                p->has[k] = true;
                p->v2[k] = c.points[q].v2;
                p->acc[k] = c.points[q].reduced_accel;
            }
    }
    /* the kept trajectory is thinned to ~400 rows, its first row the contact */
    const idm_series *tr = &c.trajectory;
    if (isnan(p->t_first) && tr->n > 1) {
        double zs;
        idm_series_first_stop(tr->t, tr->z, tr->v, tr->n, &p->t_first, &zs);
    }
    if (isnan(p->z_contact) && tr->n > 0 && tr->t[0] == 0.0)
        p->z_contact = tr->z[0];
    idm__cached_points_free(&c);
    return IDM_OK;
}

static bool same_impact(const prun *a, const prun *b)
{
    return idm__same_value(a->d, b->d) && idm__same_value(a->R, b->R) &&
           idm__same_value(a->planned, b->planned);
}

/* An extra run adds a point only where no run of the set of the same impact
 * knows the depth: the set's runs are the results, the extras fill in. */
static void drop_known_depths(ctx *c)
{
    for (int e = 0; e < c->n; e++) {
        if (c->r[e].main)
            continue;
        for (int k = 0; k < IDM_PROTOCOL_DEPTHS; k++)
            for (int m = 0; m < c->n && c->r[e].has[k]; m++)
                if (c->r[m].main && c->r[m].known[k] && same_impact(&c->r[m], &c->r[e]))
                    c->r[e].has[k] = false;
    }
}

static void make_groups(ctx *c)
{
    for (int i = 0; i < c->n; i++) {
        int g = -1;
        for (int k = 0; k < c->ng && g < 0; k++)
            if (idm__same_value(c->g[k].d, c->r[i].d) && idm__same_value(c->g[k].R, c->r[i].R))
                g = k;
        if (g < 0) {
            g = c->ng++;
            c->g[g].d = c->r[i].d;
            c->g[g].R = c->r[i].R;
        }
        c->r[i].group = g;
    }
}

/* ---------------------------------------------------------------- evaluation */

typedef struct line_result {
    bool ok;
    int runs;
    double fz, fz_se, d1, d1_se;
} line_result;

/* Fig. 4: the line over the runs of group g reaching depth k, each row
 * repeated by its run's multiplicity. */
static line_result group_line(ctx *c, const int *mult, int g, int k)
{
    line_result L = {false, 0, NAN, NAN, NAN, NAN};
    int rows = 0;
    for (int i = 0; i < c->n; i++) {
        if (c->r[i].group != g || !c->r[i].has[k] || mult[i] == 0)
            continue;
        L.runs++;
        for (int m = 0; m < mult[i]; m++) {
            c->x[rows] = c->r[i].v2[k];
            c->y[rows] = c->r[i].acc[k];
            rows++;
        }
    }
    idm_line_fit lf;
    if (L.runs < c->o->min_runs || idm_fit_line(c->x, c->y, rows, &lf) != IDM_OK)
        return L;
    L.ok = true;
    L.fz = lf.intercept;
    L.fz_se = lf.intercept_se;
    if (lf.slope > 0) {
        L.d1 = 1.0 / lf.slope;
        L.d1_se = lf.slope_se / (lf.slope * lf.slope);
    }
    return L;
}

static void set_value(idm_protocol_value *v, double value, double se, int n, int runs)
{
    v->ok = isfinite(value);
    v->value = value;
    v->se_fit = se;
    v->n = n;
    v->runs = runs;
    if (!v->ok && !v->reason[0])
        snprintf(v->reason, sizeof v->reason, "not determined");
}

static void no_value(idm_protocol_value *v, int n, const char *why)
{
    v->ok = false;
    v->value = v->se_fit = NAN;
    v->n = n;
    snprintf(v->reason, sizeof v->reason, "%s", why);
}

/* A line through the origin over up to `n` (x, y) pairs; value = slope. */
static bool origin_fit(const double *x, const double *y, int n, double *slope, double *se)
{
    idm_line_fit lf;
    if (n < 2 || idm_fit_proportional(x, y, n, &lf) != IDM_OK)
        return false;
    *slope = lf.slope;
    *se = lf.slope_se;
    return true;
}

/* Every coefficient at multiplicities `mult`. With `full`, also the lines
 * and plateaus of the figures (p->lines, p->plateaus). */
static idm_status evaluate(ctx *c, const int *mult, idm_protocol_value *v, idm_paper_protocol *p, bool full)
{
    for (int q = 0; q < IDM_PROTOCOL_VALUES; q++) {
        memset(&v[q], 0, sizeof v[q]);
        v[q].value = v[q].se_fit = NAN;
    }
    if (c->n == 0) {
        for (int q = 0; q < IDM_PROTOCOL_VALUES; q++)
            no_value(&v[q], 0, "no runs");
        return IDM_OK;
    }
    const double dg = c->r[0].dg;
    /* the lines of every group at every depth */
    line_result *L = calloc((size_t)(c->ng * IDM_PROTOCOL_DEPTHS + 1), sizeof *L);
    if (!L)
        return idm_fail(IDM_ERR_MEMORY, "paper protocol: no memory");
    int runs_of[3] = {0, 0, 0}; /* distinct runs behind 5a, 5b, 5c */
    for (int g = 0; g < c->ng; g++)
        for (int k = 0; k < IDM_PROTOCOL_DEPTHS; k++)
            L[g * IDM_PROTOCOL_DEPTHS + k] = group_line(c, mult, g, k);
    if (full) {
        for (int g = 0; g < c->ng; g++)
            for (int k = 0; k < IDM_PROTOCOL_DEPTHS; k++) {
                const bool fig4 = is_d20(c, &c->g[g], dg) && idm__same_value(c->g[g].R, 1.0);
                const bool fig5b = idm__same_value(c->g[g].R, 1.0) && k == Z20;
                const bool fig5c = is_d20(c, &c->g[g], dg) && k == Z30;
                const line_result *l = &L[g * IDM_PROTOCOL_DEPTHS + k];
                if (!(fig4 || fig5b || fig5c) || l->runs == 0)
                    continue;
                p->lines[p->n_lines++] = (idm_protocol_line){c->g[g].d, c->g[g].R, idm_protocol_depth[k], l->runs,
                                                             l->ok, l->fz, l->fz_se, l->d1, l->d1_se};
                for (int i = 0; i < c->n; i++)
                    if (c->r[i].group == g && c->r[i].has[k]) {
                        /* a copy: the extra runs' set is freed before the figures are drawn */
                        char *name = idm__strdup(c->r[i].name);
                        if (!name) {
                            free(L);
                            return idm_fail(IDM_ERR_MEMORY, "paper protocol: no memory");
                        }
                        p->points[p->n_points++] = (idm_protocol_point){
                            c->g[g].d, c->g[g].R, idm_protocol_depth[k], c->r[i].v2[k], c->r[i].acc[k], name};
                    }
            }
    }
    int g20 = -1;
    for (int g = 0; g < c->ng; g++)
        if (is_d20(c, &c->g[g], dg) && idm__same_value(c->g[g].R, 1.0))
            g20 = g;
    /* figs. 4, 5a: d_1 at 30, 40, 50 mm of the d = 20 d_g, rho_g group */
    {
        double d1[3];
        int m = 0;
        double single_se = NAN;
        for (int k = Z30; g20 >= 0 && k <= Z50; k++) {
            const line_result *l = &L[g20 * IDM_PROTOCOL_DEPTHS + k];
            if (l->ok && isfinite(l->d1)) {
                d1[m++] = l->d1;
                single_se = l->d1_se;
                runs_of[0] = l->runs > runs_of[0] ? l->runs : runs_of[0];
            }
        }
        if (m == 0) {
            no_value(&v[IDM_PROTOCOL_D1_FIG5A], 0, "no line with d_1 > 0 at 30-50 mm for d = 20 d_g, rho_g");
        } else {
            const double mean = gsl_stats_mean(d1, 1, (size_t)m);
            const double se = m > 1 ? gsl_stats_sd(d1, 1, (size_t)m) / sqrt(m) : single_se;
            set_value(&v[IDM_PROTOCOL_D1_FIG5A], mean, se, m, runs_of[0]);
            const double d = c->g[g20].d;
            set_value(&v[IDM_PROTOCOL_D1_OVER_D_FIG5A], mean / d, se / d, m, runs_of[0]);
            set_value(&v[IDM_PROTOCOL_AV_FIG5A], c->g[g20].R * d / mean, c->g[g20].R * d * se / (mean * mean), m,
                      runs_of[0]);
        }
        if (m == 0) {
            no_value(&v[IDM_PROTOCOL_D1_OVER_D_FIG5A], 0, v[IDM_PROTOCOL_D1_FIG5A].reason);
            no_value(&v[IDM_PROTOCOL_AV_FIG5A], 0, v[IDM_PROTOCOL_D1_FIG5A].reason);
        }
    }
    /* figs. 5b, 6b: the rho_g groups at 20 mm */
    {
        double *xd = c->x2, *yd = c->x2 + c->ng, *xz = c->x2 + 2 * c->ng, *yz = c->x2 + 3 * c->ng;
        int md = 0, mz = 0;
        for (int g = 0; g < c->ng; g++) {
            const line_result *l = &L[g * IDM_PROTOCOL_DEPTHS + Z20];
            if (!idm__same_value(c->g[g].R, 1.0) || !l->ok)
                continue;
            runs_of[1] += l->runs;
            if (isfinite(l->d1)) {
                xd[md] = c->g[g].d;
                yd[md++] = l->d1;
            }
            xz[mz] = 1.0 / c->g[g].d;
            yz[mz++] = l->fz;
        }
        double s, se;
        if (origin_fit(xd, yd, md, &s, &se)) {
            set_value(&v[IDM_PROTOCOL_C_FIG5B], s, se, md, runs_of[1]);
            set_value(&v[IDM_PROTOCOL_AV_FIG5B], 1.0 / s, se / (s * s), md, runs_of[1]);
        } else {
            no_value(&v[IDM_PROTOCOL_C_FIG5B], md, "needs >= 2 rho_g groups with d_1 > 0 at z = 20 mm");
            no_value(&v[IDM_PROTOCOL_AV_FIG5B], md, "needs >= 2 rho_g groups with d_1 > 0 at z = 20 mm");
        }
        /* F_z/m = a_z g z/(R d) at R = 1: the slope against 1/d is a_z g z */
        const double g0 = c->n > 0 ? c->r[0].g : NAN;
        if (origin_fit(xz, yz, mz, &s, &se))
            set_value(&v[IDM_PROTOCOL_AZ_FIG6B], s / (g0 * idm_protocol_depth[Z20]),
                      se / (g0 * idm_protocol_depth[Z20]), mz, runs_of[1]);
        else
            no_value(&v[IDM_PROTOCOL_AZ_FIG6B], mz, "needs >= 2 rho_g groups with a line at z = 20 mm");
    }
    /* figs. 5c, 6c: the d = 20 d_g groups at 30 mm */
    {
        double *xr = c->x2, *yr = c->x2 + c->ng, *xi = c->x2 + 2 * c->ng, *yf = c->x2 + 3 * c->ng;
        int mr = 0, mi = 0;
        double d = NAN, g0 = NAN;
        for (int g = 0; g < c->ng; g++) {
            const line_result *l = &L[g * IDM_PROTOCOL_DEPTHS + Z30];
            if (!is_d20(c, &c->g[g], dg) || !l->ok)
                continue;
            d = c->g[g].d;
            runs_of[2] += l->runs;
            for (int i = 0; i < c->n && isnan(g0); i++)
                g0 = c->r[i].group == g ? c->r[i].g : NAN;
            if (isfinite(l->d1)) {
                xr[mr] = c->g[g].R;
                yr[mr++] = l->d1 / d;
            }
            xi[mi] = 1.0 / c->g[g].R;
            yf[mi++] = l->fz / g0;
        }
        double s, se;
        if (origin_fit(xr, yr, mr, &s, &se)) {
            set_value(&v[IDM_PROTOCOL_C_FIG5C], s, se, mr, runs_of[2]);
            set_value(&v[IDM_PROTOCOL_AV_FIG5C], 1.0 / s, se / (s * s), mr, runs_of[2]);
        } else {
            no_value(&v[IDM_PROTOCOL_C_FIG5C], mr, "needs >= 2 d = 20 d_g groups with d_1 > 0 at z = 30 mm");
            no_value(&v[IDM_PROTOCOL_AV_FIG5C], mr, "needs >= 2 d = 20 d_g groups with d_1 > 0 at z = 30 mm");
        }
        /* F_z/(m g) = a_z z/(d R): the slope against 1/R is a_z z/d */
        if (origin_fit(xi, yf, mi, &s, &se))
            set_value(&v[IDM_PROTOCOL_AZ_FIG6C], s * d / idm_protocol_depth[Z30], se * d / idm_protocol_depth[Z30],
                      mi, runs_of[2]);
        else
            no_value(&v[IDM_PROTOCOL_AZ_FIG6C], mi, "needs >= 2 d = 20 d_g groups with a line at z = 30 mm");
    }
    /* fig. 6a: F_z/m against z for the d = 20 d_g, rho_g group */
    {
        double xz[IDM_PROTOCOL_DEPTHS], yz[IDM_PROTOCOL_DEPTHS];
        int m = 0, runs = 0;
        for (int k = 0; g20 >= 0 && k < IDM_PROTOCOL_DEPTHS; k++) {
            const line_result *l = &L[g20 * IDM_PROTOCOL_DEPTHS + k];
            if (!l->ok)
                continue;
            xz[m] = idm_protocol_depth[k];
            yz[m++] = l->fz;
            runs = l->runs > runs ? l->runs : runs;
        }
        /* F_z/m = a_z g z/(R d): a_z = slope R d / g */
        const double scale = g20 >= 0 ? c->g[g20].R * c->g[g20].d / c->r[0].g : NAN;
        idm_line_fit lf;
        if (m >= 3 && idm_fit_line(xz, yz, m, &lf) == IDM_OK) {
            set_value(&v[IDM_PROTOCOL_AZ_FIG6A], lf.slope * scale, lf.slope_se * scale, m, runs);
            set_value(&v[IDM_PROTOCOL_FZ0_FIG6A], lf.intercept, lf.intercept_se, m, runs);
        } else {
            no_value(&v[IDM_PROTOCOL_AZ_FIG6A], m, "needs lines at >= 3 fixed depths for d = 20 d_g, rho_g");
            no_value(&v[IDM_PROTOCOL_FZ0_FIG6A], m, "needs lines at >= 3 fixed depths for d = 20 d_g, rho_g");
        }
        double s, se;
        if (origin_fit(xz, yz, m, &s, &se))
            set_value(&v[IDM_PROTOCOL_AZ_FIG6A_ORIGIN], s * scale, se * scale, m, runs);
        else
            no_value(&v[IDM_PROTOCOL_AZ_FIG6A_ORIGIN], m, "needs lines at >= 2 fixed depths for d = 20 d_g, rho_g");
    }
    free(L);
    /* fig. 7: the plateau over the runs planned above the onset */
    {
        const double lo = c->o->plateau_onset * (1 + PLANNED_TOLERANCE);
        int m = 0, mf = 0, runs = 0, runs_f = 0;
        double *y = c->x, *yf = c->x2;
        double *X = malloc((size_t)(3 * c->cap + 1) * sizeof *X), *ly = malloc((size_t)(c->cap + 1) * sizeof *ly);
        if (!X || !ly) {
            free(X);
            free(ly);
            return idm_fail(IDM_ERR_MEMORY, "paper protocol: no memory");
        }
        int mt = 0;
        for (int i = 0; i < c->n; i++) {
            const prun *r = &c->r[i];
            if (!r->main || mult[i] == 0 || !(r->planned > lo) || !(r->t_s > 0))
                continue;
            runs++;
            const bool first = r->t_first > 0;
            runs_f += first;
            for (int k = 0; k < mult[i]; k++) {
                y[m++] = r->t_s / r->tau_z;
                if (first)
                    yf[mf++] = r->t_first / r->tau_z;
                X[3 * mt] = 1.0;
                X[3 * mt + 1] = log(r->d / r->dg);
                X[3 * mt + 2] = log(r->R);
                ly[mt++] = log(r->t_s / r->tau_z);
            }
        }
        struct {
            int q, m, runs;
            const double *y;
        } means[2] = {{IDM_PROTOCOL_PLATEAU, m, runs, y}, {IDM_PROTOCOL_FIRST_STOP_PLATEAU, mf, runs_f, yf}};
        for (int k = 0; k < 2; k++) {
            if (means[k].runs < 2) {
                no_value(&v[means[k].q], means[k].runs, "needs >= 2 runs planned on the plateau");
                continue;
            }
            const double mean = gsl_stats_mean(means[k].y, 1, (size_t)means[k].m);
            const double sd = gsl_stats_sd(means[k].y, 1, (size_t)means[k].m);
            set_value(&v[means[k].q], mean, sd / sqrt(means[k].runs), means[k].runs, means[k].runs);
        }
        idm_fit f;
        if (runs > 3 && idm_fit_ols(X, ly, mt, 3, &f) == IDM_OK) {
            set_value(&v[IDM_PROTOCOL_PLATEAU_KAPPA], f.coef[1], f.se[1], runs, runs);
            set_value(&v[IDM_PROTOCOL_PLATEAU_BETA], f.coef[2], f.se[2], runs, runs);
        } else {
            no_value(&v[IDM_PROTOCOL_PLATEAU_KAPPA], runs, "needs plateau runs at >= 2 d and >= 2 rho/rho_g");
            no_value(&v[IDM_PROTOCOL_PLATEAU_BETA], runs, "needs plateau runs at >= 2 d and >= 2 rho/rho_g");
        }
        free(X);
        free(ly);
        /* the hinge over every run with a first stop (fit.h): where its plateau starts */
        int mo = 0, runs_o = 0;
        double *xo = c->x, *yo = c->y;
        for (int i = 0; i < c->n; i++) {
            const prun *r = &c->r[i];
            if (!r->main || mult[i] == 0 || !(r->t_first > 0) || !(r->v_i > 0))
                continue;
            runs_o++;
            for (int k = 0; k < mult[i]; k++, mo++) {
                xo[mo] = r->v_i / sqrt(r->R * r->g * r->d);
                yo[mo] = r->t_first / r->tau_z;
            }
        }
        idm_onset_fit of;
        if (idm_fit_plateau_onset(xo, yo, mo, &of) == IDM_OK)
            set_value(&v[IDM_PROTOCOL_FIRST_STOP_ONSET], of.onset, of.onset_se, runs_o, runs_o);
        else
            no_value(&v[IDM_PROTOCOL_FIRST_STOP_ONSET], runs_o, idm_last_error());
        if (full) {
            for (int g = 0; g < c->ng; g++) {
                int k = 0;
                for (int i = 0; i < c->n; i++) {
                    const prun *r = &c->r[i];
                    if (r->main && r->group == g && r->planned > lo && r->t_s > 0)
                        y[k++] = r->t_s / r->tau_z;
                }
                if (k == 0)
                    continue;
                int at = p->n_plateaus++; /* in order of (rho/rho_g, d) */
                while (at > 0 && (p->plateaus[at - 1].rho_ratio > c->g[g].R ||
                                  (p->plateaus[at - 1].rho_ratio == c->g[g].R && p->plateaus[at - 1].d > c->g[g].d))) {
                    p->plateaus[at] = p->plateaus[at - 1];
                    at--;
                }
                p->plateaus[at] = (idm_protocol_group_plateau){
                    c->g[g].d, c->g[g].R, k, gsl_stats_mean(y, 1, (size_t)k),
                    k > 1 ? gsl_stats_sd(y, 1, (size_t)k) / sqrt(k) : NAN};
            }
        }
    }
    /* the size fit on the runs whose z(0) is known, with delta and with delta - z(0) */
    {
        double *X = malloc((size_t)(4 * c->cap + 1) * sizeof *X), *y0 = malloc((size_t)(c->cap + 1) * sizeof *y0);
        double *y1 = malloc((size_t)(c->cap + 1) * sizeof *y1), *X1 = malloc((size_t)(4 * c->cap + 1) * sizeof *X1);
        if (!X || !y0 || !y1 || !X1) {
            free(X);
            free(y0);
            free(y1);
            free(X1);
            return idm_fail(IDM_ERR_MEMORY, "paper protocol: no memory");
        }
        int m = 0, runs = 0;
        for (int i = 0; i < c->n; i++) {
            const prun *r = &c->r[i];
            const double below = r->delta - r->z_contact;
            if (!r->main || mult[i] == 0 || !isfinite(r->z_contact) || !(r->delta > 0) || !(below > 0))
                continue;
            runs++;
            for (int k = 0; k < mult[i]; k++, m++) {
                X[4 * m] = X1[4 * m] = 1.0;
                X[4 * m + 1] = X1[4 * m + 1] = log(r->R);
                X[4 * m + 2] = log(r->H / r->d);
                X1[4 * m + 2] = log((r->h + below) / r->d);
                X[4 * m + 3] = X1[4 * m + 3] = log(r->d / r->dg);
                y0[m] = log(r->delta / r->d);
                y1[m] = log(below / r->d);
            }
        }
        idm_fit f0, f1;
        if (runs >= 6 && idm_fit_ols(X, y0, m, 4, &f0) == IDM_OK && idm_fit_ols(X1, y1, m, 4, &f1) == IDM_OK) {
            set_value(&v[IDM_PROTOCOL_KAPPA], f0.coef[3], f0.se[3], runs, runs);
            set_value(&v[IDM_PROTOCOL_KAPPA_CONTACT], f1.coef[3], f1.se[3], runs, runs);
        } else {
            no_value(&v[IDM_PROTOCOL_KAPPA], runs, "needs >= 6 runs with z(0) over >= 2 d and rho/rho_g");
            no_value(&v[IDM_PROTOCOL_KAPPA_CONTACT], runs, "needs >= 6 runs with z(0) over >= 2 d and rho/rho_g");
        }
        free(X);
        free(X1);
        free(y0);
        free(y1);
    }
    return IDM_OK;
}

/* eq. (4.2) with the paper's coefficients against the first stop and t_s */
static idm_status model_check(ctx *c, idm_paper_protocol *p)
{
    double *ef = c->x, *es = c->y;
    int m = 0;
    for (int i = 0; i < c->n; i++) {
        const prun *r = &c->r[i];
        if (!r->main || !(r->t_first > 0) || !(r->t_s > 0))
            continue;
        const idm_model mo = idm_model_paper(r->d, r->R, r->g);
        idm_model_result res;
        if (idm_model_solve(&mo, r->v_i, &res) != IDM_OK)
            continue;
        ef[m] = (res.t_s - r->t_first) / r->t_first;
        es[m] = (res.t_s - r->t_s) / r->t_s;
        m++;
    }
    p->model_runs = m;
    p->model_first_stop_median = p->model_t_s_median = NAN;
    p->model_first_stop_within = p->model_t_s_within = NAN;
    if (m == 0)
        return IDM_OK;
    int wf = 0, ws = 0;
    for (int k = 0; k < m; k++) {
        wf += fabs(ef[k]) <= 0.2;
        ws += fabs(es[k]) <= 0.2;
    }
    p->model_first_stop_within = (double)wf / m;
    p->model_t_s_within = (double)ws / m;
    gsl_sort(ef, 1, (size_t)m);
    gsl_sort(es, 1, (size_t)m);
    p->model_first_stop_median = gsl_stats_median_from_sorted_data(ef, 1, (size_t)m);
    p->model_t_s_median = gsl_stats_median_from_sorted_data(es, 1, (size_t)m);
    return IDM_OK;
}

/* ---------------------------------------------------------------- driver */

static idm_status add_runs(ctx *c, const idm_run_set *s, bool main)
{
    for (int i = 0; s && i < s->n; i++) {
        if (!main && !(s->runs[i].delta > 0))
            continue;
        idm_status st = reduce_run(&s->runs[i], c->o, main, &c->r[c->n]);
        if (st != IDM_OK)
            return st;
        c->n++;
    }
    return IDM_OK;
}

idm_status idm_paper_protocol_run(const idm_run_set *set, const idm_run_set *extra, const idm_protocol_options *o,
                                  idm_paper_protocol *out)
{
    memset(out, 0, sizeof *out);
    out->options = *o;
    if (!(o->window > 0) || o->min_runs < 2 || o->bootstrap < 0 || !(o->plateau_onset >= 0))
        return idm_fail(IDM_ERR_ARGUMENT, "paper protocol: window %g, runs %d, bootstrap %d, onset %g out of range",
                        o->window, o->min_runs, o->bootstrap, o->plateau_onset);
    const int N = set->n + (extra ? extra->n : 0);
    ctx c = {.o = o};
    c.cap = N + 1;
    c.r = calloc((size_t)c.cap, sizeof *c.r);
    c.g = calloc((size_t)c.cap, sizeof *c.g);
    c.x = malloc((size_t)c.cap * 8 * sizeof *c.x); /* rows up to the runs' total multiplicity (N) each */
    c.y = malloc((size_t)c.cap * 8 * sizeof *c.y);
    c.x2 = malloc((size_t)c.cap * 8 * sizeof *c.x2);
    int *mult = calloc((size_t)c.cap, sizeof *mult);
    double *boot = NULL;
    out->lines = calloc((size_t)c.cap * IDM_PROTOCOL_DEPTHS, sizeof *out->lines);
    out->plateaus = calloc((size_t)c.cap, sizeof *out->plateaus);
    out->points = calloc((size_t)c.cap * IDM_PROTOCOL_DEPTHS, sizeof *out->points);
    idm_status st = IDM_OK;
    gsl_rng *rng = NULL;
    if (!c.r || !c.g || !c.x || !c.y || !c.x2 || !mult || !out->lines || !out->plateaus || !out->points) {
        st = idm_fail(IDM_ERR_MEMORY, "paper protocol: no memory for %d runs", N);
        goto done;
    }
    if ((st = add_runs(&c, set, true)) != IDM_OK || (st = add_runs(&c, extra, false)) != IDM_OK)
        goto done;
    drop_known_depths(&c);
    make_groups(&c);
    out->gravity = c.n > 0 ? c.r[0].g : NAN;
    for (int i = 0; i < c.n; i++) {
        mult[i] = 1;
        out->runs += c.r[i].main;
        out->extra_runs += !c.r[i].main;
        out->runs_with_first_stop += c.r[i].main && c.r[i].t_first > 0;
        out->runs_with_contact += c.r[i].main && isfinite(c.r[i].z_contact);
    }
    if ((st = evaluate(&c, mult, out->value, out, true)) != IDM_OK || (st = model_check(&c, out)) != IDM_OK)
        goto done;
    /* the bootstrap over runs: the set's and the extras' drawn apart, so that
     * a replicate keeps the design's share of each */
    boot = malloc((size_t)(o->bootstrap + 1) * IDM_PROTOCOL_VALUES * sizeof *boot);
    rng = gsl_rng_alloc(gsl_rng_mt19937);
    if (!boot || !rng) {
        st = idm_fail(IDM_ERR_MEMORY, "paper protocol: no memory for the bootstrap");
        goto done;
    }
    gsl_rng_set(rng, (unsigned long)o->seed);
    int counts[IDM_PROTOCOL_VALUES] = {0};
    idm_protocol_value rep[IDM_PROTOCOL_VALUES];
    int *of_part[2] = {NULL, NULL}, in_part[2] = {0, 0};
    of_part[0] = malloc((size_t)c.cap * sizeof(int));
    of_part[1] = malloc((size_t)c.cap * sizeof(int));
    if (!of_part[0] || !of_part[1]) {
        free(of_part[0]);
        free(of_part[1]);
        st = idm_fail(IDM_ERR_MEMORY, "paper protocol: no memory for the bootstrap");
        goto done;
    }
    for (int i = 0; i < c.n; i++) {
        const int part = c.r[i].main ? 0 : 1;
        of_part[part][in_part[part]++] = i;
    }
    for (int b = 0; b < o->bootstrap && st == IDM_OK; b++) {
        memset(mult, 0, (size_t)c.n * sizeof *mult);
        for (int part = 0; part < 2; part++)
            for (int k = 0; k < in_part[part]; k++)
                mult[of_part[part][gsl_rng_uniform_int(rng, (unsigned long)in_part[part])]]++;
        st = evaluate(&c, mult, rep, NULL, false);
        for (int q = 0; st == IDM_OK && q < IDM_PROTOCOL_VALUES; q++)
            if (rep[q].ok)
                boot[(size_t)q * (o->bootstrap + 1) + counts[q]++] = rep[q].value;
    }
    free(of_part[0]);
    free(of_part[1]);
    if (st != IDM_OK)
        goto done;
    for (int q = 0; q < IDM_PROTOCOL_VALUES; q++) {
        idm_protocol_value *v = &out->value[q];
        v->boot_ok = counts[q];
        v->se_boot = counts[q] > 1 ? gsl_stats_sd(boot + (size_t)q * (o->bootstrap + 1), 1, (size_t)counts[q]) : NAN;
        v->paper = VALUES[q].paper;
        v->figure = VALUES[q].figure;
        out->name[q] = VALUES[q].name;
    }
done:
    gsl_rng_free(rng);
    free(boot);
    free(mult);
    free(c.r);
    free(c.g);
    free(c.x);
    free(c.y);
    free(c.x2);
    if (st != IDM_OK)
        idm_paper_protocol_free(out);
    return st;
}

void idm_paper_protocol_free(idm_paper_protocol *p)
{
    free(p->lines);
    free(p->plateaus);
    for (int k = 0; p->points && k < p->n_points; k++)
        free(p->points[k].run);
    free(p->points);
    p->lines = NULL;
    p->plateaus = NULL;
    p->points = NULL;
    p->n_lines = p->n_plateaus = p->n_points = 0;
}

static cJSON *number_or_null(double v)
{
    return isfinite(v) ? cJSON_CreateNumber(v) : cJSON_CreateNull();
}

void *idm_paper_protocol_json(const idm_paper_protocol *p)
{
    cJSON *o = cJSON_CreateObject();
    if (!o)
        return NULL;
    cJSON_AddStringToObject(o, "about", "figs. 4-7 by the paper's protocols (docs/analysis.md); stderr: bootstrap "
                                        "over runs, stderr_fit: of the value's own fit");
    for (int q = 0; q < IDM_PROTOCOL_VALUES; q++) {
        const idm_protocol_value *v = &p->value[q];
        cJSON *e = cJSON_AddObjectToObject(o, p->name[q] ? p->name[q] : VALUES[q].name);
        if (!e)
            continue;
        cJSON_AddItemToObject(e, "value", number_or_null(v->ok ? v->value : NAN));
        cJSON_AddItemToObject(e, "stderr", number_or_null(v->ok ? v->se_boot : NAN));
        cJSON_AddItemToObject(e, "stderr_fit", number_or_null(v->ok ? v->se_fit : NAN));
        cJSON_AddNumberToObject(e, "n", v->n);
        cJSON_AddNumberToObject(e, "runs", v->runs);
        cJSON_AddNumberToObject(e, "bootstrap_replicates", v->boot_ok);
        cJSON_AddItemToObject(e, "paper", number_or_null(VALUES[q].paper));
        cJSON_AddStringToObject(e, "figure", VALUES[q].figure);
        if (!v->ok)
            cJSON_AddStringToObject(e, "reason", v->reason);
    }
    cJSON_AddNumberToObject(o, "bootstrap", p->options.bootstrap);
    cJSON_AddNumberToObject(o, "runs", p->runs);
    cJSON_AddNumberToObject(o, "extra_runs", p->extra_runs);
    cJSON_AddNumberToObject(o, "runs_with_first_stop", p->runs_with_first_stop);
    cJSON_AddNumberToObject(o, "runs_with_contact_depth", p->runs_with_contact);
    cJSON *lines = cJSON_AddArrayToObject(o, "lines");
    for (int k = 0; lines && k < p->n_lines; k++) {
        const idm_protocol_line *l = &p->lines[k];
        cJSON *e = cJSON_CreateObject();
        cJSON_AddNumberToObject(e, "d", l->d);
        cJSON_AddNumberToObject(e, "rho_ratio", l->rho_ratio);
        cJSON_AddNumberToObject(e, "depth", l->depth);
        cJSON_AddNumberToObject(e, "runs", l->runs);
        cJSON_AddBoolToObject(e, "ok", l->ok);
        cJSON_AddItemToObject(e, "fz_over_m", number_or_null(l->fz_over_m));
        cJSON_AddItemToObject(e, "fz_over_m_se", number_or_null(l->fz_over_m_se));
        cJSON_AddItemToObject(e, "d1", number_or_null(l->d1));
        cJSON_AddItemToObject(e, "d1_se", number_or_null(l->d1_se));
        cJSON_AddItemToArray(lines, e);
    }
    cJSON *pl = cJSON_AddArrayToObject(o, "plateau_groups");
    for (int k = 0; pl && k < p->n_plateaus; k++) {
        const idm_protocol_group_plateau *g = &p->plateaus[k];
        cJSON *e = cJSON_CreateObject();
        cJSON_AddNumberToObject(e, "d", g->d);
        cJSON_AddNumberToObject(e, "rho_ratio", g->rho_ratio);
        cJSON_AddNumberToObject(e, "runs", g->runs);
        cJSON_AddItemToObject(e, "t_s_over_tau_z", number_or_null(g->mean));
        cJSON_AddItemToObject(e, "stderr", number_or_null(g->se));
        cJSON_AddItemToArray(pl, e);
    }
    cJSON *mc = cJSON_AddObjectToObject(o, "model_check_first_stop");
    if (mc) {
        cJSON_AddNumberToObject(mc, "runs", p->model_runs);
        cJSON_AddItemToObject(mc, "first_stop_median_error", number_or_null(p->model_first_stop_median));
        cJSON_AddItemToObject(mc, "first_stop_within_20_percent", number_or_null(p->model_first_stop_within));
        cJSON_AddItemToObject(mc, "t_s_median_error", number_or_null(p->model_t_s_median));
        cJSON_AddItemToObject(mc, "t_s_within_20_percent", number_or_null(p->model_t_s_within));
    }
    return o;
}
