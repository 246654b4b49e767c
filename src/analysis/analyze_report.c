/* The analysis as JSON, as a readable report, and as figure data (CSV) with
 * gnuplot scripts for figs. 1-7 (docs/analysis.md). */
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

/* ---- JSON ---- */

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

/* ---- readable report ---- */

static void idm__est_line(FILE *out, const char *name, const idm_estimate *e, const char *paper)
{
    if (e->ok && isfinite(e->se_jackknife))
        fprintf(out, "  %-12s %10.4g +- %-10.3g n = %-4d  (paper: %s; bed jackknife +- %.3g over %d beds)\n", name,
                e->value, e->se, e->n, paper, e->se_jackknife, e->jackknife_beds);
    else if (e->ok)
        fprintf(out, "  %-12s %10.4g +- %-10.3g n = %-4d  (paper: %s)\n", name, e->value, e->se, e->n, paper);
    else
        fprintf(out, "  %-12s %10s    %-10s n = %-4d  (%s)\n", name, "-", "", e->n, e->reason);
}

static void idm__plateau_start_lines(FILE *out, const idm_plateau_start *p, const char *paper)
{
    idm__est_line(out, "onset v_i/V", &p->onset, paper);
    if (p->onset.ok)
        fprintf(out, "  onset: hinge fit in log-log over every run, interval [%.3g, %.3g]%s, its plateau %.3g, "
                     "slope below %.3g\n",
                p->lo, p->hi, p->at_edge ? " (cut by the scan)" : "", p->plateau, p->slope);
}

void idm_analysis_print(const idm_run_set *set, const idm_analysis *a, FILE *out)
{
    fprintf(out, "impactdem analyze: %d runs, %d failed, %d skipped\n", a->runs, a->failed, a->skipped);
    for (int i = 0; i < set->n_skipped; i++)
        fprintf(out, "  skipped %s: %s\n", set->skipped[i].dir, set->skipped[i].reason);
    for (int i = 0; i < set->n; i++)
        if (a->series_problem[i])
            fprintf(out, "  series not used for %s: %s\n", set->runs[i].name, a->series_problem[i]);
    fprintf(out, "\npenetration depth, eq. (2.1) delta/d = A (rho/rho_g)^beta (H/d)^alpha\n");
    if (isfinite(a->alpha_rho_ratio) && !idm__same_value(a->alpha_rho_ratio, 1.0))
        fprintf(out, "  (no run at rho_g: alpha at the runs' one density, rho/rho_g = %g)\n", a->alpha_rho_ratio);
    idm__est_line(out, "alpha", &a->alpha, "0.31 +- 0.02, fig. 2");
    idm__est_line(out, "beta", &a->beta, "0.74 +- 0.02, fig. 3");
    idm__est_line(out, "A", &a->A, "0.92 +- 0.02");
    idm__est_line(out, "alpha_joint", &a->alpha_joint, "0.31");
    idm__est_line(out, "beta_joint", &a->beta_joint, "0.74");
    fprintf(out, "  with the grain scale, delta/d = A (rho/rho_g)^beta (H/d)^alpha (d/d_g)^kappa:\n");
    idm__est_line(out, "kappa", &a->size_kappa, "0: the collapse of fig. 2 over d");
    idm__est_line(out, "A", &a->size_A, "-");
    idm__est_line(out, "alpha", &a->size_alpha, "-");
    idm__est_line(out, "beta", &a->size_beta, "-");
    fprintf(out, "\nforces, eq. (4.2) dv/dt = g - a_z (rho_g g/(rho d)) z - a_v (rho_g/(rho d)) v^2\n");
    idm__est_line(out, "a_z", &a->a_z, "1 +- 0.1");
    idm__est_line(out, "a_v", &a->a_v, "0.8 +- 0.1");
    idm__est_line(out, "d1/d", &a->d1_over_d, "1.3 at rho = rho_g, fig. 5b");
    if (a->n_groups > 0) {
        fprintf(out, "\n  %-5s %-9s %-7s %-5s %-10s %-8s %-22s %-22s\n", "group", "d (m)", "rho/rho_g", "runs",
                "depth (m)", "n", "F_z/m (m/s^2)", "d_1 (m)");
        for (int j = 0; j < a->n_fits; j++) {
            const idm_force_fit *f = &a->fits[j];
            const idm_run_group *g = &a->groups[f->group];
            fprintf(out, "  %-5d %-9.4g %-9.4g %-5d %-10.4g %-8d ", f->group, g->d, g->rho_ratio, g->n_runs, f->depth,
                    f->n);
            if (f->ok)
                fprintf(out, "%9.4g +- %-9.3g %9.4g +- %-9.3g%s%s\n", f->fz_over_m, f->fz_over_m_se, f->d1, f->d1_se,
                        f->reason[0] ? "  " : "", f->reason);
            else
                fprintf(out, "(%s)\n", f->reason);
        }
        fprintf(out, "\n  d_1/d per group (mean over depths):\n");
        for (int g = 0; g < a->n_groups; g++) {
            const idm_estimate *e = &a->groups[g].d1_over_d;
            fprintf(out, "    group %d (d = %g m, rho/rho_g = %g): ", g, a->groups[g].d, a->groups[g].rho_ratio);
            if (e->ok)
                fprintf(out, "%.4g +- %.3g over %d depths\n", e->value, e->se, e->n);
            else
                fprintf(out, "- (%s)\n", e->reason);
        }
    }
    fprintf(out, "\nstopping time, fig. 7\n");
    idm__est_line(out, "t_s/tau_z", &a->ts_plateau, "~1.7 for v_i/V > 2");
    fprintf(out, "  plateau: mean over runs with v_i/V > %g\n", a->options.plateau_onset);
    idm__plateau_start_lines(out, &a->ts_start, "~2");
    fprintf(out, "  settling time t_99 (depth first at %g delta), %d runs with a z(t):\n", IDM_ANALYSIS_SETTLE_FRACTION,
            a->settle_runs);
    idm__est_line(out, "t_99/tau_z", &a->t99_plateau, "not stated");
    idm__plateau_start_lines(out, &a->t99_start, "not stated");
    fprintf(out, "  (t_s - t_99)/tau_z, median: %.3g at v_i/V <= %g (%d runs), %.3g above (%d runs)\n",
            a->settle_lag_low, a->options.plateau_onset, a->settle_lag_n_low, a->settle_lag_high,
            a->settle_lag_n_high);
    fprintf(out, "\nrise at the end (fig. 1: \"a few percent of the total penetration, at the end of most of the "
                 "runs\")\n");
    if (a->rise_runs > 0)
        fprintf(out, "  %d of %d runs rise by >= %g delta (share %.3g +- %.2g); median rise/delta over them %.3g\n",
                a->rising_runs, a->rise_runs, IDM_ANALYSIS_RISE_THRESHOLD, a->rising_share, a->rising_share_se,
                a->rise_median);
    else
        fprintf(out, "  - (no run with delta > 0)\n");
    fprintf(out, "\nbed-to-bed scatter (the same impact on other beds or at other x0; %d sets)\n",
            a->realisation_sets);
    idm__est_line(out, "delta sd/mean", &a->delta_scatter, "not stated");
    idm__est_line(out, "t_s sd/mean", &a->ts_scatter, "not stated");
    fprintf(out, "\neq. (4.2) fitted to the runs' depths (least squares on ln delta)\n");
    idm__est_line(out, "a_z", &a->a_z_depth, "1 +- 0.1, from the forces");
    idm__est_line(out, "a_v", &a->a_v_depth, "0.8 +- 0.1, from the forces");
    if (a->a_z_depth.ok)
        fprintf(out, "  rms of ln(delta_model / delta_run): %.3g\n", a->depth_fit_rms);
    fprintf(out, "\neq. (4.2) solved for every run, relative error (model - run) / run\n");
    const idm_model_check *c[3] = {&a->check_fitted, &a->check_paper, &a->check_depth};
    const char *label[3] = {"fitted", "paper", "depths"};
    for (int k = 0; k < 3; k++) {
        if (!c[k]->ok) {
            fprintf(out, "  %-6s: - (%s)\n", label[k], c[k]->reason);
            continue;
        }
        fprintf(out, "  %-6s a_z = %.4g, a_v = %.4g, %d runs:\n", label[k], c[k]->a_z, c[k]->a_v, c[k]->n);
        fprintf(out, "    t_s:   median %+.3f, median |err| %.3f, max |err| %.3f, within %.0f%%: %.0f%% of runs\n",
                c[k]->t_s_median, c[k]->t_s_median_abs, c[k]->t_s_max_abs, 100 * a->options.ts_tolerance,
                100 * c[k]->t_s_within);
        fprintf(out, "    delta: median %+.3f, median |err| %.3f, max |err| %.3f, within %.0f%%: %.0f%% of runs\n",
                c[k]->delta_median, c[k]->delta_median_abs, c[k]->delta_max_abs, 100 * a->options.delta_tolerance,
                100 * c[k]->delta_within);
        if (c[k]->n_t99 > 0)
            fprintf(out, "    t_99:  median %+.3f, median |err| %.3f, max |err| %.3f, within %.0f%%: %.0f%% of %d runs\n",
                    c[k]->t_99_median, c[k]->t_99_median_abs, c[k]->t_99_max_abs, 100 * a->options.ts_tolerance,
                    100 * c[k]->t_99_within, c[k]->n_t99);
    }
    fprintf(out, "  (paper: t_s within 20 %%, delta within 50 %%)\n");
}

/* ---- figures ---- */

/* Every output is written to a temporary name and renamed over the old one
 * when whole (io_internal.h): a full disk or a crash leaves the previous
 * figures and analysis.json as they were, never half of a new one. */
static FILE *idm__open(const char *dir, const char *name, idm_status *st)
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

static idm_status idm__close(FILE *f, const char *dir, const char *name)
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
static void idm__abandon(FILE *f, const char *dir, const char *name)
{
    char *p = idm__path_join(dir, name), tmp[PATH_MAX + 32];
    if (p && idm__temp_path(p, tmp, sizeof tmp))
        idm__temp_abandon(f, tmp);
    else
        fclose(f);
    free(p);
}

/* Run names in CSV: commas and quotes replaced so that fields stay simple. */
static void idm__csv_name(FILE *f, const char *s)
{
    for (; *s; s++)
        fputc(*s == ',' || *s == '"' || *s == '\n' ? '_' : *s, f);
}

static void idm__gp_header(FILE *g, const char *png, const char *title)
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

static idm_status idm__fig1(const idm_run_set *set, const idm_analysis *a, const char *dir)
{
    idm_status st = IDM_OK;
    FILE *f = idm__open(dir, "fig1.csv", &st);
    if (!f)
        return st;
    fprintf(f, "t,z,v,z_model\n");
    char title[512] = "Fig. 1: no run with a readable series";
    if (a->fig1_run >= 0) {
        const idm_run *r = &set->runs[a->fig1_run];
        idm_series s;
        const char *thinned = "";
        if ((st = idm_series_load(r, &s)) != IDM_OK) {
            /* the series is gone (another checkout): its thinned z(t), v(t) */
            idm__cached_points c = {0};
            if (st == IDM_ERR_MEMORY || idm__points_load(r, a->options.window, &c) != IDM_OK || c.trajectory.n == 0) {
                idm__cached_points_free(&c);
                idm__abandon(f, dir, "fig1.csv");
                return st;
            }
            s = c.trajectory;
            c.trajectory = (idm_series){0};
            idm__cached_points_free(&c);
            thinned = ", thinned series";
            st = IDM_OK;
        }
        double *tm = malloc((size_t)(s.n ? s.n : 1) * 2 * sizeof *tm);
        if (!tm) {
            idm_series_free(&s);
            idm__abandon(f, dir, "fig1.csv");
            return idm_fail(IDM_ERR_MEMORY, "no memory for fig. 1");
        }
        double *zm = tm + (s.n ? s.n : 1);
        int nm = 0;
        for (int j = 0; j < s.n; j++)
            if (s.t[j] >= 0)
                tm[nm++] = s.t[j];
        idm_model m = idm_model_paper(r->d, r->rho_ratio, r->gravity);
        if (idm_model_trajectory(&m, r->v_i, tm, nm, zm, NULL, NULL) != IDM_OK)
            for (int j = 0; j < nm; j++)
                zm[j] = NAN;
        /* a figure's data, not the series: at most ~FIG1_ROWS rows (a run's
         * series has 10^4-10^5), so that fig1.csv stays small text */
        enum { FIG1_ROWS = 4000 };
        const int stride = s.n > FIG1_ROWS ? (s.n + FIG1_ROWS - 1) / FIG1_ROWS : 1;
        for (int j = 0, k = 0; j < s.n; j++) {
            const bool model = s.t[j] >= 0;
            const double zj = model ? zm[k++] : NAN;
            if (j % stride != 0 && j != s.n - 1)
                continue;
            fprintf(f, "%.9g,%.9g,%.9g,", s.t[j], s.z[j], s.v[j]);
            if (model)
                fprintf(f, "%.9g\n", zj);
            else
                fprintf(f, "nan\n");
        }
        free(tm);
        idm_series_free(&s);
        snprintf(title, sizeof title, "Fig. 1: %s (d = %g mm = %g d_g, rho/rho_g = %g, v_i = %g m/s%s)", r->name,
                 1e3 * r->d, r->d / r->grain_diameter, r->rho_ratio, r->v_i, thinned);
    }
    if ((st = idm__close(f, dir, "fig1.csv")) != IDM_OK)
        return st;
    FILE *g = idm__open(dir, "fig1.gp", &st);
    if (!g)
        return st;
    idm__gp_header(g, "fig1.png", title);
    fprintf(g, "set xlabel 't (ms)'\nset ylabel 'z (mm)'\nset key bottom right\n");
    if (a->fig1_run >= 0)
        fprintf(g, "plot 'fig1.csv' every ::1 using ($1*1e3):($2*1e3) with lines lw 2 title 'DEM', \\\n"
                   "     '' every ::1 using ($1*1e3):($4*1e3) with lines dt 2 lw 2 title 'eq. (4.2), a_z = 1, a_v = 0.8'\n");
    else
        fprintf(g, "set label 'no data' at graph 0.5, 0.5 center\nplot [0:1][0:1] NaN notitle\n");
    return idm__close(g, dir, "fig1.gp");
}

/* The colour range of a quantity of the runs (rho/rho_g, or d/d_g with
 * by_size), explicit: gnuplot refuses an empty range ("empty cb range")
 * when every run has one value, and then draws no point. A single value
 * gets a factor 2 either side. */
static void idm__cb_range_by(FILE *g, const idm_run_set *set, bool by_size)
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

static void idm__cb_range(FILE *g, const idm_run_set *set)
{
    idm__cb_range_by(g, set, false);
}

static idm_status idm__fig23(const idm_run_set *set, const idm_analysis *a, const char *dir)
{
    idm_status st = IDM_OK;
    FILE *f = idm__open(dir, "fig2.csv", &st);
    if (!f)
        return st;
    fprintf(f, "d,d_over_dg,H_over_d,delta_over_d,run\n");
    int n2 = 0, n3 = 0;
    for (int i = 0; i < set->n; i++) {
        const idm_run *r = &set->runs[i];
        if (!idm__same_value(r->rho_ratio, a->alpha_rho_ratio) || !isfinite(a->delta_over_d[i]) ||
            !isfinite(a->H_over_d[i]))
            continue;
        fprintf(f, "%.9g,%.6g,%.9g,%.9g,", r->d, r->d / r->grain_diameter, a->H_over_d[i], a->delta_over_d[i]);
        idm__csv_name(f, r->name);
        fputc('\n', f);
        n2++;
    }
    if ((st = idm__close(f, dir, "fig2.csv")) != IDM_OK)
        return st;
    FILE *g = idm__open(dir, "fig2.gp", &st);
    if (!g)
        return st;
    char title2[128] = "Fig. 2: delta/d against H/d, rho = rho_g";
    if (isfinite(a->alpha_rho_ratio) && !idm__same_value(a->alpha_rho_ratio, 1.0))
        snprintf(title2, sizeof title2, "Fig. 2: delta/d against H/d, rho/rho_g = %g (no run at rho_g)",
                 a->alpha_rho_ratio);
    idm__gp_header(g, "fig2.png", title2);
    fprintf(g, "set logscale xy\nset xlabel 'H/d'\nset ylabel '{/Symbol d}/d'\n"
               "set cblabel 'd/d_g'\nset palette rgb 33,13,10\n");
    idm__cb_range_by(g, set, true);
    if (n2 == 0) {
        fprintf(g, "set label 'no data' at graph 0.5, 0.5 center\nplot [1:10][0.1:10] NaN notitle\n");
    } else if (a->alpha.ok) {
        /* the line of the fit: prefactor from the same regression */
        double sx = 0, sy = 0;
        int m = 0;
        for (int i = 0; i < set->n; i++)
            if (idm__same_value(set->runs[i].rho_ratio, a->alpha_rho_ratio) && isfinite(a->delta_over_d[i]) &&
                isfinite(a->H_over_d[i])) {
                sx += log(a->H_over_d[i]);
                sy += log(a->delta_over_d[i]);
                m++;
            }
        double c = exp((sy - a->alpha.value * sx) / m);
        fprintf(g, "f(x) = %.9g * x**%.9g\n", c, a->alpha.value);
        fprintf(g, "plot 'fig2.csv' every ::1 using 3:4:2 with points pt 7 ps 1.3 lc palette title 'DEM', \\\n"
                   "     f(x) with lines dt 2 lw 2 lc rgb 'black' title sprintf('fit: {/Symbol a} = %%.3f', %.9g)\n",
                a->alpha.value);
    } else {
        fprintf(g, "plot 'fig2.csv' every ::1 using 3:4:2 with points pt 7 ps 1.3 lc palette title 'DEM'\n");
    }
    if ((st = idm__close(g, dir, "fig2.gp")) != IDM_OK)
        return st;

    f = idm__open(dir, "fig3.csv", &st);
    if (!f)
        return st;
    fprintf(f, "rho_ratio,d,d_over_dg,compensated,run\n");
    for (int i = 0; i < set->n; i++) {
        const idm_run *r = &set->runs[i];
        if (!isfinite(a->compensated[i]))
            continue;
        fprintf(f, "%.9g,%.9g,%.6g,%.9g,", r->rho_ratio, r->d, r->d / r->grain_diameter, a->compensated[i]);
        idm__csv_name(f, r->name);
        fputc('\n', f);
        n3++;
    }
    if ((st = idm__close(f, dir, "fig3.csv")) != IDM_OK)
        return st;
    g = idm__open(dir, "fig3.gp", &st);
    if (!g)
        return st;
    idm__gp_header(g, "fig3.png", "Fig. 3: (delta/d)(H/d)^-alpha against rho/rho_g");
    fprintf(g, "set logscale xy\nset xlabel '{/Symbol r}/{/Symbol r}_g'\nset ylabel '({/Symbol d}/d)(H/d)^{-{/Symbol a}}'\n"
               "set cblabel 'd/d_g'\nset palette rgb 33,13,10\n");
    idm__cb_range_by(g, set, true);
    if (n3 == 0) {
        fprintf(g, "set label 'no data' at graph 0.5, 0.5 center\nplot [0.1:10][0.1:10] NaN notitle\n");
    } else if (a->beta.ok) {
        double sx = 0, sy = 0;
        int m = 0;
        for (int i = 0; i < set->n; i++)
            if (isfinite(a->compensated[i])) {
                sx += log(set->runs[i].rho_ratio);
                sy += log(a->compensated[i]);
                m++;
            }
        double c = exp((sy - a->beta.value * sx) / m);
        fprintf(g, "f(x) = %.9g * x**%.9g\n", c, a->beta.value);
        fprintf(g, "plot 'fig3.csv' every ::1 using 1:4:3 with points pt 7 ps 1.3 lc palette title 'DEM', \\\n"
                   "     f(x) with lines dt 2 lw 2 lc rgb 'black' title sprintf('fit: {/Symbol b} = %%.3f', %.9g)\n",
                a->beta.value);
    } else {
        fprintf(g, "plot 'fig3.csv' every ::1 using 1:4:3 with points pt 7 ps 1.3 lc palette title 'DEM'\n");
    }
    return idm__close(g, dir, "fig3.gp");
}

/* Fig. 2b (not in the paper): delta/d over A' (rho/rho_g)^beta' (H/d)^alpha'
 * of the fit with the grain scale, against d/d_g, with (d/d_g)^kappa: what
 * is left of delta/d after eq. (2.1), against the diameter. */
static idm_status idm__fig2b(const idm_run_set *set, const idm_analysis *a, const char *dir)
{
    idm_status st = IDM_OK;
    FILE *f = idm__open(dir, "fig2b.csv", &st);
    if (!f)
        return st;
    fprintf(f, "d_over_dg,rho_ratio,residual,run\n");
    int n = 0;
    const bool ok = a->size_kappa.ok;
    double log_sum = 0, lo = INFINITY, hi = 0, x_lo = INFINITY, x_hi = 0;
    for (int i = 0; ok && i < set->n; i++) {
        const idm_run *r = &set->runs[i];
        if (!isfinite(a->delta_over_d[i]) || !isfinite(a->H_over_d[i]))
            continue;
        const double law = a->size_A.value * pow(r->rho_ratio, a->size_beta.value) *
                           pow(a->H_over_d[i], a->size_alpha.value);
        const double y = a->delta_over_d[i] / law, x = r->d / r->grain_diameter;
        fprintf(f, "%.6g,%.9g,%.9g,", x, r->rho_ratio, y);
        idm__csv_name(f, r->name);
        fputc('\n', f);
        log_sum += log(y);
        lo = fmin(lo, y);
        hi = fmax(hi, y);
        x_lo = fmin(x_lo, x);
        x_hi = fmax(x_hi, x);
        n++;
    }
    if ((st = idm__close(f, dir, "fig2b.csv")) != IDM_OK)
        return st;
    FILE *g = idm__open(dir, "fig2b.gp", &st);
    if (!g)
        return st;
    idm__gp_header(g, "fig2b.png", "Fig. 2b: delta/d over A' (rho/rho_g)^beta' (H/d)^alpha', against d/d_g");
    fprintf(g, "set logscale xy\nset xlabel 'd/d_g'\nset ylabel '({/Symbol d}/d) / [A'' ({/Symbol r}/{/Symbol r}_g)"
               "^{{/Symbol b}''} (H/d)^{{/Symbol a}''}]'\nset cblabel '{/Symbol r}/{/Symbol r}_g'\n"
               "set palette rgb 33,13,10\n");
    idm__cb_range(g, set);
    if (n == 0)
        fprintf(g, "set label 'no data (%s)' at graph 0.5, 0.5 center\nplot [1:100][0.1:10] NaN notitle\n",
                ok ? "no run" : a->size_kappa.reason);
    else
        fprintf(g, "set xrange [%.6g:%.6g]\nset yrange [%.6g:%.6g]\n"
                   "set xtics (4, 6, 8, 10, 15, 20, 30, 40, 60, 80, 100, 150)\nset ytics 1.1 format '%%.2f'\n"
                   "f(x) = x**%.9g\n"
                   "plot 'fig2b.csv' every ::1 using 1:3:2 with points pt 7 ps 1.3 lc palette "
                   "title 'DEM', \\\n     f(x) with lines dt 2 lw 2 lc rgb 'black' title "
                   "sprintf('(d/d_g)^{/Symbol k}, {/Symbol k} = %%.3f +- %%.3f', %.9g, %.9g), \\\n"
                   "     %.9g with lines lw 1 lc rgb 'gray' title 'no d dependence (eq. 2.1)'\n",
                x_lo / 1.5, x_hi * 1.5, lo / 1.2, hi * 1.2, a->size_kappa.value, a->size_kappa.value,
                a->size_kappa.se, exp(log_sum / n));
    return idm__close(g, dir, "fig2b.gp");
}

static idm_status idm__fig456(const idm_run_set *set, const idm_analysis *a, const char *dir)
{
    idm_status st = IDM_OK;
    const int G = a->fig4_group;
    FILE *f = idm__open(dir, "fig4.csv", &st);
    if (!f)
        return st;
    fprintf(f, "group,d,rho_ratio,depth_index,depth,v2,reduced_accel,z_mean,rows,run\n");
    for (int j = 0; j < a->n_points; j++) {
        const idm_force_point *q = &a->points[j];
        fprintf(f, "%d,%.9g,%.9g,%d,%.9g,%.9g,%.9g,%.9g,%d,", q->group, a->groups[q->group].d,
                a->groups[q->group].rho_ratio, q->depth_index, q->depth, q->v2, q->reduced_accel, q->z_mean, q->rows);
        idm__csv_name(f, set->runs[q->run].name);
        fputc('\n', f);
    }
    if ((st = idm__close(f, dir, "fig4.csv")) != IDM_OK)
        return st;
    f = idm__open(dir, "fig5.csv", &st);
    if (!f)
        return st;
    fprintf(f, "group,d,rho_ratio,depth_index,depth,n,d1,d1_stderr,d1_over_d,inv_d1,inv_d1_stderr\n");
    FILE *f6 = idm__open(dir, "fig6.csv", &st);
    if (!f6) {
        idm__abandon(f, dir, "fig5.csv");
        return st;
    }
    fprintf(f6, "group,d,rho_ratio,depth_index,depth,n,Fz_over_m,Fz_over_m_stderr,x_az\n");
    for (int j = 0; j < a->n_fits; j++) {
        const idm_force_fit *q = &a->fits[j];
        if (!q->ok)
            continue;
        const idm_run_group *gr = &a->groups[q->group];
        if (isfinite(q->d1))
            fprintf(f, "%d,%.9g,%.9g,%d,%.9g,%d,%.9g,%.9g,%.9g,%.9g,%.9g\n", q->group, gr->d, gr->rho_ratio,
                    q->depth_index, q->depth, q->n, q->d1, q->d1_se, q->d1 / gr->d, q->inv_d1, q->inv_d1_se);
        fprintf(f6, "%d,%.9g,%.9g,%d,%.9g,%d,%.9g,%.9g,%.9g\n", q->group, gr->d, gr->rho_ratio, q->depth_index,
                q->depth, q->n, q->fz_over_m, q->fz_over_m_se, q->x_az);
    }
    if ((st = idm__close(f, dir, "fig5.csv")) != IDM_OK) {
        idm__abandon(f6, dir, "fig6.csv");
        return st;
    }
    if ((st = idm__close(f6, dir, "fig6.csv")) != IDM_OK)
        return st;
    f = idm__open(dir, "fig5_groups.csv", &st);
    if (!f)
        return st;
    fprintf(f, "group,d,rho_ratio,d1_over_d,d1_over_d_stderr,n_depths,d1\n");
    for (int g = 0; g < a->n_groups; g++) {
        const idm_estimate *e = &a->groups[g].d1_over_d;
        if (e->ok)
            fprintf(f, "%d,%.9g,%.9g,%.9g,%.9g,%d,%.9g\n", g, a->groups[g].d, a->groups[g].rho_ratio, e->value,
                    isfinite(e->se) ? e->se : 0.0, e->n, e->value * a->groups[g].d);
    }
    if ((st = idm__close(f, dir, "fig5_groups.csv")) != IDM_OK)
        return st;

    /* fig. 4: the group closest to d = 20 d_g, rho = rho_g */
    FILE *g = idm__open(dir, "fig4.gp", &st);
    if (!g)
        return st;
    char title[256] = "Fig. 4: no group with a force fit";
    if (G >= 0)
        snprintf(title, sizeof title, "Fig. 4: reduced acceleration -dv/dt + g = f_y/m, d = %g mm, rho/rho_g = %g",
                 1e3 * a->groups[G].d, a->groups[G].rho_ratio);
    idm__gp_header(g, "fig4.png", title);
    fprintf(g, "set xlabel 'v^2 (m^2 s^{-2})'\nset ylabel '-dv/dt + g (m s^{-2})'\n");
    bool any = false;
    if (G >= 0) {
        /* "plot" only once there is a series: a group with no samples at any depth draws 'no data' */
        for (int j = 0; j < a->n_fits; j++) {
            const idm_force_fit *q = &a->fits[j];
            if (q->group != G || q->n == 0)
                continue;
            fprintf(g, "%s'fig4.csv' every ::1 using (($1 == %d && $4 == %d) ? $6 : NaN):(($1 == %d && $4 == %d) ? $7 : NaN) with points pt %d ps 1.4 "
                       "lc %d title 'z = %.4g mm'",
                    any ? ", \\\n     " : "plot ", G, q->depth_index, G, q->depth_index, 6 + 2 * (q->depth_index % 4), q->depth_index + 1,
                    1e3 * q->depth);
            any = true;
            if (q->ok)
                fprintf(g, ", \\\n     %.9g + x * %.9g with lines dt 2 lw 2 lc %d title 'F_z/m + v^2/d_1, d_1 = %.3g mm'",
                        q->fz_over_m, q->inv_d1, q->depth_index + 1, 1e3 * q->d1);
        }
        if (any)
            fprintf(g, "\n");
    }
    if (!any)
        fprintf(g, "set label 'no data' at graph 0.5, 0.5 center\nplot [0:1][0:1] NaN notitle\n");
    if ((st = idm__close(g, dir, "fig4.gp")) != IDM_OK)
        return st;

    /* fig. 5: (a) d_1 against z for that group; (b) d_1 against d at rho = rho_g;
     * (c) d_1/d against rho/rho_g; lines through the origin */
    double c_b = NAN, c_c = NAN;
    int nb = 0, nc = 0, nfit_g = 0, nfit = 0;
    for (int j = 0; j < a->n_fits; j++)
        if (a->fits[j].ok) {
            nfit++;
            if (a->fits[j].group == G)
                nfit_g++;
        }
    const char *no_data = "set label 1 'no data' at graph 0.5, 0.5 center\nplot [0:1][0:1] NaN notitle\nunset label 1\n";
    {
        double xs[256], ys[256], xc[256], yc[256];
        for (int k = 0; k < a->n_groups && nb < 256 && nc < 256; k++) {
            const idm_estimate *e = &a->groups[k].d1_over_d;
            if (!e->ok)
                continue;
            if (idm__same_value(a->groups[k].rho_ratio, 1.0)) {
                xs[nb] = a->groups[k].d;
                ys[nb++] = e->value * a->groups[k].d;
            }
            xc[nc] = a->groups[k].rho_ratio;
            yc[nc++] = e->value;
        }
        idm_line_fit lf;
        if (nb >= 2 && idm_fit_proportional(xs, ys, nb, &lf) == IDM_OK)
            c_b = lf.slope;
        if (nc >= 2 && idm_fit_proportional(xc, yc, nc, &lf) == IDM_OK)
            c_c = lf.slope;
    }
    g = idm__open(dir, "fig5.gp", &st);
    if (!g)
        return st;
    idm__gp_header(g, "fig5.png", "");
    fprintf(g, "set terminal pngcairo size 1500,500 enhanced font ',11'\nset output 'fig5.png'\nset multiplot layout 1,3\n");
    if (G >= 0)
        fprintf(g, "set title 'Fig. 5a: d_1 against z (d = %.4g mm, {/Symbol r}/{/Symbol r}_g = %.3g)' enhanced\n", 1e3 * a->groups[G].d,
                a->groups[G].rho_ratio);
    else
        fprintf(g, "set title 'Fig. 5a: no group'\n");
    fprintf(g, "set xlabel 'z (mm)'\nset ylabel 'd_1 (mm)'\n");
    if (G >= 0 && a->groups[G].d1_over_d.ok)
        fprintf(g, "plot 'fig5.csv' every ::1 using (($1 == %d) ? $5*1e3 : NaN):(($1 == %d) ? $7*1e3 : NaN):($8*1e3) with yerrorbars pt 7 "
                   "title 'DEM', %.9g with lines dt 2 lw 2 title 'mean d_1 = %.3g mm'\n",
                G, G, 1e3 * a->groups[G].d1_over_d.value * a->groups[G].d,
                1e3 * a->groups[G].d1_over_d.value * a->groups[G].d);
    else
        fputs(no_data, g);
    fprintf(g, "set title 'Fig. 5b: d_1 against d at {/Symbol r} = {/Symbol r}_g (group means)' enhanced\n"
               "set xlabel 'd (mm)'\nset ylabel 'd_1 (mm)'\nset xrange [0:*]\nset yrange [0:*]\n");
    if (nb > 0) {
        fprintf(g, "plot 'fig5_groups.csv' every ::1 using ((abs($3 - 1) < 1e-6) ? $2*1e3 : NaN):"
                   "((abs($3 - 1) < 1e-6) ? $7*1e3 : NaN):($5*$2*1e3) with yerrorbars pt 7 title 'DEM'");
        if (isfinite(c_b))
            fprintf(g, ", %.9g * x with lines dt 2 lw 2 title 'd_1 = %.3g d'", c_b, c_b);
        fprintf(g, "\n");
    } else {
        fputs(no_data, g);
    }
    fprintf(g, "set title 'Fig. 5c: d_1/d against {/Symbol r}/{/Symbol r}_g (group means)' enhanced\n"
               "set xlabel '{/Symbol r}/{/Symbol r}_g'\nset ylabel 'd_1/d'\n");
    if (nc > 0) {
        fprintf(g, "plot 'fig5_groups.csv' every ::1 using 3:4:5 with yerrorbars pt 7 title 'DEM'");
        if (isfinite(c_c))
            fprintf(g, ", %.9g * x with lines dt 2 lw 2 title 'd_1/d = %.3g {/Symbol r}/{/Symbol r}_g'", c_c, c_c);
        fprintf(g, "\n");
    } else {
        fputs(no_data, g);
    }
    fprintf(g, "unset multiplot\n");
    if ((st = idm__close(g, dir, "fig5.gp")) != IDM_OK)
        return st;

    /* fig. 6: (a) F_z/m against z for that group; (b) F_z/m against rho_g g z/(rho d), all groups */
    g = idm__open(dir, "fig6.gp", &st);
    if (!g)
        return st;
    idm__gp_header(g, "fig6.png", "");
    fprintf(g, "set terminal pngcairo size 1200,550 enhanced font ',11'\nset output 'fig6.png'\nset multiplot layout 1,2\n");
    if (G >= 0 && nfit_g > 0) {
        fprintf(g, "set title 'Fig. 6a: F_z/m against z (d = %.4g mm, {/Symbol r}/{/Symbol r}_g = %.3g)' enhanced\n",
                1e3 * a->groups[G].d, a->groups[G].rho_ratio);
        fprintf(g, "set xlabel 'z (mm)'\nset ylabel 'F_z/m (m s^{-2})'\nset xrange [0:*]\nset yrange [0:*]\n");
        double slope = NAN, gravity = NAN;
        for (int i = 0; i < set->n && isnan(gravity); i++)
            if (a->group_of_run[i] == G)
                gravity = set->runs[i].gravity;
        if (a->a_z.ok)
            slope = a->a_z.value * gravity / (a->groups[G].rho_ratio * a->groups[G].d) * 1e-3; /* per mm */
        fprintf(g, "plot 'fig6.csv' every ::1 using (($1 == %d) ? $5*1e3 : NaN):(($1 == %d) ? $7 : NaN):8 with yerrorbars pt 7 title 'DEM'",
                G, G);
        if (isfinite(slope))
            fprintf(g, ", %.9g * x with lines dt 2 lw 2 title 'a_z {/Symbol r}_g g z/({/Symbol r} d), a_z = %.3g'",
                    slope, a->a_z.value);
        fprintf(g, "\n");
    } else {
        fprintf(g, "set title 'Fig. 6a: no group with a force fit'\n");
        fputs(no_data, g);
    }
    fprintf(g, "set title 'Fig. 6b: F_z/m against {/Symbol r}_g g z/({/Symbol r} d), all groups' enhanced\n"
               "set xlabel '{/Symbol r}_g g z/({/Symbol r} d) (m s^{-2})'\nset ylabel 'F_z/m (m s^{-2})'\n"
               "set xrange [0:*]\nset yrange [0:*]\nset cblabel '{/Symbol r}/{/Symbol r}_g'\nset palette rgb 33,13,10\n");
    if (nfit > 0) {
        fprintf(g, "plot 'fig6.csv' every ::1 using 9:7:8 with yerrorbars pt 7 lc rgb '#3060c0' title 'DEM'");
        if (a->a_z.ok)
            fprintf(g, ", %.9g * x with lines dt 2 lw 2 lc rgb 'black' title 'fit a_z = %.3g'", a->a_z.value,
                    a->a_z.value);
        fprintf(g, ", x with lines dt 3 lw 2 lc rgb 'red' title 'paper a_z = 1'\n");
    } else {
        fputs(no_data, g);
    }
    fprintf(g, "unset multiplot\n");
    return idm__close(g, dir, "fig6.gp");
}


/* Figs. 4, 5 and 6 at the paper's fixed depths (paper_protocol.h): the
 * points and lines of the protocol, each panel the paper's own selection. */
static idm_status idm__fig_paper(const idm_analysis *a, const char *dir)
{
    const idm_paper_protocol *p = a->protocol;
    idm_status st = IDM_OK;
    FILE *f = idm__open(dir, "fig4_paper.csv", &st);
    if (!f)
        return st;
    fprintf(f, "d,rho_ratio,depth,v2,reduced_accel,run\n");
    for (int k = 0; k < p->n_points; k++) {
        const idm_protocol_point *q = &p->points[k];
        fprintf(f, "%.9g,%.9g,%.9g,%.9g,%.9g,", q->d, q->rho_ratio, q->depth, q->v2, q->reduced_accel);
        idm__csv_name(f, q->run);
        fputc('\n', f);
    }
    if ((st = idm__close(f, dir, "fig4_paper.csv")) != IDM_OK)
        return st;
    f = idm__open(dir, "fig56_paper_lines.csv", &st);
    if (!f)
        return st;
    fprintf(f, "d,rho_ratio,depth,runs,ok,Fz_over_m,Fz_over_m_stderr,d1,d1_stderr\n");
    for (int k = 0; k < p->n_lines; k++) {
        const idm_protocol_line *l = &p->lines[k];
        fprintf(f, "%.9g,%.9g,%.9g,%d,%d,%.9g,%.9g,%.9g,%.9g\n", l->d, l->rho_ratio, l->depth, l->runs, l->ok ? 1 : 0,
                l->fz_over_m, l->fz_over_m_se, l->d1, l->d1_se);
    }
    if ((st = idm__close(f, dir, "fig56_paper_lines.csv")) != IDM_OK)
        return st;
    const idm_protocol_value *v = p->value;
    const double d20 = 0.02; /* the paper's d = 20 d_g (d_g = 1 mm) */
    const char *sel20 = "(abs($1 - 0.02) < 1e-8 && abs($2 - 1) < 1e-6)";
    /* fig. 4 */
    FILE *g = idm__open(dir, "fig4_paper.gp", &st);
    if (!g)
        return st;
    idm__gp_header(g, "fig4_paper.png",
                   "Fig. 4 by the paper's protocol: d = 20 mm, rho = rho_g, at z = 30, 40, 50 mm (d_1 = 36.4 mm in the paper)");
    fprintf(g, "set xlabel 'v^2 (m^2 s^{-2})'\nset ylabel '-dv/dt + g (m s^{-2})'\n");
    bool any = false;
    for (int k = 0; k < p->n_lines; k++) {
        const idm_protocol_line *l = &p->lines[k];
        if (!(fabs(l->d - d20) < 1e-8 && idm__same_value(l->rho_ratio, 1.0) && l->depth > 0.025))
            continue;
        const int c = (int)lround(l->depth * 100) ; /* 3, 4, 5 */
        fprintf(g, "%s'fig4_paper.csv' every ::1 using ((%s && abs($3 - %.9g) < 1e-9) ? $4 : NaN):5 with points pt %d ps 1.4 lc %d "
                   "title 'z = %.0f mm'",
                any ? ", \\\n     " : "plot ", sel20, l->depth, 4 + 2 * c, c, 1e3 * l->depth);
        any = true;
        if (l->ok && isfinite(l->d1))
            fprintf(g, ", \\\n     %.9g + x / %.9g with lines dt 2 lw 2 lc %d title 'd_1 = %.3g mm'", l->fz_over_m, l->d1, c,
                    1e3 * l->d1);
    }
    fprintf(g, any ? "\n" : "set label 'no run reaches these depths' at graph 0.5, 0.5 center\nplot [0:1][0:1] NaN notitle\n");
    if ((st = idm__close(g, dir, "fig4_paper.gp")) != IDM_OK)
        return st;
    const char *no_data = "set label 1 'no data' at graph 0.5, 0.5 center\nplot [0:1][0:1] NaN notitle\nunset label 1\n";
    /* fig. 5 */
    g = idm__open(dir, "fig5_paper.gp", &st);
    if (!g)
        return st;
    idm__gp_header(g, "fig5_paper.png", "");
    fprintf(g, "set terminal pngcairo size 1500,500 enhanced font ',11'\nset output 'fig5_paper.png'\nset multiplot layout 1,3\n"
               "set offsets 0, graph 0.08, graph 0.08, 0\n");
    fprintf(g, "set title 'Fig. 5a (paper protocol): d_1 against z, d = 20 mm, {/Symbol r} = {/Symbol r}_g' enhanced\n"
               "set xlabel 'z (mm)'\nset ylabel 'd_1 (mm)'\nset xrange [25:55]\nset yrange [0:*]\n");
    if (v[IDM_PROTOCOL_D1_FIG5A].ok)
        fprintf(g, "plot 'fig56_paper_lines.csv' every ::1 using ((%s && $3 > 0.025) ? $3*1e3 : NaN):($8*1e3):($9*1e3) with yerrorbars pt 7 "
                   "title 'DEM', %.9g with lines dt 2 lw 2 title 'mean %.3g mm', 36.4 with lines dt 3 lw 2 lc rgb 'red' title 'paper 36.4 mm'\n",
                sel20, 1e3 * v[IDM_PROTOCOL_D1_FIG5A].value, 1e3 * v[IDM_PROTOCOL_D1_FIG5A].value);
    else
        fputs(no_data, g);
    fprintf(g, "set title 'Fig. 5b (paper protocol): d_1 against d, {/Symbol r} = {/Symbol r}_g, z = 20 mm' enhanced\n"
               "set xlabel 'd (mm)'\nset ylabel 'd_1 (mm)'\nset xrange [0:*]\nset yrange [0:*]\n");
    if (v[IDM_PROTOCOL_C_FIG5B].ok)
        fprintf(g, "plot 'fig56_paper_lines.csv' every ::1 using ((abs($2 - 1) < 1e-6 && abs($3 - 0.02) < 1e-9) ? $1*1e3 : NaN):($8*1e3):($9*1e3) "
                   "with yerrorbars pt 7 title 'DEM', %.9g * x with lines dt 2 lw 2 title 'd_1 = %.3g d', 1.3 * x with lines dt 3 lw 2 "
                   "lc rgb 'red' title 'paper 1.3 d'\n",
                v[IDM_PROTOCOL_C_FIG5B].value, v[IDM_PROTOCOL_C_FIG5B].value);
    else
        fputs(no_data, g);
    fprintf(g, "set title 'Fig. 5c (paper protocol): d_1/d against {/Symbol r}/{/Symbol r}_g, d = 20 mm, z = 30 mm' enhanced\n"
               "set xlabel '{/Symbol r}/{/Symbol r}_g'\nset ylabel 'd_1/d'\nset xrange [0:*]\nset yrange [0:*]\n");
    if (v[IDM_PROTOCOL_C_FIG5C].ok)
        fprintf(g, "plot 'fig56_paper_lines.csv' every ::1 using ((abs($1 - 0.02) < 1e-8 && abs($3 - 0.03) < 1e-9) ? $2 : NaN):($8/$1):($9/$1) "
                   "with yerrorbars pt 7 title 'DEM', %.9g * x with lines dt 2 lw 2 title 'd_1/d = %.3g {/Symbol r}/{/Symbol r}_g', "
                   "1.2 * x with lines dt 3 lw 2 lc rgb 'red' title 'paper 1.2'\n",
                v[IDM_PROTOCOL_C_FIG5C].value, v[IDM_PROTOCOL_C_FIG5C].value);
    else
        fputs(no_data, g);
    fprintf(g, "unset multiplot\n");
    if ((st = idm__close(g, dir, "fig5_paper.gp")) != IDM_OK)
        return st;
    /* fig. 6 */
    g = idm__open(dir, "fig6_paper.gp", &st);
    if (!g)
        return st;
    idm__gp_header(g, "fig6_paper.png", "");
    fprintf(g, "set terminal pngcairo size 1500,500 enhanced font ',11'\nset output 'fig6_paper.png'\nset multiplot layout 1,3\n"
               "set offsets 0, graph 0.08, graph 0.08, 0\n");
    fprintf(g, "set title 'Fig. 6a (paper protocol): F_z/m against z, d = 20 mm, {/Symbol r} = {/Symbol r}_g' enhanced\n"
               "set xlabel 'z (mm)'\nset ylabel 'F_z/m (m s^{-2})'\nset xrange [0:55]\nset yrange [0:*]\n");
    if (v[IDM_PROTOCOL_AZ_FIG6A_ORIGIN].ok) {
        /* F_z/m = a_z g z/(R d) with z in mm: slope a_z g/(d 1e3) at R = 1 */
        fprintf(g, "plot 'fig56_paper_lines.csv' every ::1 using (%s ? $3*1e3 : NaN):6:7 with yerrorbars pt 7 title 'DEM'", sel20);
        if (v[IDM_PROTOCOL_AZ_FIG6A].ok)
            fprintf(g, ", %.9g + %.9g * x with lines dt 2 lw 2 title 'free line, a_z = %.3g'", v[IDM_PROTOCOL_FZ0_FIG6A].value,
                    v[IDM_PROTOCOL_AZ_FIG6A].value * p->gravity / (d20 * 1e3), v[IDM_PROTOCOL_AZ_FIG6A].value);
        fprintf(g, ", %.9g * x with lines dt 1 lw 1 title 'through 0, a_z = %.3g', %.9g * x with lines dt 3 lw 2 lc rgb 'red' "
                   "title 'paper a_z = 1'\n",
                v[IDM_PROTOCOL_AZ_FIG6A_ORIGIN].value * p->gravity / (d20 * 1e3), v[IDM_PROTOCOL_AZ_FIG6A_ORIGIN].value, p->gravity / (d20 * 1e3));
    } else {
        fputs(no_data, g);
    }
    fprintf(g, "set title 'Fig. 6b (paper protocol): F_z/m against 1/d, {/Symbol r} = {/Symbol r}_g, z = 20 mm' enhanced\n"
               "set xlabel '1/d (m^{-1})'\nset ylabel 'F_z/m (m s^{-2})'\nset xrange [0:*]\nset yrange [0:*]\n");
    if (v[IDM_PROTOCOL_AZ_FIG6B].ok)
        fprintf(g, "plot 'fig56_paper_lines.csv' every ::1 using ((abs($2 - 1) < 1e-6 && abs($3 - 0.02) < 1e-9) ? 1/$1 : NaN):6:7 "
                   "with yerrorbars pt 7 title 'DEM', %.9g * x with lines dt 2 lw 2 title 'a_z = %.3g', %.9g * x with lines dt 3 lw 2 "
                   "lc rgb 'red' title 'paper a_z = 1'\n",
                v[IDM_PROTOCOL_AZ_FIG6B].value * p->gravity * 0.02, v[IDM_PROTOCOL_AZ_FIG6B].value, p->gravity * 0.02);
    else
        fputs(no_data, g);
    fprintf(g, "set title 'Fig. 6c (paper protocol): F_z/(m g) against {/Symbol r}_g/{/Symbol r}, d = 20 mm, z = 30 mm' enhanced\n"
               "set xlabel '{/Symbol r}_g/{/Symbol r}'\nset ylabel 'F_z/(m g)'\nset xrange [0:*]\nset yrange [0:*]\n");
    if (v[IDM_PROTOCOL_AZ_FIG6C].ok)
        fprintf(g, "plot 'fig56_paper_lines.csv' every ::1 using ((abs($1 - 0.02) < 1e-8 && abs($3 - 0.03) < 1e-9) ? 1/$2 : NaN):($6/%.9g):($7/%.9g) "
                   "with yerrorbars pt 7 title 'DEM', %.9g * x with lines dt 2 lw 2 title 'a_z = %.3g', %.9g * x with lines dt 3 lw 2 "
                   "lc rgb 'red' title 'paper a_z = 1'\n",
                p->gravity, p->gravity, v[IDM_PROTOCOL_AZ_FIG6C].value * 0.03 / d20, v[IDM_PROTOCOL_AZ_FIG6C].value, 0.03 / d20);
    else
        fputs(no_data, g);
    fprintf(g, "unset multiplot\n");
    return idm__close(g, dir, "fig6_paper.gp");
}

static idm_status idm__fig7(const idm_run_set *set, const idm_analysis *a, const char *dir)
{
    idm_status st = IDM_OK;
    FILE *f = idm__open(dir, "fig7.csv", &st);
    if (!f)
        return st;
    fprintf(f, "v_i_over_V,t_s_over_tau_z,d,rho_ratio,v_i,t_s,t_99_over_tau_z,run\n");
    double umax = 10;
    for (int i = 0; i < set->n; i++) {
        const idm_run *r = &set->runs[i];
        fprintf(f, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,", a->v_i_over_V[i], a->t_s_over_tau_z[i], r->d, r->rho_ratio,
                r->v_i, r->t_s, a->t_99_over_tau_z[i]);
        idm__csv_name(f, r->name);
        fputc('\n', f);
        if (a->v_i_over_V[i] * 1.1 > umax)
            umax = a->v_i_over_V[i] * 1.1;
    }
    if ((st = idm__close(f, dir, "fig7.csv")) != IDM_OK)
        return st;
    /* the master curve of eq. (4.2): in units of (rho d / rho_g, tau_z, V) it depends on v_i/V only */
    f = idm__open(dir, "fig7_model.csv", &st);
    if (!f)
        return st;
    fprintf(f, "v_i_over_V,t_s_over_tau_z_paper,t_s_over_tau_z_fitted,t_99_over_tau_z_paper\n");
    const bool fitted = a->check_fitted.ok;
    for (int k = 0; k <= 400; k++) {
        double u = umax * k / 400.0;
        idm_model mp = {1.0, 1.0, 1.0, IDM_MODEL_A_Z_PAPER, IDM_MODEL_A_V_PAPER};
        idm_model mf = {1.0, 1.0, 1.0, a->check_fitted.a_z, a->check_fitted.a_v};
        idm_model_result rp, rf;
        double tp = idm_model_solve(&mp, u, &rp) == IDM_OK ? rp.t_s : NAN;
        double tf = fitted && idm_model_solve(&mf, u, &rf) == IDM_OK ? rf.t_s : NAN;
        double t99 = NAN;
        if (isfinite(tp) && idm_model_time_to_depth(&mp, u, IDM_ANALYSIS_SETTLE_FRACTION * rp.delta, &t99) != IDM_OK)
            t99 = NAN;
        fprintf(f, "%.9g,%.9g,", u, tp);
        if (isfinite(tf))
            fprintf(f, "%.9g,", tf);
        else
            fprintf(f, "nan,");
        fprintf(f, "%.9g\n", t99);
    }
    if ((st = idm__close(f, dir, "fig7_model.csv")) != IDM_OK)
        return st;
    FILE *g = idm__open(dir, "fig7.gp", &st);
    if (!g)
        return st;
    idm__gp_header(g, "fig7.png", "Fig. 7: stopping time master curve");
    fprintf(g, "set xlabel 'v_i/V'\nset ylabel 't_s/{/Symbol t}_z'\nset key bottom left\nset yrange [0:*]\n"
               "set cblabel '{/Symbol r}/{/Symbol r}_g'\nset logscale cb\nset palette rgb 33,13,10\n"
               "set multiplot\n");
    idm__cb_range(g, set);
    fprintf(g, "set arrow 1 from %.9g, graph 0 to %.9g, graph 1 nohead dt 3 lc rgb 'gray40'\n", a->options.plateau_onset,
            a->options.plateau_onset);
    fprintf(g, "plot %s'fig7_model.csv' every ::1 using 1:2 with lines lw 2 lc rgb 'black' title 'eq. (4.2), a_z = 1, a_v = 0.8'",
            set->n > 0 ? "'fig7.csv' every ::1 using 1:2:4 with points pt 7 ps 1.2 lc palette title 'DEM, t_s', \\\n     "
                         : "");
    if (a->settle_runs > 0)
        fprintf(g, ", \\\n     'fig7.csv' every ::1 using 1:7:4 with points pt 6 ps 1.2 lc palette "
                   "title 'DEM, t_{99} (depth at 0.99 {/Symbol d})', \\\n     'fig7_model.csv' every ::1 using 1:4 "
                   "with lines dt 3 lw 2 lc rgb 'black' title 'eq. (4.2), a_z = 1, a_v = 0.8: t_{99}'");
    if (fitted)
        fprintf(g, ", \\\n     'fig7_model.csv' every ::1 using 1:3 with lines dt 2 lw 2 lc rgb 'red' "
                   "title sprintf('eq. (4.2), fitted a_z = %%.3g, a_v = %%.3g', %.9g, %.9g)",
                a->check_fitted.a_z, a->check_fitted.a_v);
    if (a->ts_plateau.ok)
        fprintf(g, ", \\\n     (x > %.9g ? %.9g : NaN) with lines dt 4 lw 2 lc rgb 'gray30' "
                   "title sprintf('plateau %%.3f', %.9g)",
                a->options.plateau_onset, a->ts_plateau.value, a->ts_plateau.value);
    const idm_plateau_start *h = &a->ts_start;
    if (h->onset.ok)
        fprintf(g, ", \\\n     (x >= %.9g ? %.9g : %.9g * (x / %.9g)**%.9g) with lines dt 1 lw 1 lc rgb 'gray50' "
                   "title sprintf('hinge fit to t_s: plateau from v_i/V = %%.2g', %.9g)",
                h->onset.value, h->plateau, h->plateau, h->onset.value, h->slope, h->onset.value);
    fprintf(g, "\n");
    /* inset: t_s against v_i */
    fprintf(g, "unset arrow 1\nunset title\nset origin 0.45, 0.42\nset size 0.42, 0.36\nset xlabel 'v_i (m/s)'\n"
               "set ylabel 't_s (ms)'\nunset colorbox\nset key off\nset yrange [0:*]\nset object 1 rectangle from "
               "graph 0,0 to graph 1,1 behind fc rgb 'white' fs solid\n"
               "set offsets graph 0.05, graph 0.08, graph 0.08, 0\n"); /* the fastest point inside the frame */
    if (set->n > 0)
        fprintf(g, "plot 'fig7.csv' every ::1 using 5:($6*1e3):4 with points pt 7 ps 0.8 lc palette notitle\n");
    fprintf(g, "unset multiplot\n");
    return idm__close(g, dir, "fig7.gp");
}

/* Fig. 7b (not a figure of the paper): delta/(rho d/rho_g) against v_i/V,
 * on which eq. (4.2) is one curve per (a_z, a_v). */
static idm_status idm__fig7b(const idm_run_set *set, const idm_analysis *a, const char *dir)
{
    idm_status st = IDM_OK;
    FILE *f = idm__open(dir, "fig7b.csv", &st);
    if (!f)
        return st;
    fprintf(f, "v_i_over_V,delta_over_Rd,d,rho_ratio,run\n");
    double umax = 1;
    for (int i = 0; i < set->n; i++) {
        const idm_run *r = &set->runs[i];
        fprintf(f, "%.9g,%.9g,%.9g,%.9g,", a->v_i_over_V[i], r->delta / (r->rho_ratio * r->d), r->d, r->rho_ratio);
        idm__csv_name(f, r->name);
        fputc('\n', f);
        if (a->v_i_over_V[i] * 1.1 > umax)
            umax = a->v_i_over_V[i] * 1.1;
    }
    if ((st = idm__close(f, dir, "fig7b.csv")) != IDM_OK)
        return st;
    f = idm__open(dir, "fig7b_model.csv", &st);
    if (!f)
        return st;
    fprintf(f, "v_i_over_V,delta_over_Rd_paper,delta_over_Rd_forces,delta_over_Rd_depths\n");
    const idm_model_check *c[3] = {&a->check_paper, &a->check_fitted, &a->check_depth};
    for (int k = 0; k <= 200; k++) {
        const double u = umax * k / 200.0;
        fprintf(f, "%.9g", u);
        for (int q = 0; q < 3; q++) {
            const idm_model m = {1.0, 1.0, 1.0, c[q]->a_z, c[q]->a_v};
            idm_model_result res;
            const bool ok = c[q]->ok && idm_model_solve(&m, u, &res) == IDM_OK;
            fprintf(f, ",%.9g", ok ? res.delta : NAN);
        }
        fputc('\n', f);
    }
    if ((st = idm__close(f, dir, "fig7b_model.csv")) != IDM_OK)
        return st;
    FILE *g = idm__open(dir, "fig7b.gp", &st);
    if (!g)
        return st;
    idm__gp_header(g, "fig7b.png", "Fig. 7b: depth over rho d/rho_g against v_i/V, with eq. (4.2)");
    fprintf(g, "set xlabel 'v_i/V'\nset ylabel '{/Symbol d} {/Symbol r}_g/({/Symbol r} d)'\nset yrange [0:*]\n"
               "set key bottom right\n"
               "set cblabel '{/Symbol r}/{/Symbol r}_g'\nset logscale cb\nset palette rgb 33,13,10\n");
    idm__cb_range(g, set);
    fprintf(g, "plot 'fig7b_model.csv' every ::1 using 1:2 with lines lw 2 lc rgb 'black' title 'eq. (4.2), a_z = 1, "
               "a_v = 0.8 (paper)'");
    if (c[1]->ok)
        fprintf(g, ", \\\n     'fig7b_model.csv' every ::1 using 1:3 with lines dt 2 lw 2 lc rgb 'red' "
                   "title sprintf('eq. (4.2), from the forces: a_z = %%.3g, a_v = %%.3g', %.9g, %.9g)",
                c[1]->a_z, c[1]->a_v);
    if (c[2]->ok)
        fprintf(g, ", \\\n     'fig7b_model.csv' every ::1 using 1:4 with lines dt 4 lw 2 lc rgb 'blue' "
                   "title sprintf('eq. (4.2), fitted to the depths: a_z = %%.3g, a_v = %%.3g', %.9g, %.9g)",
                c[2]->a_z, c[2]->a_v);
    if (set->n > 0)
        fprintf(g, ", \\\n     'fig7b.csv' every ::1 using 1:2:4 with points pt 7 ps 1.2 lc palette title 'DEM'");
    fprintf(g, "\n");
    return idm__close(g, dir, "fig7b.gp");
}

int idm_analysis_figure_names(const idm_analysis *a, const char *const **names)
{
    static const char *const figs[] = {"fig1", "fig2", "fig2b", "fig3", "fig4", "fig5", "fig6", "fig7", "fig7b",
                                       "fig4_paper", "fig5_paper", "fig6_paper"};
    *names = figs;
    return (int)(sizeof figs / sizeof figs[0]) - (a->protocol ? 0 : 3);
}

idm_status idm_analysis_write_figures(const idm_run_set *set, const idm_analysis *a, const char *outdir, FILE *log)
{
    idm_status st = idm__make_dir(outdir, true);
    if (st != IDM_OK)
        return st;
    if ((st = idm__fig1(set, a, outdir)) != IDM_OK || (st = idm__fig23(set, a, outdir)) != IDM_OK ||
        (st = idm__fig2b(set, a, outdir)) != IDM_OK || (st = idm__fig456(set, a, outdir)) != IDM_OK ||
        (st = idm__fig7(set, a, outdir)) != IDM_OK || (st = idm__fig7b(set, a, outdir)) != IDM_OK ||
        (a->protocol && (st = idm__fig_paper(a, outdir)) != IDM_OK))
        return st;
    char *json = idm_analysis_json(set, a);
    if (!json)
        return idm_fail(IDM_ERR_MEMORY, "no memory for the JSON report");
    FILE *f = idm__open(outdir, "analysis.json", &st);
    if (!f) {
        free(json);
        return st;
    }
    fputs(json, f);
    fputc('\n', f);
    free(json);
    if ((st = idm__close(f, outdir, "analysis.json")) != IDM_OK)
        return st;
    if (log)
        fprintf(log, "impactdem analyze: wrote fig1..fig7, fig2b and fig7b .csv and .gp and analysis.json in %s\n", outdir);
    return IDM_OK;
}
