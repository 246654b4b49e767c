/* REPORT.md (paper_report.h): the paper's numbers beside the reproduction's.
 *
 * Each row is a quantity the paper states: its value, the reproduced one
 * with its standard error and the runs behind it, and whether they agree
 * within the combined error (put_row); the paper-protocol rows (figs. 4-7
 * measured the paper's way), the checks of eq. (4.2), the side study's
 * collapse in fig. 2's axes (measure_collapse, side_study.csv and .gp),
 * then the runs, the binaries that made them and the configuration. The
 * definitions are docs/analysis.md's. */
#include "impactdem/paper_report.h"

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "analysis/report_parts.h"
#include "core/fail.h"
#include "core/input_file.h"
#include "impactdem/fit.h"
#include "impactdem/model.h"
#include "impactdem/paper_protocol.h"
#include "impactdem/version.h"
#include "io/io_internal.h"
#include "util/median.h"

typedef struct row {
    const char *quantity;
    double paper, paper_se;
    const char *paper_text;
    idm_estimate est;
} row;

static void fmt_num(char *out, size_t n, double v)
{
    if (isfinite(v))
        snprintf(out, n, "%.3g", v);
    else
        snprintf(out, n, "null");
}

/* note (NULL: none) follows the verdict */
static void put_row(FILE *f, const row *r, const char *note)
{
    char v[32], s[32];
    fmt_num(v, sizeof v, r->est.ok ? r->est.value : NAN);
    fmt_num(s, sizeof s, r->est.ok ? r->est.se : NAN);
    const char *agree = "not determined";
    char bound[64] = "";
    if (r->est.ok && isfinite(r->est.value) && isfinite(r->est.se)) {
        double tol = 2.0 * sqrt(r->est.se * r->est.se + r->paper_se * r->paper_se);
        agree = fabs(r->est.value - r->paper) <= tol ? "yes" : "no";
        snprintf(bound, sizeof bound, " (|%.3g| vs %.3g)", r->est.value - r->paper, tol);
    }
    char jk[48] = "–";
    if (r->est.ok && isfinite(r->est.se_jackknife))
        snprintf(jk, sizeof jk, "%.3g (%d beds)", r->est.se_jackknife, r->est.jackknife_beds);
    fprintf(f, "| %s | %s | %s | %s | %s | %d | %s%s", r->quantity, r->paper_text, v, s, jk, r->est.n, agree, bound);
    if (!r->est.ok && r->est.reason[0])
        fprintf(f, ": %s", r->est.reason);
    if (note)
        fprintf(f, "; %s", note);
    fprintf(f, " |\n");
}



idm_status idm_paper_report_write(const idm_paper_report *in)
{
    const char *dir = in->dir;
    const idm_paper_scale *sc = &in->scale;
    const idm_sweep_plan *mp = in->main_plan, *sp = in->side_plan;
    const idm_sweep_report *mr = in->main_state, *sr = in->side_state;
    const idm_run_set *ms = in->main_runs, *ms_outside = in->main_outside, *ss = in->side_runs;
    const idm_analysis *ma = in->main_analysis;
    const double wall = in->wall_seconds;
    const bool report_only = in->report_only;
    char path[4200], tmp[4300];
    snprintf(path, sizeof path, "%s/REPORT.md", dir);
    FILE *f; /* written whole to a temporary name, then renamed over the old report */
    idm_status st = idm__temp_fopen(path, "report", tmp, sizeof tmp, &f);
    if (st != IDM_OK)
        return st;
    char now[40];
    time_t t = time(NULL);
    struct tm tm;
    gmtime_r(&t, &tm);
    strftime(now, sizeof now, "%Y-%m-%d %H:%M UTC", &tm);
    double rs, bs;
    idm_sweep_plan_cost(mp, &rs, &bs);
    fprintf(f, "# Reproduction of Seguin, Bertho, Gondret & Crassous, EPL 2009: scale `%s`\n\n", sc->name);
    fprintf(f, "impactdem %s, %s. Plan: `plan.ini` (%d runs in %d series, %d beds); runs in `runs/`, figures "
               "`fig1.png` ... `fig7.png` and `analysis.json` here; side study in `sphere/`. Estimated cost %.3g "
               "particle-steps (%.2f h at %g ns per particle-step); %s %.0f s of wall time.\n\n",
            IDM_VERSION_STRING, now, mp->n_runs, mp->n_series, mp->n_beds, rs + bs,
            (rs + bs) * IDM_SWEEP_NS_PER_STEP * 1e-9 / 3600, IDM_SWEEP_NS_PER_STEP,
            report_only ? "this report was rewritten from the runs made earlier (`--report-only`; each run's own "
                          "wall time is in its summary.json) in"
                        : "this invocation took",
            wall);
    int tl, fl, tl_out, fl_out;
    idm__report_count_stops(ms, &tl, &fl);
    idm__report_count_stops(ms_outside, &tl_out, &fl_out);
    fprintf(f, "Runs: %d done, %d failed, %d not finished (of %d); %d analysed, %d skipped by the analysis. "
               "%d stopped at the time limit impact.max_time (their delta and t_s are the depth and time at the limit, "
               "not at the stop); %d reached the floor of the bed.\n\n",
            mr->done, mr->failed, mr->pending, mr->runs, ms->n, ms->n_skipped, tl + tl_out, fl + fl_out);
    const idm_run_set *finished[] = {ms, ms_outside, ss};
    idm__report_commits(f, finished, 3);
    if (ms_outside->n > 0)
        fprintf(f, "Every fit below is made over the %d runs whose d lies in the paper's range, %g-%g d_g. The %d "
                   "finished run%s outside it (the side study's slab reference; `plan.ini`) %s listed in the table of "
                   "every run and compared in the side study, and enter%s no fit: a run outside the range the paper "
                   "measured would move the paper's numbers without being part of its grid (docs/analysis.md).\n\n",
                ms->n, sc->fit_lo, sc->fit_hi, ms_outside->n, ms_outside->n == 1 ? "" : "s",
                ms_outside->n == 1 ? "is" : "are", ms_outside->n == 1 ? "s" : "");
    if (mr->pending > 0 || sr->pending > 0)
        fprintf(f, "**Partial**: %d of the %d main runs and %d of the %d side-study runs are not finished yet; every "
                   "number below comes from the finished runs only, and a fit the finished runs cannot make is "
                   "reported as not determined. The campaign continues where it stopped when the same command is "
                   "run again.\n\n",
                mr->pending, mr->runs, sr->pending, sr->runs);
    if (sc->cost_text)
        fprintf(f, "## What this scale gives up\n\n%s\n\n", sc->cost_text);

    fprintf(f, "## The paper's numbers\n\n");
    fprintf(f, "Agreement: |x - x_paper| <= 2 sqrt(s^2 + s_paper^2), s the standard error of the fit (statistical "
               "only: see docs/analysis.md), s_paper the paper's stated error; where the paper writes only "
               "\"≈\" we take half a unit of its last digit (0.05). \"not determined\": too few runs for the fit "
               "(the reason is given); no number is substituted. The bed jackknife column is a second "
               "uncertainty, the spread of the fit made again without the runs of each bed in turn (runs on one bed at one x0 share "
               "the packing under the impact point, which the fit's scatter cannot see; docs/analysis.md). The "
               "agreement column uses the fit's stderr, the definition fixed before the runs.\n\n");
    fprintf(f, "| quantity | paper | reproduced | stderr | stderr, bed jackknife | n | agrees |\n"
               "|---|---|---|---|---|---|---|\n");
    row rows[] = {
        {"alpha: delta/d ∝ (H/d)^alpha at rho = rho_g (fig. 2)", 0.31, 0.02, "0.31 ± 0.02", ma->alpha},
        {"beta: (delta/d)(H/d)^-alpha ∝ (rho/rho_g)^beta (fig. 3)", 0.74, 0.02, "0.74 ± 0.02", ma->beta},
        {"A of eq. (2.1), joint fit", 0.92, 0.02, "0.92 ± 0.02", ma->A},
        {"alpha of the joint fit of eq. (2.1)", 0.31, 0.02, "0.31 ± 0.02", ma->alpha_joint},
        {"beta of the joint fit of eq. (2.1)", 0.74, 0.02, "0.74 ± 0.02", ma->beta_joint},
        {"kappa: delta/d ∝ (d/d_g)^kappa beside eq. (2.1), fitted with A, alpha, beta (fig. 2's collapse over d)", 0.0,
         0.0, "0 (collapse)", ma->size_kappa},
        {"a_z of eq. (4.2) (fig. 6)", 1.0, 0.1, "1 ± 0.1", ma->a_z},
        {"a_v of eq. (4.2) (fig. 5)", 0.8, 0.1, "0.8 ± 0.1", ma->a_v},
        {"d_1/d at rho = rho_g (fig. 5b)", 1.3, 0.05, "≈ 1.3", ma->d1_over_d},
        {"c of d_1/d = c rho/rho_g (fig. 5c)", 1.2, 0.05, "≈ 1.2", idm__paper_d1_slope(ma)},
        {"t_s/tau_z plateau, v_i/V > 2 (fig. 7)", 1.7, 0.05, "≈ 1.7", ma->ts_plateau},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++)
        put_row(f, &rows[i], NULL);
    const row onset = {"where the plateau starts, v_i/V (fig. 7; hinge fit over every run)", 2.0, 0.5, "≈ 2",
                       ma->ts_start.onset};
    put_row(f, &onset,
            ma->ts_start.onset.ok && ma->ts_start.at_edge
                ? "its interval met an end of the scan (the design's speeds cannot place the onset further out): "
                  "the stderr is a lower bound"
                : NULL);
    idm__report_check_row(f, "eq. (4.2) with a_z = 1, a_v = 0.8: t_s against the runs", "within 20 %", &ma->check_paper, true,
                  0.2);
    idm__report_check_row(f, "eq. (4.2) with a_z = 1, a_v = 0.8: delta against the runs", "within 50 %", &ma->check_paper,
                  false, 0.5);
    idm__report_check_row(f, "eq. (4.2) with the fitted a_z, a_v: t_s", "within 20 %", &ma->check_fitted, true, 0.2);
    idm__report_check_row(f, "eq. (4.2) with the fitted a_z, a_v: delta", "within 50 %", &ma->check_fitted, false, 0.5);
    idm__report_rise_row(f, ma);
    idm__report_without_fast(f, dir, sc->fit_lo, sc->fit_hi, ma);
    if (ma->size_kappa.ok)
        fprintf(f, "\nWith the grain scale as a fourth variable, delta/d = A' (rho/rho_g)^beta' (H/d)^alpha' "
                   "(d/d_g)^kappa with A' = %.3g ± %.2g, beta' = %.3g ± %.2g, alpha' = %.3g ± %.2g: the prefactor of "
                   "eq. (2.1) at a given d is then A' (d/d_g)^kappa = %.3g, %.3g, %.3g, %.3g at d = 20, 40, 70 and 100 "
                   "d_g, so a fit of eq. (2.1) returns an A that depends on which diameters the runs have "
                   "(`fig2b.png`; docs/analysis.md).\n",
                ma->size_A.value, ma->size_A.se, ma->size_beta.value, ma->size_beta.se, ma->size_alpha.value,
                ma->size_alpha.se, ma->size_A.value * pow(20, ma->size_kappa.value),
                ma->size_A.value * pow(40, ma->size_kappa.value), ma->size_A.value * pow(70, ma->size_kappa.value),
                ma->size_A.value * pow(100, ma->size_kappa.value));
    fprintf(f, "\nThe model rows agree when every compared run is within the paper's bound (the largest relative "
               "error is shown); the rise row when more than half of the runs rise and the median rise is 1-10 %% of delta. The c of fig. 5c is fitted here over every (d, rho/rho_g) group with a d_1, the "
               "paper's over d = 20 d_g; d_1 is the mean over the depths 1, 1.5 and 2 d (docs/analysis.md).\n\n");

    idm__report_protocol(f, ma);
    idm__report_rise_by_density(f, ms, ma);
    idm__report_settling(f, ma);
    idm__report_depth_fit(f, ma);

    fprintf(f, "## Bed-to-bed scatter\n\n");
    if (ma->delta_scatter.ok)
        fprintf(f, "Runs that repeat one impact (same d, rho/rho_g, v_i) on other beds (seeds) or at another x0 show "
                   "how much of a single run's result is the packing under its impact point: over %d such set%s "
                   "(%d runs) the relative standard deviation of delta is %.3g ± %.2g and of t_s %.3g ± %.2g "
                   "(pooled; docs/analysis.md). Every series of the grid is thrown on one bed at one x0, so its runs "
                   "share that realisation and the standard errors of the fits above, made from the scatter about "
                   "the fitted laws, do not contain it: a single run's delta carries about this relative "
                   "uncertainty on top.\n\n",
                ma->realisation_sets, ma->realisation_sets == 1 ? "" : "s", ma->delta_scatter.n, ma->delta_scatter.value, ma->delta_scatter.se,
                ma->ts_scatter.value, ma->ts_scatter.se);
    else
        fprintf(f, "Not measured: %s. Every series of the grid is thrown on one bed at one x0, so the standard errors "
                   "of the fits above do not contain the bed-to-bed scatter of a single run.\n\n",
                ma->delta_scatter.reason);

    fprintf(f, "## Side study: mass_model = sphere\n\n");
    double ds[8] = {0};
    int nds = 0;
    for (int i = 0; i < sp->n_runs && nds < 8; i++) {
        bool seen = false;
        for (int j = 0; j < nds; j++)
            seen |= fabs(ds[j] - sp->runs[i].d) <= 1e-9;
        if (!seen)
            ds[nds++] = sp->runs[i].d;
    }
    char csv_path[4200], csv_tmp[4300];
    snprintf(csv_path, sizeof csv_path, "%s/side_study.csv", dir);
    FILE *csv;
    if ((st = idm__temp_fopen(csv_path, "side study data", csv_tmp, sizeof csv_tmp, &csv)) != IDM_OK) {
        idm__temp_abandon(f, tmp);
        return st;
    }
    fprintf(csv, "model,d_mm,h_over_d,H_over_d,delta_over_d,eq21_delta_over_d,run\n");
    idm__collapse cs = idm__paper_collapse(ms, ms_outside, ds, nds, &mp->params, csv, "slab"),
             cp = idm__paper_collapse(ss, NULL, ds, nds, &sp->params, csv, "sphere");
    if ((st = idm__temp_fclose_commit(csv, csv_tmp, csv_path, "side study data")) != IDM_OK ||
        (st = idm__report_side_figure(dir, ds, nds)) != IDM_OK) {
        idm__temp_abandon(f, tmp);
        return st;
    }
    fprintf(f, "`sphere/plan.ini`: %d runs at rho = rho_g over d =", sp->n_runs);
    for (int j = 0; j < nds; j++)
        fprintf(f, " %g%s", 1e3 * ds[j], j + 1 < nds ? "," : " mm");
    fprintf(f, " with [mass] model = sphere (%d done, %d failed, %d not finished), against the runs of the main sweep "
               "at the same d and rho (slab model). In 2D what sets the dynamics is the mass per unit area: with "
               "the sphere model the projectile carries (2/3) rho d per unit area against (2/3) rho_g d_g for a "
               "grain, so its effective density ratio is (rho/rho_g)(d/d_g) and grows with d; the slab model keeps "
               "it at rho/rho_g for every d. Eq. (2.1) at that ratio puts the larger projectile deeper in units of "
               "d",
            sr->done, sr->failed, sr->pending);
    double d_min = nds ? ds[0] : 0, d_max = d_min;
    for (int j = 1; j < nds; j++) {
        d_min = fmin(d_min, ds[j]);
        d_max = fmax(d_max, ds[j]);
    }
    if (nds >= 2)
        fprintf(f, " (by (d_2/d_1)^0.74 = %.3g at equal H/d for these diameters)",
                pow(d_max / d_min, IDM_SWEEP_EQ21_BETA));
    fprintf(f, ": the curves of fig. 2 separate instead of collapsing.\n\n"
               "Two measures. In fig. 2's axes (delta/d against H/d, H = h + delta): the power law common to the "
               "model's runs, the scatter about it and each d's offset from it. When delta >> h every run sits on "
               "delta = H whatever d, and these axes cannot show a separation. At equal drop height h/d (at equal "
               "rho, equal v_i/V): delta/d of each run at the largest d over that of the smallest d at its h/d "
               "(log-log interpolation between the smallest d's runs, extrapolated by at most 2 %% in h/d), the geometric mean over "
               "those runs with their range, beside the same ratio from eq. (2.1) at the model's effective density "
               "ratio for the same runs (1 = collapse). Both in `side_study.png` (data: `side_study.csv`).\n\n");
    fprintf(f, "| mass model | runs | alpha of delta/d against H/d | rms scatter of ln(delta/d) about it | "
               "delta/d over that law, per d (1 = on it) | largest d over smallest at equal h/d | eq. (2.1) expects "
               "|\n|---|---|---|---|---|---|---|\n");
    idm__report_collapse(f, "slab (main sweep)", &cs);
    idm__report_collapse(f, "sphere", &cp);
    int tl_s, fl_s;
    idm__report_count_stops(ss, &tl_s, &fl_s);
    if (tl_s || fl_s) /* a sphere-mass projectile goes far deeper than eq. (2.1) at its rho says */
        fprintf(f, "\n**%d of the side study's runs reached the floor of their bed and %d the time limit**: their "
                   "delta is bounded by the bed or the clock, not a depth of penetration.\n", fl_s, tl_s);
    fprintf(f, "\n");

    fprintf(f, "## Modelling choices\n\n");
    idm__report_config(f, mp);
    fprintf(f, "The side study differs only by [mass] model = sphere (and its own beds, whose grains then also have "
               "sphere masses).\n\n");

    fprintf(f, "## Every run\n\n| run | d (mm) | rho/rho_g | v_i/V | H/d | delta/d | t_s/tau_z | t_99/tau_z |\n"
               "|---|---|---|---|---|---|---|---|\n");
    for (int i = 0; i < ms->n; i++) {
        const idm_run *r = &ms->runs[i];
        fprintf(f, "| %s | %g | %g | %.3g | %.3g | %.3g | %.3g | ", r->name, 1e3 * r->d, r->rho_ratio,
                ma->v_i_over_V[i], ma->H_over_d[i], ma->delta_over_d[i], ma->t_s_over_tau_z[i]);
        if (isfinite(ma->t_99_over_tau_z[i]))
            fprintf(f, "%.3g |\n", ma->t_99_over_tau_z[i]);
        else
            fprintf(f, "– |\n");
    }
    for (int i = 0; i < ms_outside->n; i++) {
        const idm_run *r = &ms_outside->runs[i];
        const double tau_z = sqrt(r->rho_ratio * r->d / r->gravity), V = sqrt(r->rho_ratio * r->gravity * r->d);
        fprintf(f, "| %s (outside the fits) | %g | %g | %.3g | %.3g | %.3g | %.3g | – |\n", r->name, 1e3 * r->d,
                r->rho_ratio, r->v_i / V, r->H / r->d, r->delta / r->d, r->t_s / tau_z);
    }
    for (int i = 0; i < ms->n_failed; i++)
        fprintf(f, "| %s | failed: see its failed.json | | | | | | |\n", ms->failed[i]);
    fprintf(f, "\nsweep.json lists every run of the plan with its state; analysis.json holds the full analysis.\n");
    return idm__temp_fclose_commit(f, tmp, path, "report");
}

