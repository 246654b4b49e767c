/* The analysis as a readable report (analyze.h). */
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
    idm__est_line(out, "first stop/tau_z", &a->first_stop_plateau, "not stated");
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
