/* The figures of an analysis (analyze.h, docs/analysis.md): each a CSV of
 * its data and a gnuplot script that draws it (figs. 1-3, 2b, 7 and 7b here,
 * 4-6 and the paper-protocol figures in figures_forces.c), and analysis.json. */
#include "impactdem/analyze.h"

#include <cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "analysis/analysis_internal.h"
#include "analysis/figure_files.h"
#include "analysis/force_points.h"
#include "core/fail.h"
#include "io/io_internal.h"
#include "impactdem/fit.h"
#include "impactdem/paper_protocol.h"
#include "impactdem/model.h"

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
        for (int q = 0; q < 3; q++) { /* the paper's curve needs no run */
            const idm_model m = {1.0, 1.0, 1.0, q ? c[q]->a_z : IDM_MODEL_A_Z_PAPER,
                                 q ? c[q]->a_v : IDM_MODEL_A_V_PAPER};
            idm_model_result res;
            const bool ok = (q == 0 || c[q]->ok) && idm_model_solve(&m, u, &res) == IDM_OK;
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
