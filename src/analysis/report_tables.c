/* The sections of REPORT.md (report_parts.h): the paper-protocol table,
 * the checks of eq. (4.2), the rise, the settling time, the side study, the
 * binaries that made the runs, the configuration. */
#include "analysis/report_parts.h"

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/fail.h"
#include "core/input_file.h"
#include "impactdem/fit.h"
#include "impactdem/model.h"
#include "impactdem/paper_protocol.h"
#include "impactdem/version.h"
#include "io/io_internal.h"
#include "util/median.h"


/* The grid's fits without the runs planned above v_i/V = 6 (the fig. 4
 * series, v_i/V 7-15 at d = 20 d_g, rho_g): the fits of eq. (2.1) move
 * with the range of H/d they cover, and the reports before that series
 * were made over v_i/V <= 6. Both are given; nothing is dropped. */
void idm__report_without_fast(FILE *f, const char *dir, double lo, double hi, const idm_analysis *ma)
{
    enum { GRID_MAX = 6 };
    char runs_dir[4200];
    snprintf(runs_dir, sizeof runs_dir, "%s/runs", dir);
    idm_run_set set, outside, fast;
    if (idm_runs_load(runs_dir, &set) != IDM_OK)
        return;
    idm_analysis a;
    bool ok = idm_runs_split_by_size(&set, lo, hi, &outside) == IDM_OK;
    if (ok) {
        idm_runs_free(&outside);
        ok = idm_runs_split_by_speed(&set, GRID_MAX, &fast) == IDM_OK;
    }
    if (ok && fast.n == 0) {
        idm_runs_free(&fast);
        idm_runs_free(&set);
        return;
    }
    idm_analysis_options o;
    idm_analysis_options_default(&o);
    ok = ok && idm_analysis_run(&set, &o, &a) == IDM_OK;
    if (ok) {
        fprintf(f, "\nThe %d runs planned above v_i/V = %d (the fig. 4 series) enter every fit above. Without them "
                   "(%d runs, the grid of v_i/V 0.3-%d):\n\n| quantity | every run | v_i/V <= %d |\n|---|---|---|\n",
                fast.n, GRID_MAX, set.n, GRID_MAX, GRID_MAX);
        const struct {
            const char *name;
            const idm_estimate *all, *grid;
        } rows[] = {{"alpha (fig. 2)", &ma->alpha, &a.alpha},
                    {"beta (fig. 3)", &ma->beta, &a.beta},
                    {"A, joint fit", &ma->A, &a.A},
                    {"alpha, joint fit", &ma->alpha_joint, &a.alpha_joint},
                    {"beta, joint fit", &ma->beta_joint, &a.beta_joint},
                    {"kappa", &ma->size_kappa, &a.size_kappa},
                    {"a_z", &ma->a_z, &a.a_z},
                    {"a_v", &ma->a_v, &a.a_v},
                    {"t_s/tau_z plateau", &ma->ts_plateau, &a.ts_plateau}};
        for (size_t k = 0; k < sizeof rows / sizeof rows[0]; k++) {
            char x[64] = "not determined", y[64] = "not determined";
            if (rows[k].all->ok)
                snprintf(x, sizeof x, "%.3g ± %.2g (%d)", rows[k].all->value, rows[k].all->se, rows[k].all->n);
            if (rows[k].grid->ok)
                snprintf(y, sizeof y, "%.3g ± %.2g (%d)", rows[k].grid->value, rows[k].grid->se, rows[k].grid->n);
            fprintf(f, "| %s | %s | %s |\n", rows[k].name, x, y);
        }
        idm_analysis_free(&a);
    }
    idm_runs_free(&fast);
    idm_runs_free(&set);
}

/* One row of the paper-protocol table: today's definition beside the
 * paper's protocol, each with its errors. */
static void put_protocol_row(FILE *f, const char *quantity, const char *figure, const char *paper,
                             const idm_estimate *today, const char *today_note, const idm_protocol_value *v,
                             double scale, double today_scale)
{
    char t[96] = "–", pr[200];
    if (today && today->ok)
        snprintf(t, sizeof t, "%.3g ± %.2g (n = %d%s%s)", today_scale * today->value, today_scale * today->se, today->n,
                 today_note ? ", " : "", today_note ? today_note : "");
    else if (today)
        snprintf(t, sizeof t, "not determined");
    if (v->ok)
        snprintf(pr, sizeof pr, "**%.3g** ± %.2g (fit ± %.2g; %d points, %d runs)", scale * v->value,
                 scale * v->se_boot, scale * v->se_fit, v->n, v->runs);
    else
        snprintf(pr, sizeof pr, "not determined: %s", v->reason);
    fprintf(f, "| %s | %s | %s | %s | %s |\n", quantity, figure, paper, t, pr);
}

/* figs. 4-7 by the paper's protocols beside today's definitions (issue of
 * fidelity; docs/analysis.md "The paper's protocols") */
void idm__report_protocol(FILE *f, const idm_analysis *ma)
{
    const idm_paper_protocol *p = ma->protocol;
    if (!p)
        return;
    const idm_protocol_value *v = p->value;
    fprintf(f, "## Figs. 4-7 by the paper's protocols\n\n");
    fprintf(f, "The rows above use this project's definitions, fixed before the runs: the force decomposition at "
               "depths that scale with d (1, 1.5, 2 d), every group pooled. The paper reads each figure at fixed "
               "depths in millimetres for one projectile or one density (the captions of its figs. 4-6); here "
               "each quantity is also measured that way, beside today's value, never instead of it. Errors: the "
               "first is a bootstrap over runs (%d replicates; a run drawn twice brings all of its points twice, "
               "so points that share runs are not counted as independent), the second that of the value's own "
               "fit. One weighting throughout: every point counts once. %d runs (%d of them with a first stop, "
               "%d with z(0) recorded or kept in their trajectory), and %d runs of the same impacts again with "
               "their series kept (`fixed_depth/`), used only for force points at depths no grid run of that "
               "impact has.\n\n",
            p->options.bootstrap, p->runs, p->runs_with_first_stop, p->runs_with_contact, p->extra_runs);
    fprintf(f, "| quantity | figure | paper | today's definition | by the paper's protocol |\n|---|---|---|---|---|\n");
    /* today's d_1 of the d = 20 d_g, rho_g group (mean over 1-2 d) */
    const idm_estimate *d20 = NULL;
    double d20_d = NAN;
    for (int g = 0; g < ma->n_groups; g++)
        if (fabs(ma->groups[g].d - 0.02) < 1e-9 && fabs(ma->groups[g].rho_ratio - 1) < 1e-6) {
            d20 = &ma->groups[g].d1_over_d;
            d20_d = ma->groups[g].d;
        }
    put_protocol_row(f, "d_1 (mm), d = 20 d_g, rho_g", "4, 5a", "36.4", d20, "z = 1-2 d", &v[IDM_PROTOCOL_D1_FIG5A],
                     1e3, 1e3 * d20_d);
    put_protocol_row(f, "d_1/d, d = 20 d_g, rho_g", "4, 5a", "1.82", d20, "z = 1-2 d", &v[IDM_PROTOCOL_D1_OVER_D_FIG5A],
                     1, 1);
    put_protocol_row(f, "c of d_1 = c d, rho_g", "5b", "≈ 1.3", &ma->d1_over_d, "group means over 1-2 d",
                     &v[IDM_PROTOCOL_C_FIG5B], 1, 1);
    const idm_estimate c5c = idm__paper_d1_slope(ma);
    put_protocol_row(f, "c of d_1/d = c rho/rho_g", "5c", "≈ 1.2", &c5c, "every group, means over 1-2 d",
                     &v[IDM_PROTOCOL_C_FIG5C], 1, 1);
    put_protocol_row(f, "a_v from fig. 5a (rho d/(rho_g d_1))", "5a", "0.8 ± 0.1", &ma->a_v, "all (group, depth) fits",
                     &v[IDM_PROTOCOL_AV_FIG5A], 1, 1);
    put_protocol_row(f, "a_v from fig. 5b (1/c)", "5b", "0.8 ± 0.1", NULL, NULL, &v[IDM_PROTOCOL_AV_FIG5B], 1, 1);
    put_protocol_row(f, "a_v from fig. 5c (1/c)", "5c", "0.8 ± 0.1", NULL, NULL, &v[IDM_PROTOCOL_AV_FIG5C], 1, 1);
    put_protocol_row(f, "a_z, F_z/m against z with a free intercept, d = 20 d_g, rho_g", "6a", "1 ± 0.1", &ma->a_z,
                     "through 0, all (group, depth) fits", &v[IDM_PROTOCOL_AZ_FIG6A], 1, 1);
    put_protocol_row(f, "its intercept F_z/m at z = 0 (m/s²)", "6a", "–", NULL, NULL, &v[IDM_PROTOCOL_FZ0_FIG6A], 1, 1);
    put_protocol_row(f, "a_z, the same line through 0", "6a", "1 ± 0.1", NULL, NULL, &v[IDM_PROTOCOL_AZ_FIG6A_ORIGIN], 1, 1);
    put_protocol_row(f, "a_z from F_z/m against 1/d, rho_g, z = 20 mm", "6b", "1 ± 0.1", NULL, NULL,
                     &v[IDM_PROTOCOL_AZ_FIG6B], 1, 1);
    put_protocol_row(f, "a_z from F_z/(m g) against rho_g/rho, d = 20 d_g, z = 30 mm", "6c", "1 ± 0.1", NULL, NULL,
                     &v[IDM_PROTOCOL_AZ_FIG6C], 1, 1);
    put_protocol_row(f, "t_s/tau_z plateau", "7", "≈ 1.7", &ma->ts_plateau, "realised v_i/V > 2",
                     &v[IDM_PROTOCOL_PLATEAU], 1, 1);
    put_protocol_row(f, "the first stop (first v <= 0) over tau_z, the same runs", "7", "–", &ma->first_stop_plateau,
                     "realised v_i/V > 2", &v[IDM_PROTOCOL_FIRST_STOP_PLATEAU], 1, 1);
    put_protocol_row(f, "where the plateau starts, v_i/V (hinge)", "7", "≈ 2", &ma->ts_start.onset, "on t_s",
                     &v[IDM_PROTOCOL_FIRST_STOP_ONSET], 1, 1);
    put_protocol_row(f, "the plateau's trend: t_s/tau_z ∝ (d/d_g)^kappa_t", "7", "–", NULL, NULL,
                     &v[IDM_PROTOCOL_PLATEAU_KAPPA], 1, 1);
    put_protocol_row(f, "... and ∝ (rho/rho_g)^beta_t", "7", "–", NULL, NULL, &v[IDM_PROTOCOL_PLATEAU_BETA], 1, 1);
    put_protocol_row(f, "kappa of the size fit, the runs with z(0)", "2b", "0 (collapse)", &ma->size_kappa, "every run",
                     &v[IDM_PROTOCOL_KAPPA], 1, 1);
    put_protocol_row(f, "kappa with delta - z(0), the depth below the first contact", "2b", "0 (collapse)", NULL, NULL,
                     &v[IDM_PROTOCOL_KAPPA_CONTACT], 1, 1);
    fprintf(f, "\nSelections. Today's plateau takes the runs whose realised v_i/V exceeds 2, so runs planned at "
               "exactly 2 (realised at 2.0001-2.0006) enter; the paper's protocol takes the runs planned above 2 "
               "(by more than 1 %%). The first stop is the first series row with v <= 0, interpolated to v = 0 (from "
               "the trajectory kept in force_points.json, ~400 rows, where the series is gone): without friction a "
               "heavy projectile can creep on after it, and t_s, the time of the maximum depth, moves with that creep.\n\n");
    if (p->model_runs > 0)
        fprintf(f, "Eq. (4.2) with the paper's a_z = 1, a_v = 0.8 against the %d runs with a first stop: median "
                   "relative error %+.1f %% against the first stop (%.0f %% of runs within 20 %%), %+.1f %% against t_s "
                   "(%.0f %% within 20 %%).\n\n",
                p->model_runs, 100 * p->model_first_stop_median, 100 * p->model_first_stop_within,
                100 * p->model_t_s_median, 100 * p->model_t_s_within);
    fprintf(f, "The paper disagrees with itself on d_1: figs. 4 and 5a give d_1 = 36.4 mm at d = 20 d_g (1.82 d), "
               "fig. 5b gives 1.3 d (at z = 20 mm) and fig. 5c 1.2 d at rho_g (z = 30 mm). Each row above is "
               "compared with the figure it belongs to.\n\n");
    fprintf(f, "The plateau per (d, rho/rho_g), runs planned above v_i/V = 2 (mean ± sd/√n):\n\n"
               "| d (mm) | rho/rho_g | runs | t_s/tau_z |\n|---|---|---|---|\n");
    for (int k = 0; k < p->n_plateaus; k++) {
        const idm_protocol_group_plateau *g = &p->plateaus[k];
        if (isfinite(g->se))
            fprintf(f, "| %g | %g | %d | %.3f ± %.3f |\n", 1e3 * g->d, g->rho_ratio, g->runs, g->mean, g->se);
        else
            fprintf(f, "| %g | %g | %d | %.3f |\n", 1e3 * g->d, g->rho_ratio, g->runs, g->mean);
    }
    fprintf(f, "\nThe lines behind figs. 4-6 (`fig4_paper.png`, `fig5_paper.png`, `fig6_paper.png`):\n\n"
               "| d (mm) | rho/rho_g | z (mm) | runs | F_z/m (m/s²) | d_1 (mm) |\n|---|---|---|---|---|---|\n");
    for (int k = 0; k < p->n_lines; k++) {
        const idm_protocol_line *l = &p->lines[k];
        if (!l->ok)
            fprintf(f, "| %g | %g | %g | %d | too few runs | |\n", 1e3 * l->d, l->rho_ratio, 1e3 * l->depth, l->runs);
        else if (isfinite(l->d1))
            fprintf(f, "| %g | %g | %g | %d | %.3g ± %.2g | %.3g ± %.2g |\n", 1e3 * l->d, l->rho_ratio, 1e3 * l->depth,
                    l->runs, l->fz_over_m, l->fz_over_m_se, 1e3 * l->d1, 1e3 * l->d1_se);
        else
            fprintf(f, "| %g | %g | %g | %d | %.3g ± %.2g | slope <= 0 |\n", 1e3 * l->d, l->rho_ratio, 1e3 * l->depth,
                    l->runs, l->fz_over_m, l->fz_over_m_se);
    }
    if (p->n_lines == 0)
        fprintf(f, "| (none: no run of the groups of figs. 4-6 reaches their fixed depths) | | | | | |\n");
    fprintf(f, "\n");
}

/* A model check as an estimate-like row: the largest |relative error|. */
void idm__report_check_row(FILE *f, const char *quantity, const char *paper, const idm_model_check *c, bool t_s,
                          double tol)
{
    if (!c->ok || c->n == 0) {
        fprintf(f, "| %s | %s | null | – | – | %d | not determined: %s |\n", quantity, paper, c->n, c->reason);
        return;
    }
    double mx = t_s ? c->t_s_max_abs : c->delta_max_abs, within = t_s ? c->t_s_within : c->delta_within;
    double med = t_s ? c->t_s_median_abs : c->delta_median_abs;
    fprintf(f, "| %s | %s | max %.0f %%, median %.0f %%, %.0f %% of runs within | – | – | %d | %s |\n", quantity, paper,
            100 * mx, 100 * med, 100 * within, c->n, mx <= tol ? "yes" : "no");
}

/* The paper on fig. 1: "a small rise of the sphere, of typically a few
 * percent of the total penetration, is observed at the end of most of the
 * runs". Read as: more than half of the runs rise by at least 1 % of delta,
 * and the median rise of those is 1-10 % of delta (docs/analysis.md). */
void idm__report_rise_row(FILE *f, const idm_analysis *a)
{
    const char *q = "rise at the end, \"typically a few percent of the total penetration\" in \"most of the runs\" "
                    "(fig. 1)";
    if (a->rising_runs == 0) {
        fprintf(f, "| %s | most runs, a few %% of delta | %d of %d runs rise by >= %g %% of delta | – | – | %d | %s |\n", q,
                a->rising_runs, a->rise_runs, 100 * IDM_ANALYSIS_RISE_THRESHOLD, a->rise_runs,
                a->rise_runs ? "no" : "not determined: no run");
        return;
    }
    const bool most = a->rising_share > 0.5, few = a->rise_median >= 0.01 && a->rise_median < 0.1;
    fprintf(f, "| %s | most runs, a few %% of delta | %d of %d runs (%.0f %%) rise by >= %g %% of delta; median rise "
               "%.1f %% of delta over them | share %.2g | – | %d | %s |\n",
            q, a->rising_runs, a->rise_runs, 100 * a->rising_share, 100 * IDM_ANALYSIS_RISE_THRESHOLD,
            100 * a->rise_median, a->rising_share_se, a->rise_runs, most && few ? "yes" : "no");
}

/* The rise at the end per density ratio: the paper saw "a few percent";
 * whether a projectile lighter than the bed it displaces floats back is
 * what this table shows. */
void idm__report_rise_by_density(FILE *f, const idm_run_set *set, const idm_analysis *a)
{
    double R[32];
    int nR = 0;
    for (int i = 0; i < set->n && nR < 32; i++) {
        bool seen = false;
        for (int k = 0; k < nR; k++)
            seen |= fabs(R[k] - set->runs[i].rho_ratio) <= 1e-9 * R[k];
        if (!seen)
            R[nR++] = set->runs[i].rho_ratio;
    }
    qsort(R, (size_t)nR, sizeof *R, idm__cmp_double);
    double *q = malloc((size_t)(set->n ? set->n : 1) * sizeof *q);
    if (!q || nR == 0) {
        free(q);
        return;
    }
    fprintf(f, "## The rise at the end, by density ratio\n\n");
    fprintf(f, "The rise is delta minus the depth at the stop, over delta (the row of the table above counts runs that "
               "rise by >= %g %%). Per density ratio:\n\n| rho/rho_g | runs | rising | median rise | largest rise "
               "(its v_i/V) |\n|---|---|---|---|---|\n",
            100 * IDM_ANALYSIS_RISE_THRESHOLD);
    for (int k = 0; k < nR; k++) {
        int n = 0, rising = 0;
        double big = -1, big_u = NAN;
        for (int i = 0; i < set->n; i++) {
            const idm_run *r = &set->runs[i];
            if (!(fabs(r->rho_ratio - R[k]) <= 1e-9 * R[k]) || !(r->delta > 0))
                continue;
            const double x = r->rise / r->delta;
            q[n++] = x;
            rising += x >= IDM_ANALYSIS_RISE_THRESHOLD;
            if (x > big) {
                big = x;
                big_u = a->v_i_over_V[i];
            }
        }
        if (n == 0)
            continue;
        fprintf(f, "| %g | %d | %d | %.1f %% | %.1f %% (%.2g) |\n", R[k], n, rising, 100 * idm__median(q, n), 100 * big,
                big_u);
    }
    fprintf(f, "\n");
    free(q);
}

/* Eq. (4.2) with its coefficients from the forces, from the paper and
 * fitted to the depths, each against every run's delta, t_s and t_99. */
void idm__report_depth_fit(FILE *f, const idm_analysis *a)
{
    fprintf(f, "## Eq. (4.2) fitted to the depths\n\n");
    if (!a->a_z_depth.ok) {
        fprintf(f, "Not determined: %s.\n\n", a->a_z_depth.reason);
        return;
    }
    fprintf(f, "The a_z, a_v of the table above come from the forces (figs. 4-6). Fitted instead to the runs' depths "
               "(least squares on ln delta over the %d runs, eq. (4.2) solved for each; docs/analysis.md) they are "
               "a_z = %.3g ± %.2g (bed jackknife %.2g) and a_v = %.3g ± %.2g (%.2g), and the solutions then give "
               "every delta to an rms %.1f %%. How each pair of coefficients does on the three things a run gives:\n\n",
            a->a_z_depth.n, a->a_z_depth.value, a->a_z_depth.se, a->a_z_depth.se_jackknife, a->a_v_depth.value,
            a->a_v_depth.se, a->a_v_depth.se_jackknife, 100 * a->depth_fit_rms);
    fprintf(f, "| eq. (4.2) with | a_z | a_v | delta within 50 %% (median abs. error) | t_s within 20 %% (median) | "
               "t_99 within 20 %% (median; runs) |\n|---|---|---|---|---|---|\n");
    const idm_model_check *c[3] = {&a->check_paper, &a->check_fitted, &a->check_depth};
    const char *label[3] = {"the paper's coefficients", "the coefficients from the forces", "the coefficients fitted to the depths"};
    for (int k = 0; k < 3; k++) {
        if (!c[k]->ok) {
            fprintf(f, "| %s | – | – | not determined: %s | | |\n", label[k], c[k]->reason);
            continue;
        }
        fprintf(f, "| %s | %.3g | %.3g | %.0f %% of runs (%.0f %%) | %.0f %% (%.0f %%) | ", label[k], c[k]->a_z, c[k]->a_v,
                100 * c[k]->delta_within, 100 * c[k]->delta_median_abs, 100 * c[k]->t_s_within, 100 * c[k]->t_s_median_abs);
        if (c[k]->n_t99 > 0)
            fprintf(f, "%.0f %% (%.0f %%; %d) |\n", 100 * c[k]->t_99_within, 100 * c[k]->t_99_median_abs, c[k]->n_t99);
        else
            fprintf(f, "– |\n");
    }
    const idm_model_check *dc = &a->check_depth, *pc = &a->check_paper;
    fprintf(f, "\nWith the coefficients fitted to the depths the signed median error of t_s is %+.0f %%; with the "
               "paper's, that of delta is %+.0f %% (fig. 7b: delta/(rho d/rho_g) against v_i/V with the three curves).",
            100 * dc->t_s_median, 100 * pc->delta_median);
    if (dc->ok && pc->ok && fabs(dc->t_s_median) > a->options.ts_tolerance &&
        fabs(pc->delta_median) > a->options.delta_tolerance)
        fprintf(f, " The pair that gives the depths misses the times by more than the paper's 20 %%, and the one that "
                   "gives the times misses the depths by more than its 50 %%: with constant a_z and a_v, eq. (4.2) "
                   "does not hold the depth and the time of these runs at once.");
    fprintf(f, "\n\n");
}

/* t_s (the time of the maximum depth) against the settling time t_99. */
void idm__report_settling(FILE *f, const idm_analysis *a)
{
    fprintf(f, "## Stopping time: t_s and the settling time t_99\n\n");
    fprintf(f, "t_s is the paper's: the time of the maximum depth. In a bed without friction the projectile can creep "
               "down by a few tenths of a percent of delta long after it has in effect stopped, and each such step "
               "moves t_s. The settling time t_99, when the depth first reaches %g %% of delta, does not see that "
               "creep (docs/analysis.md). ",
            100 * IDM_ANALYSIS_SETTLE_FRACTION);
    if (a->settle_runs == 0) {
        fprintf(f, "No run here has its z(t) (series.csv or the trajectory kept in force_points.json), so t_99 is not "
                   "measured.\n\n");
        return;
    }
    fprintf(f, "Over the %d of %d runs that have their z(t) (series.csv, or the ~400-row trajectory kept in "
               "force_points.json, which places t_99 to within one of its rows):\n\n",
            a->settle_runs, a->runs);
    fprintf(f, "| | v_i/V <= %g | v_i/V > %g |\n|---|---|---|\n", a->options.plateau_onset, a->options.plateau_onset);
    fprintf(f, "| (t_s - t_99)/tau_z, median | %.3g (%d runs) | %.3g (%d runs) |\n", a->settle_lag_low,
            a->settle_lag_n_low, a->settle_lag_high, a->settle_lag_n_high);
    if (a->check_paper.ok) /* eq. (4.2)'s own lag: the runs' lag beyond it is the creep */
        fprintf(f, "| the same for eq. (4.2) with a_z = 1, a_v = 0.8 at the same runs' d, rho, v_i | %.3g | %.3g |\n",
                a->model_lag_low, a->model_lag_high);
    if (a->t99_plateau.ok)
        fprintf(f, "| t_99/tau_z, mean ± stderr | | %.3g ± %.2g (%d runs) |\n", a->t99_plateau.value, a->t99_plateau.se,
                a->t99_plateau.n);
    const idm_model_check *c[2] = {&a->check_paper, &a->check_fitted};
    const char *label[2] = {"a_z = 1, a_v = 0.8", "the fitted a_z, a_v"};
    fprintf(f, "\nEq. (4.2), its t_99 taken the same way (when the model reaches %g %% of its own delta), against the "
               "runs' t_99, beside the t_s rows of the table above:\n\n| eq. (4.2) with | runs | t_99 within %.0f %% | "
               "median abs. error | max abs. error |\n|---|---|---|---|---|\n",
            100 * IDM_ANALYSIS_SETTLE_FRACTION, 100 * a->options.ts_tolerance);
    for (int k = 0; k < 2; k++) {
        if (!c[k]->ok || c[k]->n_t99 == 0) {
            fprintf(f, "| %s | 0 | not determined | | |\n", label[k]);
            continue;
        }
        fprintf(f, "| %s (%.3g, %.3g) | %d | %.0f %% of runs | %.0f %% | %.0f %% |\n", label[k], c[k]->a_z, c[k]->a_v,
                c[k]->n_t99, 100 * c[k]->t_99_within, 100 * c[k]->t_99_median_abs, 100 * c[k]->t_99_max_abs);
    }
    /* where each plateau starts: the same hinge fit on either time */
    const idm_plateau_start *p[2] = {&a->ts_start, &a->t99_start};
    const char *time[2] = {"t_s", "t_99"};
    fprintf(f, "\nWhere the plateau starts (the paper: beyond v_i/V ≈ 2), measured on each time by the hinge "
               "ln(t/tau_z) = c + s min(ln(v_i/V) - ln x_on, 0) fitted in log-log over every run that has the time "
               "(least squares, x_on scanned; the interval is where the residual sum of squares is within one "
               "residual variance of its least, ~68 %%; docs/analysis.md):\n\n| time | runs | x_on | interval | "
               "bed jackknife | plateau of the hinge | slope below |\n|---|---|---|---|---|---|---|\n");
    for (int k = 0; k < 2; k++) {
        if (!p[k]->onset.ok) {
            fprintf(f, "| %s | %d | not determined (%s) | | | | |\n", time[k], p[k]->onset.n, p[k]->onset.reason);
            continue;
        }
        char jk[64] = "–";
        if (isfinite(p[k]->onset.se_jackknife))
            snprintf(jk, sizeof jk, "%.2g (%d beds)", p[k]->onset.se_jackknife, p[k]->onset.jackknife_beds);
        fprintf(f, "| %s | %d | %.3g | %.3g – %.3g%s | %s | %.3g | %.3g |\n", time[k], p[k]->onset.n, p[k]->onset.value,
                p[k]->lo, p[k]->hi, p[k]->at_edge ? " (cut by the scan: the design's speeds cannot place it further)" : "",
                jk, p[k]->plateau, p[k]->slope);
    }
    fprintf(f, "\n");
}

void idm__report_collapse(FILE *f, const char *model, const idm__collapse *c)
{
    fprintf(f, "| %s | %d |", model, c->n);
    if (c->ok)
        fprintf(f, " %.3g ± %.2g | %.3g |", c->alpha, c->alpha_se, c->scatter);
    else
        fprintf(f, " null (fewer than 3 runs) | null |");
    for (int j = 0; j < c->n_d; j++) {
        if (c->count[j] && isfinite(c->offset[j]))
            fprintf(f, " %.3g (%d runs)%s", exp(c->offset[j]), c->count[j], j + 1 < c->n_d ? ";" : "");
        else
            fprintf(f, " – (%d runs)%s", c->count[j], j + 1 < c->n_d ? ";" : "");
    }
    if (c->pairs)
        fprintf(f, " | %.3g (%d run%s; %.3g – %.3g) | %.3g |\n", c->separation, c->pairs, c->pairs == 1 ? "" : "s",
                c->separation_lo, c->separation_hi, c->separation_eq21);
    else if (c->n_d < 2)
        fprintf(f, " | null (a single d) | null |\n");
    else
        fprintf(f, " | null (no run of the largest d within 2 %% of the h/d range of the smallest) | null |\n");
}

/* Which binaries finished the runs: a campaign resumed across sessions is
 * made by several, and a reader should be able to tell which runs to remake
 * after a fix. */
void idm__report_commits(FILE *f, const idm_run_set *const *sets, int n_sets)
{
    enum { MAX_COMMITS = 24 };
    const char *name[MAX_COMMITS];
    int count[MAX_COMMITS], distinct = 0, unrecorded = 0, other = 0, total = 0, several = 0;
    for (int k = 0; k < n_sets; k++)
        for (int i = 0; i < sets[k]->n; i++) {
            const char *c = sets[k]->runs[i].program_commit;
            total++;
            several += sets[k]->runs[i].binaries > 1;
            if (!c[0]) {
                unrecorded++;
                continue;
            }
            int m = 0;
            while (m < distinct && strcmp(name[m], c) != 0)
                m++;
            if (m == distinct && distinct == MAX_COMMITS) {
                other++;
                continue;
            }
            if (m == distinct) {
                name[distinct] = c;
                count[distinct++] = 0;
            }
            count[m]++;
        }
    if (total == 0)
        return;
    fprintf(f, "Code: the %d finished runs were finished by ", total);
    for (int m = 0; m < distinct; m++)
        fprintf(f, "%s`%s` (%d)", m ? ", " : "source commit ", name[m], count[m]);
    if (other)
        fprintf(f, "%s%d by further commits", distinct ? ", " : "", other);
    if (unrecorded == total) /* no number before "by" when the sentence has one already */
        fprintf(f, "binaries from before summaries recorded their commit (program_version %s), all of them",
                IDM_VERSION_STRING);
    else if (unrecorded)
        fprintf(f, "; %d by binaries from before summaries recorded their commit (program_version %s)", unrecorded,
                IDM_VERSION_STRING);
    if (several) /* resumed by another binary than the one that started it (or than an unrecorded one) */
        fprintf(f, "; %d run%s made by more than one binary", several, several == 1 ? " was" : "s were");
    fprintf(f, "; each run's own is `program_commit` in its summary.json, and every binary that made it "
               "`program_commits` (docs/reliability.md).\n\n");
}

/* Number of runs of a set whose summary says it hit the time limit or the floor. */
void idm__report_count_stops(const idm_run_set *s, int *time_limit, int *floor_hits)
{
    *time_limit = *floor_hits = 0;
    for (int i = 0; i < s->n; i++) {
        char p[4200];
        snprintf(p, sizeof p, "%s/summary.json", s->runs[i].dir);
        char *t = NULL;
        cJSON *j = idm__input_read(p, "run summary", 16u << 20, &t, NULL) == IDM_OK ? cJSON_Parse(t) : NULL;
        free(t);
        if (!j)
            continue;
        cJSON *sr = cJSON_GetObjectItemCaseSensitive(j, "stop_reason");
        if (cJSON_IsString(sr) && strstr(sr->valuestring, "time limit"))
            (*time_limit)++;
        if (cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(j, "touched_floor")))
            (*floor_hits)++;
        cJSON_Delete(j);
    }
}

void idm__report_config(FILE *f, const idm_sweep_plan *plan)
{
    const idm_params *p = &plan->params;
    const double dg = p->material.grain_diameter;
    fprintf(f, "- Mass model: **%s**. ", idm_mass_model_name(p->mass.model));
    if (p->mass.model == IDM_MASS_SLAB)
        fprintf(f, "Every body (grains and projectile) is a disk of thickness t = slab_factor d_g = %.3g mm: "
                   "m = rho (pi d^2/4) t, so that a d_g grain has the mass of a d_g sphere (%.3g mg) and the "
                   "density ratio rho/rho_g is also the ratio of masses per unit area, the quantity a 2D "
                   "simulation feels.\n",
                1e3 * p->mass.slab_factor * dg, 1e6 * idm_params_grain_mass(p, dg));
    else
        fprintf(f, "Every body has the mass of a sphere, m = rho pi d^3/6.\n");
    fprintf(f, "- Contact: dissipative Hertz, normal only, no friction (F = k xi^{3/2} + gamma dxi/dt), k_ref = "
               "%.3g N/m^1.5 (%s), gamma = %g kg/s%s.\n",
            idm_params_k_ref(p), p->contact.k > 0 ? "given" : "k = (2/3) E* sqrt(2 d_g)", p->contact.gamma,
            p->contact.clamp_attraction ? ", total normal force clamped at >= 0" : "");
    fprintf(f, "- Integration: velocity Verlet, dt = %g s, g = %g m/s^2.\n", p->integration.dt, p->integration.gravity);
    fprintf(f, "- Beds: grains uniform in [%g, %g] d_g, d_g = %g mm, rho_g = %g kg/m^3, sedimented (docs/bed.md); "
               "width = max(%g d, %g m), height = max(delta_est + %g d, %g d) with delta_est from eq. (2.1) of the "
               "paper, in up to %d height tier%s per width (docs/sweeps.md); each run's `summary.json` names its "
               "bed.\n",
            p->bed.diameter_min, p->bed.diameter_max, 1e3 * dg, p->material.grain_density, plan->rules.width_factor,
            plan->rules.min_width, plan->rules.margin_factor, plan->rules.min_height_factor, plan->rules.height_tiers,
            plan->rules.height_tiers == 1 ? "" : "s");
    fprintf(f, "- Runs: the projectile starts %g d_g above the first grain below it at x0 with the speed gravity turns "
               "into v_i at contact; stop when the maximum depth has not changed for %g s and |v| < %g m/s, or at "
               "%g s after contact.\n\n",
            p->impact.gap, p->impact.stop_hold, p->impact.stop_speed, p->impact.max_time);
    fprintf(f, "Every parameter of the runs (the plan's engine configuration):\n\n| parameter | value |\n|---|---|\n");
    const char *sec, *key;
    char value[64];
    for (int i = 0; idm_params_entry(p, i, &sec, &key, value, sizeof value); i++) {
        if (strcmp(sec, "impact") == 0 && (strcmp(key, "diameter") == 0 || strcmp(key, "density_ratio") == 0 ||
                                          strcmp(key, "impact_speed") == 0 || strcmp(key, "x0") == 0))
            continue; /* set per run */
        if (strcmp(sec, "bed") == 0 && (strcmp(key, "width") == 0 || strcmp(key, "height") == 0 ||
                                       strcmp(key, "grains") == 0 || strcmp(key, "seed") == 0))
            continue;
        char *end;
        double v = strtod(value, &end);
        if (end != value && *end == '\0')
            fprintf(f, "| %s.%s | %.6g |\n", sec, key, v);
        else
            fprintf(f, "| %s.%s | %s |\n", sec, key, value);
    }
    fputc('\n', f);
}

/* side_study.gp: the side study's runs and their slab references in fig. 2's
 * axes and against h/d, beside eq. (2.1) at each model's effective density
 * ratio (the data: side_study.csv, written by measure_collapse). */
idm_status idm__report_side_figure(const char *dir, const double *ds, int nds)
{
    char path[4200], tmp[4300];
    snprintf(path, sizeof path, "%s/side_study.gp", dir);
    FILE *g;
    idm_status st = idm__temp_fopen(path, "gnuplot script", tmp, sizeof tmp, &g);
    if (st != IDM_OK)
        return st;
    fprintf(g, "# gnuplot script written by impactdem reproduce; run: gnuplot side_study.gp\n"
               "set terminal pngcairo size 1300,560 enhanced font ',11'\n"
               "set output 'side_study.png'\n"
               "set datafile separator ','\n"
               "models = 'slab sphere'\n"
               "ds = '");
    for (int j = 0; j < nds; j++)
        fprintf(g, "%s%.9g", j ? " " : "", 1e3 * ds[j]);
    fprintf(g, "'\n"
               "sel(m, k, col) = (strcol(1) eq word(models, m) && abs($2 - word(ds, k)) < 1e-6 * $2) ? column(col) : NaN\n"
               "set multiplot layout 1,2 title \"Side study, rho = rho_g: slab masses (open) and sphere masses (filled)\" noenhanced\n"
               "set logscale xy\nset grid\nset key top left box opaque\nset ylabel '{/Symbol d}/d'\n"
               "set xlabel 'H/d (fig. 2)'\n"
               "plot for [m=1:2] for [k=1:words(ds)] 'side_study.csv' every ::1 using (sel(m, k, 4)):5 "
               "with points pt (m == 1 ? 6 : 7) ps 1.5 lc k title sprintf('%%s, d = %%s mm', word(models, m), word(ds, k)), \\\n"
               "     x with lines dt 2 lc rgb 'gray40' title '{/Symbol d} = H'\n"
               "set xlabel 'h/d (= (v_i/V)^2/2 at rho = rho_g)'\nset key bottom right\n"
               "plot for [m=1:2] for [k=1:words(ds)] 'side_study.csv' every ::1 using (sel(m, k, 3)):5 "
               "with points pt (m == 1 ? 6 : 7) ps 1.5 lc k notitle, \\\n"
               "     for [m=1:2] for [k=1:words(ds)] 'side_study.csv' every ::1 using (sel(m, k, 3)):6 "
               "with points pt 2 ps 1.2 lc k title (m == 1 && k == 1 ? \"eq. (2.1) at the model's density ratio per unit area\" : '')\n"
               "unset multiplot\n");
    return idm__temp_fclose_commit(g, tmp, path, "gnuplot script"); /* drawn by the program */
}
