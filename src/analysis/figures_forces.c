/* Figs. 4-6 (the force decomposition) and the paper-protocol figures
 * (figure_files.h, docs/analysis.md). */
#include "analysis/figure_files.h"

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

idm_status idm__fig456(const idm_run_set *set, const idm_analysis *a, const char *dir)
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
idm_status idm__fig_paper(const idm_analysis *a, const char *dir)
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
