/* The analysis as JSON (analyze.h): every estimate with its error, runs and
 * reason, the groups, the force points and fits, the model checks. */
#include "impactdem/analyze.h"

#include <cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "analysis/analysis_internal.h"
#include "analysis/force_points.h"
#include "core/fail.h"
#include "io/io_internal.h"
#include "impactdem/fit.h"
#include "impactdem/paper_protocol.h"
#include "impactdem/model.h"

static void idm__num(cJSON *o, const char *key, double x)
{
    if (isfinite(x))
        cJSON_AddNumberToObject(o, key, x);
    else
        cJSON_AddNullToObject(o, key);
}

static void idm__est_json(cJSON *o, const char *key, const idm_estimate *e)
{
    cJSON *j = cJSON_AddObjectToObject(o, key);
    idm__num(j, "value", e->ok ? e->value : NAN);
    idm__num(j, "stderr", e->ok ? e->se : NAN);
    cJSON_AddNumberToObject(j, "n", e->n);
    if (!e->ok)
        cJSON_AddStringToObject(j, "reason", e->reason);
    idm__num(j, "stderr_jackknife", e->ok ? e->se_jackknife : NAN);
    cJSON_AddNumberToObject(j, "jackknife_beds", e->jackknife_beds);
    if (e->ok && !isfinite(e->se_jackknife))
        cJSON_AddStringToObject(j, "jackknife_reason", e->jackknife_reason);
}

/* The onset of a plateau as JSON: the estimate under key, the rest of the
 * hinge under hinge_key */
static void idm__plateau_start_json(cJSON *o, const char *key, const char *hinge_key, const idm_plateau_start *p)
{
    idm__est_json(o, key, &p->onset);
    cJSON *h = p->onset.ok ? cJSON_AddObjectToObject(o, hinge_key) : NULL;
    if (!h)
        return;
    idm__num(h, "onset_lo", p->lo);
    idm__num(h, "onset_hi", p->hi);
    cJSON_AddBoolToObject(h, "onset_at_scan_edge", p->at_edge);
    idm__num(h, "plateau", p->plateau);
    idm__num(h, "slope_below", p->slope);
}

static void idm__check_json(cJSON *o, const char *key, const idm_run_set *set, const idm_analysis *a,
                            const idm_model_check *c)
{
    cJSON *j = cJSON_AddObjectToObject(o, key);
    idm__num(j, "a_z", c->a_z);
    idm__num(j, "a_v", c->a_v);
    if (!c->ok) {
        cJSON_AddNullToObject(j, "t_s");
        cJSON_AddNullToObject(j, "delta");
        cJSON_AddStringToObject(j, "reason", c->reason);
        return;
    }
    cJSON_AddNumberToObject(j, "n", c->n);
    cJSON *t = cJSON_AddObjectToObject(j, "t_s");
    idm__num(t, "median_rel_error", c->t_s_median);
    idm__num(t, "median_abs_rel_error", c->t_s_median_abs);
    idm__num(t, "max_abs_rel_error", c->t_s_max_abs);
    idm__num(t, "fraction_within", c->t_s_within);
    idm__num(t, "tolerance", a->options.ts_tolerance);
    cJSON *d = cJSON_AddObjectToObject(j, "delta");
    idm__num(d, "median_rel_error", c->delta_median);
    idm__num(d, "median_abs_rel_error", c->delta_median_abs);
    idm__num(d, "max_abs_rel_error", c->delta_max_abs);
    idm__num(d, "fraction_within", c->delta_within);
    idm__num(d, "tolerance", a->options.delta_tolerance);
    cJSON *t99 = cJSON_AddObjectToObject(j, "t_99");
    cJSON_AddNumberToObject(t99, "n", c->n_t99);
    idm__num(t99, "median_rel_error", c->t_99_median);
    idm__num(t99, "median_abs_rel_error", c->t_99_median_abs);
    idm__num(t99, "max_abs_rel_error", c->t_99_max_abs);
    idm__num(t99, "fraction_within", c->t_99_within);
    idm__num(t99, "tolerance", a->options.ts_tolerance);
    cJSON *runs = cJSON_AddArrayToObject(j, "runs");
    for (int i = 0; i < set->n; i++) {
        cJSON *r = cJSON_CreateObject();
        cJSON_AddStringToObject(r, "run", set->runs[i].name);
        idm__num(r, "t_s_model", c->t_s[i]);
        idm__num(r, "delta_model", c->delta[i]);
        idm__num(r, "t_s_rel_error", c->t_s_err[i]);
        idm__num(r, "delta_rel_error", c->delta_err[i]);
        idm__num(r, "t_99_model", c->t_99[i]);
        idm__num(r, "t_99_rel_error", c->t_99_err[i]);
        cJSON_AddItemToArray(runs, r);
    }
}

char *idm_analysis_json(const idm_run_set *set, const idm_analysis *a)
{
    cJSON *o = cJSON_CreateObject();
    if (!o)
        return NULL;
    cJSON_AddNumberToObject(o, "runs", a->runs);
    cJSON_AddNumberToObject(o, "failed", a->failed);
    cJSON_AddNumberToObject(o, "skipped", a->skipped);
    cJSON *fl = cJSON_AddArrayToObject(o, "failed_runs");
    for (int i = 0; i < set->n_failed; i++)
        cJSON_AddItemToArray(fl, cJSON_CreateString(set->failed[i]));
    cJSON *sk = cJSON_AddArrayToObject(o, "skipped_runs");
    for (int i = 0; i < set->n_skipped; i++) {
        cJSON *s = cJSON_CreateObject();
        cJSON_AddStringToObject(s, "run", set->skipped[i].dir);
        cJSON_AddStringToObject(s, "reason", set->skipped[i].reason);
        cJSON_AddItemToArray(sk, s);
    }
    cJSON *sp = cJSON_AddArrayToObject(o, "series_problems");
    for (int i = 0; i < set->n; i++)
        if (a->series_problem[i]) {
            cJSON *s = cJSON_CreateObject();
            cJSON_AddStringToObject(s, "run", set->runs[i].name);
            cJSON_AddStringToObject(s, "reason", a->series_problem[i]);
            cJSON_AddItemToArray(sp, s);
        }
    const idm_analysis_options *op = &a->options;
    cJSON *opt = cJSON_AddObjectToObject(o, "options");
    cJSON *dep = cJSON_AddArrayToObject(opt, "depths");
    for (int k = 0; k < op->n_depths; k++)
        cJSON_AddItemToArray(dep, cJSON_CreateNumber(op->depths[k]));
    cJSON_AddStringToObject(opt, "depths_unit", op->depths_in_metres ? "m" : "d");
    cJSON_AddNumberToObject(opt, "window_half_width_over_d", op->window);
    cJSON_AddNumberToObject(opt, "min_runs_per_depth", op->min_runs_per_depth);
    cJSON_AddNumberToObject(opt, "plateau_onset_v_i_over_V", op->plateau_onset);
    cJSON_AddNumberToObject(opt, "t_s_tolerance", op->ts_tolerance);
    cJSON_AddNumberToObject(opt, "delta_tolerance", op->delta_tolerance);
    cJSON *range = cJSON_AddArrayToObject(opt, "d_over_dg_range"); /* [min, max], null: no bound */
    cJSON_AddItemToArray(range, cJSON_CreateNumber(op->d_over_dg_min));
    cJSON_AddItemToArray(range, isfinite(op->d_over_dg_max) ? cJSON_CreateNumber(op->d_over_dg_max) : cJSON_CreateNull());

    idm__est_json(o, "alpha", &a->alpha);
    idm__num(o, "alpha_rho_ratio", a->alpha_rho_ratio);
    idm__est_json(o, "beta", &a->beta);
    idm__est_json(o, "A", &a->A);
    idm__est_json(o, "alpha_joint", &a->alpha_joint);
    idm__est_json(o, "size_A", &a->size_A);
    idm__est_json(o, "size_alpha", &a->size_alpha);
    idm__est_json(o, "size_beta", &a->size_beta);
    idm__est_json(o, "kappa", &a->size_kappa);
    idm__est_json(o, "beta_joint", &a->beta_joint);
    idm__est_json(o, "a_z", &a->a_z);
    idm__est_json(o, "a_v", &a->a_v);
    idm__est_json(o, "d1_over_d", &a->d1_over_d);
    idm__est_json(o, "a_z_depth", &a->a_z_depth);
    idm__est_json(o, "a_v_depth", &a->a_v_depth);
    idm__num(o, "depth_fit_rms", a->depth_fit_rms);
    idm__est_json(o, "ts_plateau", &a->ts_plateau);
    cJSON_AddNumberToObject(o, "ts_plateau_onset", op->plateau_onset);
    idm__plateau_start_json(o, "ts_plateau_start", "ts_plateau_hinge", &a->ts_start);
    cJSON *rise = cJSON_AddObjectToObject(o, "rise");
    if (rise) {
        cJSON_AddNumberToObject(rise, "threshold_over_delta", IDM_ANALYSIS_RISE_THRESHOLD);
        cJSON_AddNumberToObject(rise, "runs", a->rise_runs);
        cJSON_AddNumberToObject(rise, "rising", a->rising_runs);
        idm__num(rise, "share", a->rising_share);
        idm__num(rise, "share_stderr", a->rising_share_se);
        idm__num(rise, "median_over_delta", a->rise_median);
    }
    cJSON *settle = cJSON_AddObjectToObject(o, "settling");
    if (settle) {
        cJSON_AddNumberToObject(settle, "fraction_of_delta", IDM_ANALYSIS_SETTLE_FRACTION);
        cJSON_AddNumberToObject(settle, "runs", a->settle_runs);
        idm__est_json(settle, "t99_plateau", &a->t99_plateau);
        idm__est_json(settle, "first_stop_plateau", &a->first_stop_plateau);
        idm__plateau_start_json(settle, "t99_plateau_start", "t99_plateau_hinge", &a->t99_start);
        idm__num(settle, "lag_over_tau_z_median_low", a->settle_lag_low);
        cJSON_AddNumberToObject(settle, "lag_runs_low", a->settle_lag_n_low);
        idm__num(settle, "lag_over_tau_z_median_high", a->settle_lag_high);
        cJSON_AddNumberToObject(settle, "lag_runs_high", a->settle_lag_n_high);
        idm__num(settle, "model_lag_over_tau_z_median_low", a->model_lag_low);
        idm__num(settle, "model_lag_over_tau_z_median_high", a->model_lag_high);
    }
    idm__est_json(o, "delta_scatter", &a->delta_scatter);
    idm__est_json(o, "ts_scatter", &a->ts_scatter);
    cJSON_AddNumberToObject(o, "realisation_sets", a->realisation_sets);

    cJSON *f1 = cJSON_AddObjectToObject(o, "fig1");
    if (a->fig1_run >= 0) {
        const idm_run *r = &set->runs[a->fig1_run];
        cJSON_AddStringToObject(f1, "run", r->name);
        cJSON_AddNumberToObject(f1, "d", r->d);
        cJSON_AddNumberToObject(f1, "rho_ratio", r->rho_ratio);
        cJSON_AddNumberToObject(f1, "v_i", r->v_i);
        cJSON_AddNumberToObject(f1, "delta", r->delta);
        cJSON_AddNumberToObject(f1, "t_s", r->t_s);
    } else {
        cJSON_AddNullToObject(f1, "run");
        cJSON_AddStringToObject(f1, "reason", "no run with a readable series.csv");
    }
    cJSON *f2 = cJSON_AddArrayToObject(o, "fig2");
    cJSON *f3 = cJSON_AddArrayToObject(o, "fig3");
    cJSON *f7 = cJSON_AddArrayToObject(o, "fig7");
    for (int i = 0; i < set->n; i++) {
        const idm_run *r = &set->runs[i];
        if (idm__same_value(r->rho_ratio, a->alpha_rho_ratio) && isfinite(a->delta_over_d[i]) &&
            isfinite(a->H_over_d[i])) {
            cJSON *p = cJSON_CreateObject();
            cJSON_AddStringToObject(p, "run", r->name);
            cJSON_AddNumberToObject(p, "d", r->d);
            cJSON_AddNumberToObject(p, "H_over_d", a->H_over_d[i]);
            cJSON_AddNumberToObject(p, "delta_over_d", a->delta_over_d[i]);
            cJSON_AddItemToArray(f2, p);
        }
        if (isfinite(a->compensated[i])) {
            cJSON *p = cJSON_CreateObject();
            cJSON_AddStringToObject(p, "run", r->name);
            cJSON_AddNumberToObject(p, "rho_ratio", r->rho_ratio);
            cJSON_AddNumberToObject(p, "d", r->d);
            cJSON_AddNumberToObject(p, "compensated", a->compensated[i]);
            cJSON_AddItemToArray(f3, p);
        }
        cJSON *p = cJSON_CreateObject();
        cJSON_AddStringToObject(p, "run", r->name);
        idm__num(p, "v_i_over_V", a->v_i_over_V[i]);
        idm__num(p, "t_s_over_tau_z", a->t_s_over_tau_z[i]);
        idm__num(p, "t_99_over_tau_z", a->t_99_over_tau_z[i]);
        idm__num(p, "t_first_stop_over_tau_z", a->t_first_over_tau_z[i]);
        cJSON_AddNumberToObject(p, "d", r->d);
        cJSON_AddNumberToObject(p, "rho_ratio", r->rho_ratio);
        cJSON_AddItemToArray(f7, p);
    }
    cJSON *gr = cJSON_AddArrayToObject(o, "groups");
    for (int g = 0; g < a->n_groups; g++) {
        cJSON *p = cJSON_CreateObject();
        cJSON_AddNumberToObject(p, "group", g);
        cJSON_AddNumberToObject(p, "d", a->groups[g].d);
        cJSON_AddNumberToObject(p, "rho_ratio", a->groups[g].rho_ratio);
        cJSON_AddNumberToObject(p, "runs", a->groups[g].n_runs);
        idm__est_json(p, "d1_over_d", &a->groups[g].d1_over_d);
        cJSON_AddItemToArray(gr, p);
    }
    cJSON *f4 = cJSON_AddArrayToObject(o, "fig4");
    for (int j = 0; j < a->n_points; j++) {
        const idm_force_point *q = &a->points[j];
        cJSON *p = cJSON_CreateObject();
        cJSON_AddNumberToObject(p, "group", q->group);
        cJSON_AddNumberToObject(p, "d", a->groups[q->group].d);
        cJSON_AddNumberToObject(p, "rho_ratio", a->groups[q->group].rho_ratio);
        cJSON_AddNumberToObject(p, "depth", q->depth);
        cJSON_AddNumberToObject(p, "v2", q->v2);
        cJSON_AddNumberToObject(p, "reduced_accel", q->reduced_accel);
        cJSON_AddNumberToObject(p, "z_mean", q->z_mean);
        cJSON_AddNumberToObject(p, "rows", q->rows);
        cJSON_AddStringToObject(p, "run", set->runs[q->run].name);
        cJSON_AddItemToArray(f4, p);
    }
    cJSON *ff = cJSON_AddArrayToObject(o, "force_fits");
    for (int j = 0; j < a->n_fits; j++) {
        const idm_force_fit *f = &a->fits[j];
        cJSON *p = cJSON_CreateObject();
        cJSON_AddNumberToObject(p, "group", f->group);
        cJSON_AddNumberToObject(p, "d", a->groups[f->group].d);
        cJSON_AddNumberToObject(p, "rho_ratio", a->groups[f->group].rho_ratio);
        cJSON_AddNumberToObject(p, "depth", f->depth);
        cJSON_AddNumberToObject(p, "n", f->n);
        cJSON_AddBoolToObject(p, "ok", f->ok);
        idm__num(p, "Fz_over_m", f->fz_over_m);
        idm__num(p, "Fz_over_m_stderr", f->fz_over_m_se);
        idm__num(p, "inv_d1", f->inv_d1);
        idm__num(p, "inv_d1_stderr", f->inv_d1_se);
        idm__num(p, "d1", f->d1);
        idm__num(p, "d1_stderr", f->d1_se);
        idm__num(p, "x_az", f->x_az);
        idm__num(p, "x_av", f->x_av);
        if (f->reason[0])
            cJSON_AddStringToObject(p, "reason", f->reason);
        cJSON_AddItemToArray(ff, p);
    }
    if (a->protocol) {
        cJSON *pp = idm_paper_protocol_json(a->protocol);
        if (pp)
            cJSON_AddItemToObject(o, "paper_protocol", pp);
    }
    cJSON *mc = cJSON_AddObjectToObject(o, "model_check");
    idm__check_json(mc, "fitted", set, a, &a->check_fitted);
    idm__check_json(mc, "paper", set, a, &a->check_paper);
    idm__check_json(mc, "depth_fit", set, a, &a->check_depth);
    char *s = cJSON_Print(o);
    cJSON_Delete(o);
    return s;
}
