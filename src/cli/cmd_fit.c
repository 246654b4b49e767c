/* `impactdem fit`: the force law of a measured trajectory (eq. (4.1) in the
 * Katsuragi-Durian form), beside the paper's eq. (4.2) and, with
 * --simulate, impactdem's own run of the same impact (docs/fit.md). */
#include <cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"
#include "cli_output.h"
#include "impactdem/bed.h"
#include "impactdem/impact.h"
#include "impactdem/model.h"
#include "impactdem/prepare.h"
#include "impactdem/sweep.h"
#include "impactdem/trajectory_fit.h"
#include "io/io_internal.h"

static const char *HELP =
    "usage: impactdem fit FILE.csv --d D --mass M [--rho-ratio R] [--t0 T] [--vi V] [--out DIR [--simulate]]\n"
    "Fits eq. (4.1) of Seguin et al. (EPL 2009) in the Katsuragi-Durian form,\n"
    "  m z'' = m g - k z - m z'^2/d_1   (from the contact at t_0, z = 0, z' = v_i, to the stop),\n"
    "to a measured depth z(t) by least squares on z itself, over the rows up to the deepest one\n"
    "(free fall before t_0). Prints k, d_1, v_i, t_0 with standard errors from the fit and from a\n"
    "block bootstrap over the residuals, the residual rms, delta and t_s of the fitted law beside\n"
    "the data's own, and with R the paper's a_z = k R d/(m g) and a_v = R d/d_1 against its 1 and 0.8.\n"
    "FILE: CSV, a header of column names: t (or time, s), z (or depth below the initial surface, m,\n"
    "down positive), optional v (m/s) and a (m/s^2); other columns ignored; '#' lines are comments.\n"
    "impactdem's own series.csv is such a file. g is integration.gravity of the configuration.\n"
    "  --d D                projectile diameter, m\n"
    "  --mass M             projectile mass, kg (k = M k/m; a_z, a_v do not depend on it)\n"
    "  --rho-ratio R        rho / rho_g, for a_z, a_v (and --simulate)\n"
    "  --t0 T               the contact time on the file's clock, s (default: fitted)\n"
    "  --vi V               the impact speed, m/s (default: fitted)\n"
    "  --bootstrap B        bootstrap replicates (default 300; 0: none)\n"
    "  --block L            bootstrap block length in rows (default: from the residuals)\n"
    "  --seed S             bootstrap seed (default 1)\n"
    "  --out DIR            a new (or empty) folder: fit.csv (rows, fit, residuals), curve.csv,\n"
    "                       fit.json, fit.gp and fit.png (data, fit, eq. (4.2) with a_z = 1, a_v = 0.8)\n"
    "  --simulate           also run impactdem on the same impact (d, R, --vi or the fitted v_i) and draw\n"
    "                       its z(t) in the figure (needs --out and --rho-ratio; minutes: a bed is prepared)\n"
    "  --bed BED.h5         with --simulate: the bed to use, prepared and saved there if missing\n"
    "                       (default DIR/bed.h5, sized by the sweep's bed rules)\n" CLI_COMMON_HELP;

#define PAPER_SE 0.1 /* the paper's a_z = 1 +- 0.1, a_v = 0.8 +- 0.1 */

typedef struct fit_args {
    const char *file, *out, *bed;
    bool simulate;
    idm_trajectory_fit_options o;
} fit_args;

/* a_z or a_v against the paper's value: the difference, the combined error
 * (the larger of the fit's two errors with the paper's 0.1) and whether they
 * agree within twice it (the rule of the reproduction report) */
typedef struct paper_gap {
    double diff, combined;
    bool agrees;
} paper_gap;

static paper_gap against_paper(const idm_trajectory_estimate *e, double paper)
{
    const double se = fmax(e->se, isfinite(e->se_bootstrap) ? e->se_bootstrap : 0);
    paper_gap g = {e->value - paper, sqrt(se * se + PAPER_SE * PAPER_SE), false};
    g.agrees = fabs(g.diff) <= 2 * g.combined;
    return g;
}

static void num(cJSON *o, const char *key, double x)
{
    if (isfinite(x))
        cJSON_AddNumberToObject(o, key, x);
    else
        cJSON_AddNullToObject(o, key);
}

static cJSON *estimate_json(cJSON *o, const char *key, const idm_trajectory_estimate *e)
{
    cJSON *j = cJSON_AddObjectToObject(o, key);
    num(j, "value", e->value);
    num(j, "stderr", e->se);
    num(j, "stderr_bootstrap", e->se_bootstrap);
    return j;
}

/* The simulated run, when there is one. */
typedef struct simulation {
    bool ran, fitted;
    char dir[4096], bed[4096];
    idm_impact_result run;
    idm_trajectory_fit_result fit;
} simulation;

static cJSON *fit_json(const fit_args *a, const idm_trajectory *tr, const idm_trajectory_fit_result *r,
                       const simulation *sim)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "file", a->file);
    estimate_json(o, "k", &r->k);
    estimate_json(o, "d_1", &r->d_1);
    cJSON_AddBoolToObject(estimate_json(o, "v_i", &r->v_i), "given", r->v_i_fixed);
    cJSON_AddBoolToObject(estimate_json(o, "t_0", &r->t_0), "given", r->t_0_fixed);
    estimate_json(o, "a_z", &r->a_z);
    estimate_json(o, "a_v", &r->a_v);
    num(estimate_json(o, "delta", &r->delta), "data", r->delta_data);
    num(estimate_json(o, "t_s", &r->t_s), "data", r->t_s_data);
    num(o, "rms", r->rms);
    cJSON_AddNumberToObject(o, "points", r->points);
    cJSON *w = cJSON_AddObjectToObject(o, "window");
    cJSON_AddNumberToObject(w, "first_line", tr->line[r->first]);
    cJSON_AddNumberToObject(w, "last_line", tr->line[r->last]);
    cJSON_AddBoolToObject(w, "deepest_row_is_last", r->max_is_last);
    cJSON_AddNumberToObject(o, "parameters", r->parameters);
    cJSON_AddNumberToObject(o, "iterations", r->iterations);
    cJSON *b = cJSON_AddObjectToObject(o, "bootstrap");
    cJSON_AddNumberToObject(b, "replicates", a->o.bootstrap);
    cJSON_AddNumberToObject(b, "converged", r->replicates);
    cJSON_AddNumberToObject(b, "block", r->block);
    cJSON_AddNumberToObject(b, "seed", (double)a->o.seed);
    cJSON *in = cJSON_AddObjectToObject(o, "inputs");
    cJSON_AddNumberToObject(in, "d", r->d);
    cJSON_AddNumberToObject(in, "mass", r->mass);
    num(in, "rho_ratio", r->rho_ratio);
    cJSON_AddNumberToObject(in, "g", r->gravity);
    if (isfinite(r->a_z.value)) {
        cJSON *p = cJSON_AddObjectToObject(o, "paper");
        const paper_gap gz = against_paper(&r->a_z, IDM_MODEL_A_Z_PAPER), gv = against_paper(&r->a_v, IDM_MODEL_A_V_PAPER);
        cJSON_AddNumberToObject(p, "a_z", IDM_MODEL_A_Z_PAPER);
        cJSON_AddNumberToObject(p, "a_v", IDM_MODEL_A_V_PAPER);
        cJSON_AddNumberToObject(p, "stderr", PAPER_SE);
        num(p, "a_z_difference", gz.diff);
        num(p, "a_z_combined_error", gz.combined);
        cJSON_AddBoolToObject(p, "a_z_agrees", gz.agrees);
        num(p, "a_v_difference", gv.diff);
        num(p, "a_v_combined_error", gv.combined);
        cJSON_AddBoolToObject(p, "a_v_agrees", gv.agrees);
    }
    if (sim && sim->ran) {
        cJSON *s = cJSON_AddObjectToObject(o, "simulation");
        cJSON_AddStringToObject(s, "dir", sim->dir);
        cJSON_AddStringToObject(s, "bed", sim->bed);
        cJSON_AddNumberToObject(s, "grains", sim->run.grains);
        num(s, "v_i", sim->run.v_i);
        num(s, "delta", sim->run.delta);
        num(s, "t_s", sim->run.t_s);
        num(s, "projectile_mass", sim->run.projectile_mass);
        if (sim->fitted) {
            cJSON *f = cJSON_AddObjectToObject(s, "fit");
            estimate_json(f, "k", &sim->fit.k);
            estimate_json(f, "d_1", &sim->fit.d_1);
            estimate_json(f, "a_z", &sim->fit.a_z);
            estimate_json(f, "a_v", &sim->fit.a_v);
            num(f, "rms", sim->fit.rms);
            cJSON_AddNumberToObject(f, "points", sim->fit.points);
        }
    }
    return o;
}

static void print_estimate(const char *name, const idm_trajectory_estimate *e, double scale, const char *unit,
                           bool given)
{
    if (given) {
        printf("  %-4s = %-10.5g %-5s (given)\n", name, e->value * scale, unit);
        return;
    }
    printf("  %-4s = %-10.5g ± %-9.3g %-5s (bootstrap ± %.3g)\n", name, e->value * scale, e->se * scale, unit,
           e->se_bootstrap * scale);
}

static void print_paper(const char *name, const idm_trajectory_estimate *e, double paper)
{
    const paper_gap g = against_paper(e, paper);
    printf("  %s = %.4g ± %.2g (bootstrap ± %.2g); the paper's %.3g ± %.1g: %+.3g, %.2f of the combined error %.3g: "
           "%s\n", name, e->value, e->se, e->se_bootstrap, paper, PAPER_SE, g.diff, fabs(g.diff) / g.combined,
           g.combined, g.agrees ? "agrees" : "differs");
}

static void print_text(const fit_args *a, const idm_trajectory *tr, const idm_trajectory_fit_result *r)
{
    printf("impactdem fit: %s: %d rows, the fit over %d (lines %d-%d, to the deepest row)\n", a->file, tr->n,
           r->points, tr->line[r->first], tr->line[r->last]);
    printf("  m z'' = m g - k z - m z'^2/d_1,  m = %g kg, d = %g m, g = %g m/s^2\n", r->mass, r->d, r->gravity);
    print_estimate("k", &r->k, 1, "N/m", false);
    print_estimate("d_1", &r->d_1, 1e3, "mm", false);
    print_estimate("v_i", &r->v_i, 1, "m/s", r->v_i_fixed);
    print_estimate("t_0", &r->t_0, 1e3, "ms", r->t_0_fixed);
    printf("  residual rms %.3g mm over %d rows (%d parameters, %d iterations)", 1e3 * r->rms, r->points,
           r->parameters, r->iterations);
    if (a->o.bootstrap > 0)
        printf("; bootstrap: %d of %d replicates, blocks of %d rows", r->replicates, a->o.bootstrap, r->block);
    printf("\n  stop: the law delta = %.4g ± %.2g mm at t_s = %.4g ± %.2g ms; the data %.4g mm at %.4g ms%s\n",
           1e3 * r->delta.value, 1e3 * r->delta.se, 1e3 * r->t_s.value, 1e3 * r->t_s.se, 1e3 * r->delta_data,
           1e3 * r->t_s_data, r->max_is_last ? " (the file's last row: the data may end before the stop)" : "");
    if (isfinite(r->a_z.value)) {
        printf("  eq. (4.2), rho/rho_g = %g:\n", r->rho_ratio);
        print_paper("a_z", &r->a_z, IDM_MODEL_A_Z_PAPER);
        print_paper("a_v", &r->a_v, IDM_MODEL_A_V_PAPER);
    } else {
        printf("  a_z, a_v of eq. (4.2): give --rho-ratio\n");
    }
}

/* --------------------------------------------------------------- output */

static bool folder_empty_or_absent(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return errno == ENOENT;
    struct dirent *e;
    bool empty = true;
    while (empty && (e = readdir(d)))
        empty = strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0;
    closedir(d);
    return empty;
}

static idm_status write_text(const char *dir, const char *name, const char *what, FILE **f, char *tmp, size_t size,
                             char *path, size_t path_size)
{
    snprintf(path, path_size, "%s/%s", dir, name);
    return idm__temp_fopen(path, what, tmp, size, f);
}

/* The end of the curves drawn: the last row, or 1.3 t_s of the law after the contact. */
static double curve_end(const idm_trajectory *tr, const idm_trajectory_fit_result *r)
{
    return fmax(tr->t[tr->n - 1], r->t_0.value + 1.3 * r->t_s.value);
}

/* fit.csv: every row with the fitted law; curve.csv: the law and eq. (4.2) on a fine grid. */
static idm_status write_tables(const char *dir, const idm_trajectory *tr, const idm_trajectory_fit_result *r)
{
    char tmp[4200], path[4200];
    FILE *f;
    double *zf = malloc((size_t)tr->n * 3 * sizeof *zf);
    if (!zf)
        return idm_fail(IDM_ERR_MEMORY, "no memory for %d rows", tr->n);
    double *vf = zf + tr->n, *af = vf + tr->n;
    idm_status st = idm_trajectory_fit_curve(r, tr->t, tr->n, zf, vf, af);
    if (st == IDM_OK)
        st = write_text(dir, "fit.csv", "fit table", &f, tmp, sizeof tmp, path, sizeof path);
    if (st != IDM_OK) {
        free(zf);
        return st;
    }
    fprintf(f, "t,z,z_fit,residual,in_window,v_fit,a_fit%s%s\n", tr->v ? ",v" : "", tr->a ? ",a" : "");
    for (int j = 0; j < tr->n; j++) {
        fprintf(f, "%.9g,%.9g,%.9g,%.6g,%d,%.9g,%.9g", tr->t[j], tr->z[j], zf[j], tr->z[j] - zf[j],
                j >= r->first && j <= r->last, vf[j], af[j]);
        if (tr->v)
            fprintf(f, ",%.9g", tr->v[j]);
        if (tr->a)
            fprintf(f, ",%.9g", tr->a[j]);
        fputc('\n', f);
    }
    free(zf);
    if ((st = idm__temp_fclose_commit(f, tmp, path, "fit table")) != IDM_OK)
        return st;

    enum { N = 1000 };
    const double t_end = curve_end(tr, r), t_begin = tr->t[0];
    double t[N], z[N], v[N], a[N], zp[N], tau[N];
    for (int i = 0; i < N; i++)
        t[i] = t_begin + (t_end - t_begin) * i / (N - 1);
    if ((st = idm_trajectory_fit_curve(r, t, N, z, v, a)) != IDM_OK)
        return st;
    int m = 0; /* eq. (4.2) from the contact: the rows after t_0 */
    for (int i = 0; i < N; i++) {
        zp[i] = NAN;
        if (t[i] >= r->t_0.value)
            tau[m++] = t[i] - r->t_0.value;
    }
    if (isfinite(r->rho_ratio)) {
        idm_model pm = idm_model_paper(r->d, r->rho_ratio, r->gravity);
        if ((st = idm_model_trajectory(&pm, r->v_i.value, tau, m, zp + (N - m), NULL, NULL)) != IDM_OK)
            return st;
    }
    if ((st = write_text(dir, "curve.csv", "fitted curve", &f, tmp, sizeof tmp, path, sizeof path)) != IDM_OK)
        return st;
    fprintf(f, "t,z_fit,v_fit,a_fit,z_eq42_paper\n");
    for (int i = 0; i < N; i++)
        fprintf(f, "%.9g,%.9g,%.9g,%.9g,%.9g\n", t[i], z[i], v[i], a[i], zp[i]);
    return idm__temp_fclose_commit(f, tmp, path, "fitted curve");
}

static idm_status write_script(const char *dir, const fit_args *a, const idm_trajectory *tr,
                               const idm_trajectory_fit_result *r, const simulation *sim)
{
    char tmp[4200], path[4200];
    FILE *g;
    idm_status st = write_text(dir, "fit.gp", "gnuplot script", &g, tmp, sizeof tmp, path, sizeof path);
    if (st != IDM_OK)
        return st;
    const char *base = strrchr(a->file, '/') ? strrchr(a->file, '/') + 1 : a->file;
    fprintf(g, "# gnuplot script written by impactdem fit; run: gnuplot fit.gp (draws fit.png)\n"
               "if (!exists('out')) out = 'fit.png'\n"
               "set terminal pngcairo size 900,820 font ',11'\nset output out\nset datafile separator ','\n"
               "set multiplot\nset grid\nset key bottom right\nset xrange [%.9g:%.9g]\n"
               "set lmargin 10\nset size 1,0.68\nset origin 0,0.32\nset xlabel ''\nset ylabel 'z (mm)'\n"
               "set title \"%s: m z'' = m g - k z - m z'^2/d_1\" noenhanced\n",
            1e3 * tr->t[0], 1e3 * curve_end(tr, r), base);
    fprintf(g, "plot 'fit.csv' every ::1 using ($1*1e3):($2*1e3) with points pt 7 ps 0.5 lc rgb '#808080' "
               "title 'data', \\\n"
               "     'curve.csv' every ::1 using ($1*1e3):($2*1e3) with lines lw 2 lc rgb '#c00000' "
               "title sprintf('fit: k = %%.4g N/m, d_1 = %%.4g mm, v_i = %%.4g m/s', %.9g, %.9g, %.9g)",
            r->k.value, 1e3 * r->d_1.value, r->v_i.value);
    if (isfinite(r->rho_ratio))
        fprintf(g, ", \\\n     'curve.csv' every ::1 using ($1*1e3):($5*1e3) with lines dt 2 lw 2 lc rgb '#0050c0' "
                   "title 'eq. (4.2), a_z = 1, a_v = 0.8 (the paper)'");
    if (sim && sim->ran)
        fprintf(g, ", \\\n     'simulation/series.csv' every ::1 using (($1+%.9g)*1e3):($2*1e3) with lines lw 1.5 "
                   "lc rgb '#008000' title sprintf('impactdem, %%d grains', %d)",
                r->t_0.value, sim->run.grains);
    fprintf(g, "\nset size 1,0.32\nset origin 0,0\nset title ''\nset xlabel 't (ms)'\nset ylabel 'data - fit ({/Symbol m}m)'\n"
               "set key off\n"
               "plot 'fit.csv' every ::1 using ($5 > 0 ? $1*1e3 : NaN):($4*1e6) with points pt 7 ps 0.4 "
               "lc rgb '#c00000', 0 with lines lc rgb 'black'\nunset multiplot\n");
    return idm__temp_fclose_commit(g, tmp, path, "gnuplot script");
}

/* gnuplot on DIR/fit.gp, without a shell: drawn to fit.png.tmp, renamed to
 * fit.png when it succeeds; its messages in DIR/gnuplot.log (removed if
 * empty). Returns 0 when drawn. */
static int draw(const char *dir)
{
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        if (chdir(dir) != 0)
            _exit(127);
        int fd = open("gnuplot.log", O_WRONLY | O_CREAT | O_TRUNC, 0666);
        if (fd >= 0) {
            dup2(fd, STDOUT_FILENO);
            dup2(fd, STDERR_FILENO);
            close(fd);
        }
        execlp("gnuplot", "gnuplot", "-e", "out = 'fit.png.tmp'", "fit.gp", (char *)NULL);
        _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
        ;
    char png[4200], tmp[4200], log[4200];
    snprintf(png, sizeof png, "%s/fit.png", dir);
    snprintf(tmp, sizeof tmp, "%s/fit.png.tmp", dir);
    snprintf(log, sizeof log, "%s/gnuplot.log", dir);
    struct stat sb;
    if (stat(log, &sb) == 0 && sb.st_size == 0)
        unlink(log);
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && stat(tmp, &sb) == 0 && sb.st_size > 0;
    if (!ok || rename(tmp, png) != 0) {
        unlink(tmp);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------- simulate */

/* A bed for the impact (`given`: a->bed, loaded before any work; else one
 * prepared by the sweep's rules and saved in a->bed or DIR/bed.h5), then the
 * run into DIR/simulation at the fitted v_i, then the fit of its own z(t). */
static int simulate(const fit_args *a, const idm_params *p0, const idm_trajectory_fit_result *r, const idm_bed *given,
                    bool quiet, simulation *sim)
{
    idm_params p = *p0;
    p.impact.diameter = r->d;
    p.impact.density_ratio = r->rho_ratio;
    p.impact.impact_speed = r->v_i.value;
    if (idm_params_validate(&p) != IDM_OK)
        return cli_report("fit", IDM_ERR_ARGUMENT);
    snprintf(sim->bed, sizeof sim->bed, "%s", a->bed ? a->bed : "");
    if (!a->bed)
        snprintf(sim->bed, sizeof sim->bed, "%s/bed.h5", a->out);
    snprintf(sim->dir, sizeof sim->dir, "%s/simulation", a->out);
    idm_bed made = {0};
    const idm_bed *bed = given;
    idm_status st = IDM_ERR_IO;
    if (given) {
        if (!quiet)
            printf("fit: simulating on the bed %s (%d grains)\n", sim->bed, given->n);
        fflush(stdout);
    } else {
        idm_sweep_rules rules;
        idm_sweep_rules_default(&rules);
        double width, need, delta_est;
        idm_sweep_run_bed(&p, &rules, r->d, r->rho_ratio, r->v_i.value, &width, &need, &delta_est);
        /* deep enough for the measured stop too */
        const double height = idm_sweep_bed_height(fmax(need, r->delta_data + rules.margin_factor * r->d));
        const int grains = idm_prepare_grains_for_height(&p, width, height, IDM_SWEEP_PACKING);
        if (!quiet)
            printf("fit: preparing a bed %.4g x %.4g mm of %d grains for the simulation (minutes) ...\n", 1e3 * width,
                   1e3 * height, grains);
        fflush(stdout);
        if ((st = idm_bed_prepare(&p, width, grains, &made, NULL, NULL)) != IDM_OK ||
            (st = idm_bed_save(&made, sim->bed)) != IDM_OK) {
            idm_bed_free(&made);
            return cli_report("fit", st);
        }
        bed = &made;
    }
    if (!quiet)
        printf("fit: throwing d = %g m, rho/rho_g = %g at v_i = %.4g m/s (%d grains) ...\n", r->d, r->rho_ratio,
               r->v_i.value, bed->n);
    fflush(stdout);
    idm_impact_options io = {.out_dir = sim->dir, .bed_path = sim->bed, .quiet = quiet};
    st = idm_impact_run(&p, bed, &io, &sim->run);
    idm_bed_free(&made);
    if (st != IDM_OK)
        return cli_report("fit", st);
    sim->ran = true;
    /* the run's own law, fitted as the data were (the same parameters free) */
    char series[4200];
    snprintf(series, sizeof series, "%s/series.csv", sim->dir);
    idm_trajectory dem;
    if (idm_trajectory_load_csv(series, &dem) != IDM_OK)
        return cli_report("fit", IDM_ERR_FORMAT);
    idm_trajectory_fit_options o = a->o;
    o.mass = sim->run.projectile_mass;
    o.bootstrap = 100;
    st = idm_trajectory_fit(&dem, &o, &sim->fit);
    idm_trajectory_free(&dem);
    if (st != IDM_OK) {
        fprintf(stderr, "impactdem fit: warning: the simulated run's own fit: %s\n", idm_last_error());
        return 0;
    }
    sim->fitted = true;
    return 0;
}

static void print_simulation(const simulation *sim, const idm_trajectory_fit_result *r)
{
    printf("  impactdem on the same impact (%s, %d grains): delta = %.4g mm at t_s = %.4g ms (the data: %.4g mm, "
           "%.4g ms)\n", sim->dir, sim->run.grains, 1e3 * sim->run.delta, 1e3 * sim->run.t_s, 1e3 * r->delta_data,
           1e3 * r->t_s_data);
    if (sim->fitted)
        printf("  its own law, fitted as the data: k = %.4g N/m, d_1 = %.4g mm, v_i = %.4g m/s (the run's %.4g), "
               "a_z = %.4g ± %.2g, a_v = %.4g ± %.2g, rms %.3g mm\n",
               sim->fit.k.value, 1e3 * sim->fit.d_1.value, sim->fit.v_i.value, sim->run.v_i, sim->fit.a_z.value,
               fmax(sim->fit.a_z.se, sim->fit.a_z.se_bootstrap), sim->fit.a_v.value,
               fmax(sim->fit.a_v.se, sim->fit.a_v.se_bootstrap), 1e3 * sim->fit.rms);
}

/* ------------------------------------------------------------------ main */

/* An integer option between lo and hi (`what` they count), into *out. */
static bool count_option(const char *option, const char *arg, long lo, long hi, const char *what, int *out)
{
    long n;
    if (!cli_parse_int(option, arg, &n))
        return false;
    if (n < lo || n > hi) {
        cli_error("fit", "%s %ld: between %ld and %ld %s", option, n, lo, hi, what);
        return false;
    }
    *out = (int)n;
    return true;
}

static int parse(int argc, char **argv, fit_args *a, cli_common *c)
{
    enum { O_D = 1, O_MASS, O_R, O_T0, O_VI, O_BOOT, O_BLOCK, O_SEED, O_OUT, O_SIM, O_BED };
    static const struct option opts[] = {{"d", required_argument, 0, O_D},
                                         {"mass", required_argument, 0, O_MASS},
                                         {"rho-ratio", required_argument, 0, O_R},
                                         {"t0", required_argument, 0, O_T0},
                                         {"vi", required_argument, 0, O_VI},
                                         {"bootstrap", required_argument, 0, O_BOOT},
                                         {"block", required_argument, 0, O_BLOCK},
                                         {"seed", required_argument, 0, O_SEED},
                                         {"out", required_argument, 0, O_OUT},
                                         {"simulate", no_argument, 0, O_SIM},
                                         {"bed", required_argument, 0, O_BED},
                                         CLI_COMMON_OPTIONS,
                                         {0, 0, 0, 0}};
    long n;
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 1) continue;
        switch (opt) {
        case O_D: if (!cli_parse_positive("fit", "--d", optarg, "m", &a->o.d)) return 2; break;
        case O_MASS: if (!cli_parse_positive("fit", "--mass", optarg, "kg", &a->o.mass)) return 2; break;
        case O_R: if (!cli_parse_positive("fit", "--rho-ratio", optarg, NULL, &a->o.rho_ratio)) return 2; break;
        case O_T0: if (!cli_parse_double("--t0", optarg, &a->o.t0)) return 2; break;
        case O_VI:
            if (!cli_parse_double("--vi", optarg, &a->o.v_i)) return 2;
            if (!(a->o.v_i >= 0)) {
                cli_error("fit", "--vi %g: the impact speed must be >= 0 (downward, m/s)", a->o.v_i);
                return 2;
            }
            break;
        case O_BOOT: if (!count_option("--bootstrap", optarg, 0, 100000, "replicates", &a->o.bootstrap)) return 2; break;
        case O_BLOCK: if (!count_option("--block", optarg, 1, 1000000, "rows", &a->o.block)) return 2; break;
        case O_SEED:
            if (!cli_parse_int("--seed", optarg, &n)) return 2;
            if (n < 0) {
                cli_error("fit", "--seed %ld: must be >= 0", n);
                return 2;
            }
            a->o.seed = (unsigned long)n;
            break;
        case O_OUT: a->out = optarg; break;
        case O_SIM: a->simulate = true; break;
        case O_BED: a->bed = optarg; break;
        default: return cli_usage_error("fit", argv, HELP);
        }
    }
    if (optind >= argc) {
        cli_error("fit", "a trajectory file (FILE.csv) is required");
        fputs(HELP, stderr);
        return 2;
    }
    if (optind + 1 < argc) {
        cli_error("fit", "unexpected argument '%s'", argv[optind + 1]);
        return 2;
    }
    a->file = argv[optind];
    return -1;
}

int cmd_fit(int argc, char **argv)
{
    fit_args a = {0};
    idm_trajectory_fit_options_default(&a.o);
    cli_common c = {.threads = -1};
    int rc = parse(argc, argv, &a, &c);
    if (rc >= 0)
        return rc;
    if (isnan(a.o.d) || isnan(a.o.mass)) {
        cli_error("fit", "--d (the projectile diameter, m) and --mass (kg) are required");
        return 2;
    }
    if (a.o.d > 1) {
        cli_error("fit", "--d %g: a projectile diameter beyond 1 m; give it in metres", a.o.d);
        return 2;
    }
    if (a.simulate && (!a.out || isnan(a.o.rho_ratio))) {
        cli_error("fit", "--simulate needs --out DIR (for the run and the figure) and --rho-ratio R (the projectile "
                         "of the simulation)");
        return 2;
    }
    if (a.bed && !a.simulate) {
        cli_error("fit", "--bed applies to --simulate only");
        return 2;
    }
    if (a.out) {
        if (!cli_output_ok("fit", "--out", a.out, true, NULL))
            return 2;
        if (!folder_empty_or_absent(a.out)) {
            cli_error("fit", "--out '%s': exists and is not an empty folder (nothing is overwritten: give a new "
                             "folder)", a.out);
            return 2;
        }
    }
    idm_params p;
    if ((rc = cli_load_params(&c, &p)))
        return rc;
    a.o.gravity = p.integration.gravity;
    /* --bed: an existing one is an input, read (and refused) before any work;
     * a new one an output that may replace nothing */
    idm_bed given = {0};
    bool have_bed = false;
    struct stat sb;
    const idm__input_ref inputs[] = {{"the trajectory file", a.file}, {"--config", c.config}, {NULL, NULL}};
    if (a.bed && lstat(a.bed, &sb) == 0) {
        if ((rc = cli_load_bed("fit", a.bed, &given)))
            return rc;
        have_bed = true;
    } else if (a.bed && !cli_output_ok("fit", "--bed", a.bed, false, inputs)) {
        return 2;
    }

    idm_trajectory tr;
    idm_status st = idm_trajectory_load_csv(a.file, &tr);
    if (st != IDM_OK) {
        idm_bed_free(&given);
        return cli_report_input("fit", st);
    }
    idm_trajectory_fit_result r;
    if ((st = idm_trajectory_fit(&tr, &a.o, &r)) != IDM_OK) {
        idm_bed_free(&given);
        idm_trajectory_free(&tr);
        return cli_report("fit", st);
    }
    simulation sim;
    memset(&sim, 0, sizeof sim);
    if (!c.json)
        print_text(&a, &tr, &r);
    fflush(stdout);
    int status = 0;
    if (a.out) {
        if (mkdir(a.out, 0777) != 0 && errno != EEXIST) {
            cli_error("fit", "cannot create the folder '%s': %s", a.out, strerror(errno));
            idm_bed_free(&given);
            idm_trajectory_free(&tr);
            return 1;
        }
        if (a.simulate) {
            status = simulate(&a, &p, &r, have_bed ? &given : NULL, c.quiet || c.json, &sim);
            if (sim.ran && !c.json)
                print_simulation(&sim, &r);
        }
        cJSON *j = fit_json(&a, &tr, &r, &sim);
        char path[4200];
        snprintf(path, sizeof path, "%s/fit.json", a.out);
        if ((st = write_tables(a.out, &tr, &r)) != IDM_OK || (st = idm__write_json(path, j, "fit report")) != IDM_OK ||
            (st = write_script(a.out, &a, &tr, &r, &sim)) != IDM_OK) {
            cJSON_Delete(j);
            idm_bed_free(&given);
            idm_trajectory_free(&tr);
            return cli_report("fit", st);
        }
        cJSON_Delete(j);
        const bool drawn = draw(a.out) == 0;
        if (!c.json && !c.quiet)
            printf("  wrote %s/{fit.csv,curve.csv,fit.json,fit.gp}%s\n", a.out,
                   drawn ? " and fit.png" : "; gnuplot could not draw fit.png (see gnuplot.log)");
    }
    if (c.json)
        cli_print_json(fit_json(&a, &tr, &r, &sim));
    idm_bed_free(&given);
    idm_trajectory_free(&tr);
    return status;
}
