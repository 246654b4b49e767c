/* The sweep analysis on a synthetic directory whose runs are generated from
 * eq. (4.2) itself with known a_z = 1.2, a_v = 0.6 (not the paper's 1, 0.8):
 * 3 groups (d, rho/rho_g) = (20 mm, 1), (40 mm, 1), (20 mm, 3) x 4 impact
 * speeds v_i/V = 0.5, 1.5, 3, 5, i.e. 12 runs, plus one failed run
 * (failed.json) and one run with a broken summary.json, in nested folders.
 * The analysis must recover a_z and a_v through the window means and line
 * fits of figs. 4-6, alpha and the t_s plateau equal to the same fits done
 * here by hand, and count the failed and skipped runs. */
#define _XOPEN_SOURCE 700
#include <cJSON.h>
#include <ftw.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cmocka.h>

#include "impactdem/analyze.h"
#include "impactdem/fit.h"
#include "impactdem/model.h"

static const double A_Z = 1.2, A_V = 0.6, G = 9.8, RHO_G = 2520, DG = 1e-3;
static const double GROUP_D[3] = {0.02, 0.04, 0.02}, GROUP_R[3] = {1, 1, 3};
static const double SPEEDS[4] = {0.5, 1.5, 3, 5}; /* v_i / V */

static char root[256];

/* What an unsealed summary (written before summaries were sealed) must
 * carry besides the numbers to count as a result (src/run/run_folder.c). */
#define LEGACY_FIELDS " \"steps\": 1000, \"stop_reason\": \"rest\", \"program_version\": \"0.1.0\", \"parameters\": {}"

static void write_run(const char *dir, double d, double R, double vi)
{
    assert_int_equal(mkdir(dir, 0777), 0);
    idm_model m = {d, R, G, A_Z, A_V};
    idm_model_result r;
    assert_int_equal(idm_model_solve(&m, vi, &r), IDM_OK);
    const double mass = RHO_G * R * M_PI * d * d / 4 * (2.0 / 3.0) * DG, h = vi * vi / (2 * G);
    char path[512];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "{\"delta\": %.17g, \"t_s\": %.17g, \"v_i\": %.17g, \"h\": %.17g, \"H\": %.17g, \"rise\": 0,\n"
               " \"d\": %.17g, \"rho_ratio\": %.17g, \"grain_density\": %g, \"grain_diameter\": %g, \"gravity\": %g,\n"
               " \"mass_model\": \"slab\", \"projectile_mass\": %.17g, \"extra\": [1, 2],\n" LEGACY_FIELDS "}\n",
            r.delta, r.t_s, vi, h, h + r.delta, d, R, RHO_G, DG, G, mass);
    fclose(f);
    enum { ROWS = 2000, AFTER = 50 };
    double t[ROWS + AFTER], z[ROWS + AFTER], v[ROWS + AFTER];
    for (int k = 0; k < ROWS + AFTER; k++)
        t[k] = r.t_s * k / (ROWS - 1.0);
    assert_int_equal(idm_model_trajectory(&m, vi, t, ROWS + AFTER, z, v, NULL), IDM_OK);
    snprintf(path, sizeof path, "%s/series.csv", dir);
    f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "t,z,v,a,f_x,f_y,contacts,grain_kinetic_energy\n");
    for (int k = 0; k < ROWS + AFTER; k++) {
        bool moving = t[k] < r.t_s;
        double a = moving ? G - A_Z * G * z[k] / (R * d) - A_V * v[k] * v[k] / (R * d) : 0.0;
        fprintf(f, "%.17g,%.17g,%.17g,%.17g,0,%.17g,%d,0\n", t[k], z[k], v[k], a, mass * (G - a), 10);
    }
    fclose(f);
}

static int rm_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw)
{
    (void)sb;
    (void)flag;
    (void)ftw;
    return remove(path);
}

static int setup(void **state)
{
    (void)state;
    snprintf(root, sizeof root, "/tmp/idm_test_analyze_XXXXXX");
    if (!mkdtemp(root))
        return -1;
    char dir[512];
    snprintf(dir, sizeof dir, "%s/runs", root);
    mkdir(dir, 0777);
    for (int g = 0; g < 3; g++)
        for (int k = 0; k < 4; k++) {
            double V = sqrt(GROUP_R[g] * G * GROUP_D[g]);
            /* half the runs one level deeper, to exercise the recursive search */
            snprintf(dir, sizeof dir, "%s/%sg%d_v%d", root, k % 2 ? "runs/" : "", g, k);
            write_run(dir, GROUP_D[g], GROUP_R[g], SPEEDS[k] * V);
        }
    snprintf(dir, sizeof dir, "%s/runs/crashed", root);
    mkdir(dir, 0777);
    snprintf(dir, sizeof dir, "%s/runs/crashed/failed.json", root);
    FILE *f = fopen(dir, "w");
    fprintf(f, "{\"error\": \"numerical instability\"}\n");
    fclose(f);
    snprintf(dir, sizeof dir, "%s/broken", root);
    mkdir(dir, 0777);
    snprintf(dir, sizeof dir, "%s/broken/summary.json", root);
    f = fopen(dir, "w");
    fprintf(f, "{\"delta\": 0.01, \"t_s\": \n");
    fclose(f);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    return nftw(root, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
}

/* least-squares slope by the closed form */
/* A fresh folder beside the shared runs (root + suffix), and its removal. */
static void make_folder(char *dir, size_t size, const char *suffix)
{
    snprintf(dir, size, "%s_%s", root, suffix);
    assert_int_equal(mkdir(dir, 0777), 0);
}

static void remove_folder(const char *dir)
{
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    assert_int_equal(system(cmd), 0);
}

static double slope_of(const double *x, const double *y, int n)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; i++) {
        sx += x[i];
        sy += y[i];
        sxx += x[i] * x[i];
        sxy += x[i] * y[i];
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

static void recovers_model_coefficients(void **state)
{
    (void)state;
    idm_run_set set;
    assert_int_equal(idm_runs_load(root, &set), IDM_OK);
    assert_int_equal(set.n, 12);
    assert_int_equal(set.n_failed, 1);
    assert_int_equal(set.n_skipped, 1);
    assert_string_equal(set.failed[0], "runs/crashed");
    assert_string_equal(set.skipped[0].dir, "broken");
    assert_non_null(strstr(set.skipped[0].reason, "summary.json"));

    idm_analysis_options o;
    idm_analysis_options_default(&o);
    o.depths[0] = 0.5;
    o.depths[1] = 0.8;
    o.depths[2] = 1.1;
    idm_analysis a;
    assert_int_equal(idm_analysis_run(&set, &o, &a), IDM_OK);
    assert_int_equal(a.runs, 12);
    assert_int_equal(a.failed, 1);
    assert_int_equal(a.skipped, 1);
    assert_int_equal(a.n_groups, 3);
    for (int i = 0; i < set.n; i++)
        assert_true(a.series_ok[i]);

    print_message("a_z = %.4f +- %.4f (n %d), a_v = %.4f +- %.4f (n %d)\n", a.a_z.value, a.a_z.se, a.a_z.n,
                  a.a_v.value, a.a_v.se, a.a_v.n);
    assert_true(a.a_z.ok && a.a_v.ok);
    assert_int_equal(a.a_z.n, 9); /* 3 groups x 3 depths, all reached by the 4 runs */
    assert_true(fabs(a.a_z.value / A_Z - 1) < 0.01);
    assert_true(fabs(a.a_v.value / A_V - 1) < 0.01);
    for (int j = 0; j < a.n_fits; j++) {
        const idm_force_fit *f = &a.fits[j];
        assert_true(f->ok);
        assert_int_equal(f->n, 4);
        /* d_1 = rho d / (rho_g a_v) */
        const idm_run_group *g = &a.groups[f->group];
        assert_true(fabs(f->d1 / (g->rho_ratio * g->d / A_V) - 1) < 0.02);
    }
    /* d_1/d at rho = rho_g: 1/a_v */
    assert_true(a.d1_over_d.ok);
    assert_int_equal(a.d1_over_d.n, 2);
    assert_true(fabs(a.d1_over_d.value * A_V - 1) < 0.05);

    /* alpha: the same log-log slope by hand over the 8 runs at rho = rho_g */
    double x[12], y[12], ts[12];
    int n = 0, np = 0;
    for (int i = 0; i < set.n; i++) {
        const idm_run *r = &set.runs[i];
        if (r->rho_ratio == 1) {
            x[n] = log(r->H / r->d);
            y[n] = log(r->delta / r->d);
            n++;
        }
        if (r->v_i / sqrt(r->rho_ratio * r->gravity * r->d) > 2)
            ts[np++] = r->t_s / sqrt(r->rho_ratio * r->d / r->gravity);
    }
    assert_int_equal(n, 8);
    assert_true(a.alpha.ok);
    assert_int_equal(a.alpha.n, 8);
    assert_true(fabs(a.alpha.value - slope_of(x, y, n)) < 1e-9);
    assert_true(a.alpha.se > 0);
    print_message("alpha = %.4f +- %.4f, beta = %.4f +- %.4f, A = %.4f\n", a.alpha.value, a.alpha.se, a.beta.value,
                  a.beta.se, a.A.value);
    assert_true(a.beta.ok && a.A.ok && a.alpha_joint.ok && a.beta_joint.ok);

    /* plateau: mean and standard error of t_s/tau_z over the 6 runs with v_i/V > 2 */
    assert_int_equal(np, 6);
    double mean = 0, ss = 0;
    for (int i = 0; i < np; i++)
        mean += ts[i] / np;
    for (int i = 0; i < np; i++)
        ss += (ts[i] - mean) * (ts[i] - mean);
    assert_true(a.ts_plateau.ok);
    assert_int_equal(a.ts_plateau.n, 6);
    assert_true(fabs(a.ts_plateau.value - mean) < 1e-9);
    assert_true(fabs(a.ts_plateau.se - sqrt(ss / (np - 1) / np)) < 1e-9);
    /* where it starts: the fit library's hinge over every run's (v_i/V, t_s/tau_z), called here by hand */
    double vx[12], ty[12];
    for (int i = 0; i < set.n; i++) {
        const idm_run *r = &set.runs[i];
        vx[i] = r->v_i / sqrt(r->rho_ratio * r->gravity * r->d);
        ty[i] = r->t_s / sqrt(r->rho_ratio * r->d / r->gravity);
    }
    idm_onset_fit of;
    assert_int_equal(idm_fit_plateau_onset(vx, ty, set.n, &of), IDM_OK);
    print_message("plateau from v_i/V = %.4g [%.4g, %.4g]\n", a.ts_start.onset.value, a.ts_start.lo, a.ts_start.hi);
    assert_true(a.ts_start.onset.ok);
    assert_int_equal(a.ts_start.onset.n, 12);
    assert_float_equal(a.ts_start.onset.value, of.onset, 0);
    assert_float_equal(a.ts_start.onset.se, of.onset_se, 0);
    assert_float_equal(a.ts_start.plateau, of.plateau, 0);
    /* eq. (4.2) fitted to the depths: the runs are its exact solutions */
    assert_true(a.a_z_depth.ok && a.a_v_depth.ok);
    assert_int_equal(a.a_z_depth.n, 12);
    assert_float_equal(a.a_z_depth.value, A_Z, 1e-7);
    assert_float_equal(a.a_v_depth.value, A_V, 1e-7);
    assert_true(a.depth_fit_rms < 1e-8);
    assert_true(a.check_depth.ok && a.check_depth.delta_max_abs < 1e-7 && a.check_depth.t_s_max_abs < 1e-6);
    /* no bed names: each run is its own packing, and the delete-one
     * jackknife of a mean is sd/sqrt(n) exactly */
    assert_int_equal(a.ts_plateau.jackknife_beds, 6);
    assert_true(fabs(a.ts_plateau.se_jackknife - a.ts_plateau.se) < 1e-12);

    /* eq. (4.2) with the fitted coefficients reproduces its own data */
    assert_true(a.check_fitted.ok && a.check_paper.ok);
    assert_int_equal(a.check_fitted.n, 12);
    print_message("model check fitted: t_s max |err| %.4f, delta max |err| %.4f; paper: t_s %.3f, delta %.3f\n",
                  a.check_fitted.t_s_max_abs, a.check_fitted.delta_max_abs, a.check_paper.t_s_max_abs,
                  a.check_paper.delta_max_abs);
    assert_true(a.check_fitted.t_s_max_abs < 0.01 && a.check_fitted.delta_max_abs < 0.01);
    assert_float_equal(a.check_fitted.t_s_within, 1.0, 0);
    assert_true(a.check_paper.t_s_max_abs > a.check_fitted.t_s_max_abs);

    /* fig. 1: the 30 mm, rho = rho_g, 1 m/s run does not exist; closest is a 40 mm or 20 mm run at rho_g */
    assert_true(a.fig1_run >= 0);
    assert_float_equal(set.runs[a.fig1_run].rho_ratio, 1.0, 0);
    assert_true(a.fig4_group >= 0);
    assert_float_equal(a.groups[a.fig4_group].d, 0.02, 1e-12);
    assert_float_equal(a.groups[a.fig4_group].rho_ratio, 1.0, 0);

    /* JSON: the keys, a null with a reason nowhere here, and the counts */
    char *js = idm_analysis_json(&set, &a);
    assert_non_null(js);
    cJSON *j = cJSON_Parse(js);
    free(js);
    assert_non_null(j);
    const char *keys[] = {"alpha", "beta", "A", "alpha_joint", "beta_joint", "a_z", "a_v", "d1_over_d", "ts_plateau",
                          "ts_plateau_start"};
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
        const cJSON *e = cJSON_GetObjectItemCaseSensitive(j, keys[k]);
        assert_true(cJSON_IsObject(e));
        assert_true(cJSON_IsNumber(cJSON_GetObjectItemCaseSensitive(e, "value")));
        assert_true(cJSON_IsNumber(cJSON_GetObjectItemCaseSensitive(e, "stderr")));
        assert_true(cJSON_IsNumber(cJSON_GetObjectItemCaseSensitive(e, "n")));
    }
    assert_int_equal(cJSON_GetObjectItemCaseSensitive(j, "runs")->valueint, 12);
    assert_int_equal(cJSON_GetObjectItemCaseSensitive(j, "failed")->valueint, 1);
    assert_int_equal(cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(j, "fig7")), 12);
    cJSON_Delete(j);

    /* figure files, without drawing */
    char out[512];
    snprintf(out, sizeof out, "%s/analysis/sub", root);
    assert_int_equal(idm_analysis_write_figures(&set, &a, out, NULL), IDM_OK);
    const char *files[] = {"fig1.csv", "fig2.csv", "fig3.csv", "fig4.csv", "fig5.csv", "fig6.csv", "fig7.csv",
                           "fig7_model.csv", "fig1.gp", "fig4.gp", "fig7.gp", "analysis.json"};
    for (size_t k = 0; k < sizeof files / sizeof files[0]; k++) {
        char p[600];
        snprintf(p, sizeof p, "%s/%s", out, files[k]);
        assert_int_equal(access(p, R_OK), 0);
    }
    /* a second load ignores the analysis folder (no summary.json there) */
    idm_run_set again;
    assert_int_equal(idm_runs_load(root, &again), IDM_OK);
    assert_int_equal(again.n, 12);
    idm_runs_free(&again);

    idm_analysis_free(&a);
    idm_runs_free(&set);
}

static void too_few_runs_give_null(void **state)
{
    (void)state;
    idm_run_set set;
    assert_int_equal(idm_runs_load(root, &set), IDM_OK);
    /* keep only the 4 runs of the (20 mm, 3) group: no rho = rho_g run, one density */
    int k = 0;
    for (int i = 0; i < set.n; i++) {
        if (set.runs[i].rho_ratio == 3) {
            idm_run t = set.runs[k];
            set.runs[k] = set.runs[i];
            set.runs[i] = t;
            k++;
        }
    }
    int all = set.n;
    set.n = 4;
    assert_int_equal(k, 4);
    idm_analysis_options o;
    idm_analysis_options_default(&o);
    idm_analysis a;
    assert_int_equal(idm_analysis_run(&set, &o, &a), IDM_OK);
    /* alpha at the runs' one density (issue 33): the line of log(delta/d) on log(H/d) by hand */
    double lx[4], ly[4];
    for (int i = 0; i < 4; i++) {
        lx[i] = log(set.runs[i].H / set.runs[i].d);
        ly[i] = log(set.runs[i].delta / set.runs[i].d);
    }
    assert_true(a.alpha.ok);
    assert_true(fabs(a.alpha_rho_ratio - 3.0) < 1e-12);
    assert_true(fabs(a.alpha.value - slope_of(lx, ly, 4)) < 1e-10);
    assert_false(a.beta.ok);
    assert_false(a.A.ok); /* one density ratio: beta undetermined */
    assert_false(a.d1_over_d.ok);
    char *js = idm_analysis_json(&set, &a);
    cJSON *j = cJSON_Parse(js);
    free(js);
    const cJSON *beta = cJSON_GetObjectItemCaseSensitive(j, "beta");
    assert_true(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(beta, "value")));
    assert_true(cJSON_IsString(cJSON_GetObjectItemCaseSensitive(beta, "reason")));
    cJSON_Delete(j);
    idm_analysis_free(&a);
    set.n = all;
    idm_runs_free(&set);
}

/* A summary.json of one repetition of an impact, scaled by the factors
 * given, on bed seed `seed` at x0. */
static void write_run_rising(const char *dir, double d, double R, double vi, double sd, double st, int seed, double x0,
                             double rise_over_delta)
{
    assert_int_equal(mkdir(dir, 0777), 0);
    const double delta = 0.8 * d * sd, ts = 0.1 * st, h = vi * vi / (2 * G);
    char path[512];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "{\"delta\": %.17g, \"t_s\": %.17g, \"v_i\": %.17g, \"v_i_requested\": %.17g, \"h\": %.17g,\n"
               " \"H\": %.17g, \"rise\": %.17g, \"d\": %.17g, \"rho_ratio\": %.17g, \"grain_density\": %g,\n"
               " \"grain_diameter\": %g, \"gravity\": %g, \"mass_model\": \"slab\", \"projectile_mass\": 0.01,\n"
               " \"x0\": %g, \"bed\": {\"seed\": %d, \"file\": \"some/folder/bed-s%d.h5\"},\n" LEGACY_FIELDS "}\n",
            delta, ts, vi * (1 + 1e-4 * seed), vi, h, h + delta, rise_over_delta * delta, d, R, RHO_G, DG, G, x0, seed,
            seed);
    fclose(f);
}

static void write_repeat(const char *dir, double d, double R, double vi, double sd, double st, int seed, double x0)
{
    write_run_rising(dir, d, R, vi, sd, st, seed, x0, 0.0);
}

/* Repeated impacts: three of one (delta scaled 1 - e, 1, 1 + e; t_s 1 + f,
 * 1, 1 - f) and two of another (delta 1 -+ u, t_s unchanged), beside one
 * impact met once. By hand: sd/mean of delta = sqrt((2 e^2 + 2 u^2) / 3)
 * over 2 + 1 degrees of freedom, of t_s sqrt(2 f^2 / 3). */
static void bed_to_bed_scatter_by_hand(void **state)
{
    (void)state;
    char dir[400], run[480];
    make_folder(dir, sizeof dir, "repeats");
    const double e = 0.06, f = 0.04, u = 0.1;
    const double sd[3] = {1 - e, 1, 1 + e}, st[3] = {1 + f, 1, 1 - f};
    for (int k = 0; k < 3; k++) {
        snprintf(run, sizeof run, "%s/a_s%d", dir, k + 1);
        write_repeat(run, 0.02, 1, 0.9, sd[k], st[k], k + 1, 0.5);
    }
    snprintf(run, sizeof run, "%s/b_x1", dir);
    write_repeat(run, 0.02, 1, 1.8, 1 - u, 1, 1, 0.4);
    snprintf(run, sizeof run, "%s/b_x2", dir);
    write_repeat(run, 0.02, 1, 1.8, 1 + u, 1, 1, 0.6);
    snprintf(run, sizeof run, "%s/alone", dir);
    write_repeat(run, 0.03, 1, 0.9, 1.3, 1.2, 1, 0.5); /* another d: in no set */
    idm_run_set set;
    assert_int_equal(idm_runs_load(dir, &set), IDM_OK);
    assert_int_equal(set.n, 6);
    idm_analysis_options o;
    idm_analysis_options_default(&o);
    idm_analysis a;
    assert_int_equal(idm_analysis_run(&set, &o, &a), IDM_OK);
    assert_int_equal(a.realisation_sets, 2);
    assert_true(a.delta_scatter.ok && a.ts_scatter.ok);
    assert_int_equal(a.delta_scatter.n, 5);
    assert_float_equal(a.delta_scatter.value, sqrt((2 * e * e + 2 * u * u) / 3), 1e-12);
    assert_float_equal(a.ts_scatter.value, sqrt(2 * f * f / 3), 1e-12);
    assert_float_equal(a.delta_scatter.se, a.delta_scatter.value / sqrt(6.0), 1e-12);
    char *js = idm_analysis_json(&set, &a);
    cJSON *j = cJSON_Parse(js);
    free(js);
    const cJSON *ds = cJSON_GetObjectItemCaseSensitive(j, "delta_scatter");
    assert_float_equal(cJSON_GetObjectItemCaseSensitive(ds, "value")->valuedouble, a.delta_scatter.value, 1e-15);
    assert_int_equal(cJSON_GetObjectItemCaseSensitive(ds, "n")->valueint, 5);
    cJSON_Delete(j);
    idm_analysis_free(&a);
    idm_runs_free(&set);
    /* no repeated impact: not determined, with the reason */
    char cmd[1400];
    snprintf(cmd, sizeof cmd, "rm -rf %s/a_s2 %s/a_s3 %s/b_x2", dir, dir, dir);
    assert_int_equal(system(cmd), 0);
    assert_int_equal(idm_runs_load(dir, &set), IDM_OK);
    assert_int_equal(idm_analysis_run(&set, &o, &a), IDM_OK);
    assert_false(a.delta_scatter.ok);
    assert_int_equal(a.realisation_sets, 0);
    assert_non_null(strstr(a.delta_scatter.reason, "repeated"));
    idm_analysis_free(&a);
    idm_runs_free(&set);
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    assert_int_equal(system(cmd), 0);
}

/* The runs under dir (there must be `runs` of them), analysed with the defaults. */
static void analyse_folder(const char *dir, int runs, idm_run_set *set, idm_analysis *a)
{
    assert_int_equal(idm_runs_load(dir, set), IDM_OK);
    assert_int_equal(set->n, runs);
    idm_analysis_options o;
    idm_analysis_options_default(&o);
    assert_int_equal(idm_analysis_run(set, &o, a), IDM_OK);
}

/* A run whose delta and H are given (to rounding: h = H - delta). */
static void write_depth_run(const char *dir, double d, double R, double delta, double H)
{
    write_run_rising(dir, d, R, sqrt(2 * G * (H - delta)), delta / (0.8 * d), 1, 1, 0.5, 0.0);
}

/* Depths made exactly by delta/d = A (rho/rho_g)^beta (H/d)^alpha (d/d_g)^kappa
 * over 3 d x 3 rho x 3 H: the fit with the grain scale returns the four
 * numbers, and with kappa = 0 it finds none. */
static void grain_scale_exponent_recovered(void **state)
{
    (void)state;
    const double A = 0.5, alpha = 0.33, beta = 0.7, kappas[2] = {0.15, 0.0};
    const double ds[3] = {0.02, 0.04, 0.08}, Rs[3] = {0.5, 1, 2}, Hs[3] = {3, 6, 12};
    for (int c = 0; c < 2; c++) {
        char dir[400], run[480];
        snprintf(dir, sizeof dir, "%s_size%d", root, c);
        assert_int_equal(mkdir(dir, 0777), 0);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                for (int k = 0; k < 3; k++) {
                    const double d = ds[i], R = Rs[j], H = Hs[k] * d;
                    const double delta = d * A * pow(R, beta) * pow(H / d, alpha) * pow(d / DG, kappas[c]);
                    snprintf(run, sizeof run, "%s/r%d%d%d", dir, i, j, k);
                    write_depth_run(run, d, R, delta, H);
                }
        idm_run_set set;
        idm_analysis a;
        analyse_folder(dir, 27, &set, &a);
        assert_true(a.size_kappa.ok);
        assert_int_equal(a.size_kappa.n, 27);
        assert_float_equal(a.size_kappa.value, kappas[c], 1e-9);
        assert_float_equal(a.size_alpha.value, alpha, 1e-9);
        assert_float_equal(a.size_beta.value, beta, 1e-9);
        assert_float_equal(a.size_A.value, A, 1e-9);
        assert_true(a.size_kappa.se < 1e-6); /* an exact law: no residual */
        idm_analysis_free(&a);
        idm_runs_free(&set);
        remove_folder(dir);
    }
}

/* The paper's range of d: runs at d = 20 and 40 d_g made exactly by
 * delta/d = 0.6 (H/d)^0.3, and three at 10 d_g on another law (0.45 (H/d)^0.5).
 * Over all nine runs alpha is pulled off 0.3; after the split at [20, 100] d_g
 * (bounds inclusive) the fit is the law's 0.3 again and the three runs are the
 * ones outside. An empty range is refused and leaves the set as it was. */
static void size_range_keeps_reference_runs_out_of_the_fits(void **state)
{
    (void)state;
    char dir[400], run[480];
    snprintf(dir, sizeof dir, "%s_range", root);
    assert_int_equal(mkdir(dir, 0777), 0);
    const double Hs[3] = {3, 6, 12}, ds[2] = {0.02, 0.04};
    for (int k = 0; k < 3; k++) {
        for (int i = 0; i < 2; i++) {
            const double d = ds[i], H = Hs[k] * d;
            snprintf(run, sizeof run, "%s/paper_d%d_H%d", dir, i, k);
            write_depth_run(run, d, 1, d * 0.6 * pow(Hs[k], 0.3), H);
        }
        const double d = 0.01, H = Hs[k] * d;
        snprintf(run, sizeof run, "%s/reference_H%d", dir, k);
        write_depth_run(run, d, 1, d * 0.45 * pow(Hs[k], 0.5), H);
    }
    idm_run_set set, outside;
    idm_analysis a;
    analyse_folder(dir, 9, &set, &a);
    assert_true(a.alpha.ok);
    assert_true(fabs(a.alpha.value - 0.3) > 0.02);
    idm_analysis_free(&a);

    assert_int_equal(idm_runs_split_by_size(&set, 30, 20, &outside), IDM_ERR_ARGUMENT);
    assert_int_equal(set.n, 9);
    assert_int_equal(outside.n, 0);

    assert_int_equal(idm_runs_split_by_size(&set, 20, 100, &outside), IDM_OK);
    assert_int_equal(set.n, 6);
    assert_int_equal(outside.n, 3);
    for (int i = 0; i < outside.n; i++)
        assert_non_null(strstr(outside.runs[i].name, "reference_H"));
    for (int i = 0; i < set.n; i++)
        assert_non_null(strstr(set.runs[i].name, "paper_d"));
    idm_analysis_options o;
    idm_analysis_options_default(&o);
    o.d_over_dg_min = 20;
    o.d_over_dg_max = 100;
    assert_int_equal(idm_analysis_run(&set, &o, &a), IDM_OK);
    assert_true(a.alpha.ok);
    assert_int_equal(a.alpha.n, 6);
    assert_float_equal(a.alpha.value, 0.3, 1e-6);
    /* the JSON says which range the runs were kept to */
    char *js = idm_analysis_json(&set, &a);
    cJSON *j = cJSON_Parse(js);
    const cJSON *range = cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(j, "options"), "d_over_dg_range");
    assert_int_equal(cJSON_GetArraySize(range), 2);
    assert_float_equal(cJSON_GetArrayItem(range, 0)->valuedouble, 20, 0);
    assert_float_equal(cJSON_GetArrayItem(range, 1)->valuedouble, 100, 0);
    cJSON_Delete(j);
    free(js);
    idm_analysis_free(&a);
    idm_runs_free(&outside);

    /* [0, inf) keeps every run */
    assert_int_equal(idm_runs_split_by_size(&set, 0, INFINITY, &outside), IDM_OK);
    assert_int_equal(set.n, 6);
    assert_int_equal(outside.n, 0);
    idm_runs_free(&outside);
    idm_runs_free(&set);
    remove_folder(dir);
}

/* The runs at one friction coefficient kept, the others moved out, both
 * in their order; a coefficient no run can have is refused, the set as it
 * was. */
static void split_by_friction_keeps_one_coefficient(void **state)
{
    (void)state;
    const double mus[5] = {0, 0.3, 0.1, 0.3, 0.30000000000000004};
    idm_run_set set = {0}, other;
    set.runs = calloc(5, sizeof *set.runs);
    assert_non_null(set.runs);
    for (int i = 0; i < 5; i++) {
        char name[16];
        snprintf(name, sizeof name, "r%d", i);
        set.runs[set.n].name = strdup(name);
        set.runs[set.n++].mu = mus[i];
    }
    assert_int_equal(idm_runs_split_by_friction(&set, -0.1, &other), IDM_ERR_ARGUMENT);
    assert_int_equal(idm_runs_split_by_friction(&set, NAN, &other), IDM_ERR_ARGUMENT);
    assert_int_equal(set.n, 5);
    assert_int_equal(idm_runs_split_by_friction(&set, 0.3, &other), IDM_OK);
    assert_int_equal(set.n, 3); /* 0.3 and its neighbour in the last bit */
    assert_string_equal(set.runs[0].name, "r1");
    assert_string_equal(set.runs[1].name, "r3");
    assert_string_equal(set.runs[2].name, "r4");
    assert_int_equal(other.n, 2);
    assert_string_equal(other.runs[0].name, "r0");
    assert_string_equal(other.runs[1].name, "r2");
    idm_runs_free(&other);
    assert_int_equal(idm_runs_split_by_friction(&set, 0, &other), IDM_OK);
    assert_int_equal(set.n, 0);
    assert_int_equal(other.n, 3);
    idm_runs_free(&other);
    idm_runs_free(&set);
}

/* The rise at the end: five runs rising by 0, 0.5, 2, 4 and 30 % of delta.
 * By hand: 3 of 5 reach the 1 % threshold (share 0.6, binomial standard
 * error sqrt(0.6 0.4 / 5)), and the median rise over them is 4 %. */
static void rise_counted_by_hand(void **state)
{
    (void)state;
    char dir[400], run[480];
    make_folder(dir, sizeof dir, "rise");
    const double q[5] = {0, 0.005, 0.02, 0.04, 0.3};
    for (int k = 0; k < 5; k++) {
        snprintf(run, sizeof run, "%s/r%d", dir, k);
        write_run_rising(run, 0.02, 1, 0.3 + 0.4 * k, 1, 1, 1, 0.5, q[k]);
    }
    idm_run_set set;
    idm_analysis a;
    analyse_folder(dir, 5, &set, &a);
    assert_int_equal(a.rise_runs, 5);
    assert_int_equal(a.rising_runs, 3);
    assert_float_equal(a.rising_share, 0.6, 1e-15);
    assert_float_equal(a.rising_share_se, sqrt(0.6 * 0.4 / 5), 1e-15);
    assert_float_equal(a.rise_median, 0.04, 1e-12);
    char *js = idm_analysis_json(&set, &a);
    cJSON *j = cJSON_Parse(js);
    free(js);
    const cJSON *r = cJSON_GetObjectItemCaseSensitive(j, "rise");
    assert_int_equal(cJSON_GetObjectItemCaseSensitive(r, "rising")->valueint, 3);
    assert_float_equal(cJSON_GetObjectItemCaseSensitive(r, "median_over_delta")->valuedouble, 0.04, 1e-12);
    cJSON_Delete(j);
    idm_analysis_free(&a);
    idm_runs_free(&set);
    remove_folder(dir);
}

/* Runs r0 .. r<n-1> of dir lose their series.csv (moved aside): what the
 * analysis reads next is their force_points.json. */
static void put_series_away(const char *dir, int n)
{
    for (int k = 0; k < n; k++) {
        char from[600], to[600];
        snprintf(from, sizeof from, "%s/r%d/series.csv", dir, k);
        snprintf(to, sizeof to, "%s/r%d/series.csv.away", dir, k);
        assert_int_equal(rename(from, to), 0);
    }
}

/* The settling time by hand: series whose depth rises linearly to 0.995
 * delta at t = T, then creeps on to delta at t_s = 3 T (rows every t_s/300,
 * so the crossing of 0.99 delta lies inside the first segment, where linear
 * interpolation is exact): t_99 = T 0.99/0.995 and t_s - t_99 = 3 T - t_99.
 * A fifth run has no series: no t_99. The same numbers come from the
 * trajectory kept in force_points.json once the series are gone. */
static void write_creeping_series(const char *dir, double delta, double T, double mass)
{
    char path[600];
    snprintf(path, sizeof path, "%s/series.csv", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "t,z,v,a,f_x,f_y,contacts,grain_kinetic_energy\n");
    for (int k = 0; k <= 300; k++) {
        const double t = 3 * T * k / 300.0;
        const double z = t <= T ? 0.995 * delta * t / T : delta * (0.995 + 0.005 * (t - T) / (2 * T));
        const double v = t <= T ? 0.995 * delta / T : 0.005 * delta / (2 * T);
        fprintf(f, "%.17g,%.17g,%.17g,0,0,%.17g,3,0\n", t, z, v, mass * G);
    }
    fclose(f);
}

static void settling_time_by_hand(void **state)
{
    (void)state;
    char dir[400], run[480];
    make_folder(dir, sizeof dir, "settle");
    const double d = 0.02, R = 1, delta = 0.02, tau = sqrt(R * d / G), V = sqrt(R * G * d);
    const double u[4] = {1, 1.5, 3, 5}, T[4] = {0.05, 0.06, 0.07, 0.08};
    double t99[4], lag[4];
    for (int k = 0; k < 4; k++) {
        snprintf(run, sizeof run, "%s/r%d", dir, k);
        write_run_rising(run, d, R, u[k] * V, delta / (0.8 * d), 3 * T[k] / 0.1, 1, 0.5, 0.0);
        write_creeping_series(run, delta, T[k], 0.01);
        t99[k] = T[k] * 0.99 / 0.995 / tau;
        lag[k] = 3 * T[k] / tau - t99[k];
    }
    snprintf(run, sizeof run, "%s/no_series", dir);
    write_run_rising(run, d, R, 2.5 * V, 1, 1, 1, 0.5, 0.0);
    for (int pass = 0; pass < 2; pass++) { /* from the series, then from the cache */
        idm_run_set set;
        idm_analysis a;
        analyse_folder(dir, 5, &set, &a);
        assert_int_equal(a.settle_runs, 4);
        for (int i = 0; i < set.n; i++) {
            const int k = strstr(set.runs[i].name, "no_series") ? -1 : set.runs[i].name[1] - '0';
            if (k < 0) {
                assert_true(isnan(a.t_99_over_tau_z[i]));
                continue;
            }
            assert_float_equal(a.t_99_over_tau_z[i], t99[k], 1e-12);
        }
        assert_int_equal(a.settle_lag_n_low, 2);
        assert_int_equal(a.settle_lag_n_high, 2);
        assert_float_equal(a.settle_lag_low, 0.5 * (lag[0] + lag[1]), 1e-9);
        assert_float_equal(a.settle_lag_high, 0.5 * (lag[2] + lag[3]), 1e-9);
        assert_true(a.t99_plateau.ok);
        assert_float_equal(a.t99_plateau.value, 0.5 * (t99[2] + t99[3]), 1e-12);
        assert_float_equal(a.t99_plateau.se, 0.5 * fabs(t99[3] - t99[2]), 1e-12); /* sd/sqrt(2) of two values */
        assert_int_equal(a.check_paper.n_t99, 4);
        char *js = idm_analysis_json(&set, &a);
        cJSON *j = cJSON_Parse(js);
        free(js);
        const cJSON *st = cJSON_GetObjectItemCaseSensitive(j, "settling");
        assert_int_equal(cJSON_GetObjectItemCaseSensitive(st, "runs")->valueint, 4);
        cJSON_Delete(j);
        idm_analysis_free(&a);
        idm_runs_free(&set);
        if (pass == 0)
            put_series_away(dir, 4);
    }
    remove_folder(dir);
}

/* The first stop by hand: v falls linearly from v0 through 0 at T_k to a
 * small bounce (rows every 3 T_k / 301, so T_k lies between rows and linear
 * interpolation in v is exact), rests, then creeps on (v > 0) to the
 * maximum depth at 3 T_k,
 * as frictional runs can. A fifth run's summary.json gives its first stop
 * (T_5) and its series has none: the summary wins. A sixth has neither. The
 * plateau: the mean of T_k / tau_z over the runs with v_i/V > 2. */
static void write_stopping_series(const char *dir, double delta, double T, double mass, bool stops)
{
    char path[600];
    snprintf(path, sizeof path, "%s/series.csv", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "t,z,v,a,f_x,f_y,contacts,grain_kinetic_energy\n");
    const double v0 = 2 * 0.99 * delta / T; /* z(T) = v0 T / 2 = 0.99 delta */
    for (int k = 0; k <= 300; k++) {
        const double t = 3 * T * k / 301.0;
        double z, v;
        if (!stops) {
            z = delta * t / (3 * T), v = delta / (3 * T);
        } else if (t <= 1.2 * T) { /* past T: the small bounce back */
            z = v0 * t * (1 - 0.5 * t / T), v = v0 * (1 - t / T);
        } else if (t <= 2 * T) {
            z = 0.99 * delta * 0.96, v = 0;
        } else {
            z = 0.99 * delta * 0.96 + 0.05 * delta * (t - 2 * T) / T, v = 0.05 * delta / T;
        }
        fprintf(f, "%.17g,%.17g,%.17g,0,0,%.17g,3,0\n", t, z, v, mass * G);
    }
    fclose(f);
}

static void add_first_stop_key(const char *dir, double t_first)
{
    char path[600], text[4096];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    const size_t n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = 0;
    char *end = strrchr(text, '}');
    assert_non_null(end);
    snprintf(end, sizeof text - (size_t)(end - text), ", \"t_first_stop\": %.17g}\n", t_first);
    f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void first_stop_by_hand(void **state)
{
    (void)state;
    char dir[400], run[480];
    make_folder(dir, sizeof dir, "first_stop");
    const double d = 0.02, R = 1, delta = 0.02, tau = sqrt(R * d / G), V = sqrt(R * G * d);
    const double u[5] = {1, 1.5, 3, 5, 2.5}, T[5] = {0.05, 0.06, 0.07, 0.08, 0.065};
    for (int k = 0; k < 5; k++) {
        snprintf(run, sizeof run, "%s/r%d", dir, k);
        write_run_rising(run, d, R, u[k] * V, delta / (0.8 * d), 3 * T[k] / 0.1, 1, 0.5, 0.0);
        write_stopping_series(run, delta, T[k], 0.01, k < 4);
        if (k == 4)
            add_first_stop_key(run, T[k]);
    }
    snprintf(run, sizeof run, "%s/r5", dir);
    write_run_rising(run, d, R, 4 * V, 1, 1, 1, 0.5, 0.0);
    const double on[3] = {T[2] / tau, T[3] / tau, T[4] / tau};
    const double mean = (on[0] + on[1] + on[2]) / 3;
    double ss = 0;
    for (int k = 0; k < 3; k++)
        ss += (on[k] - mean) * (on[k] - mean);
    for (int pass = 0; pass < 2; pass++) { /* from the series, then from the cache */
        idm_run_set set;
        idm_analysis a;
        analyse_folder(dir, 6, &set, &a);
        for (int i = 0; i < set.n; i++) {
            const int k = set.runs[i].name[1] - '0';
            if (k == 5)
                assert_true(isnan(a.t_first_over_tau_z[i]));
            else
                assert_float_equal(a.t_first_over_tau_z[i], T[k] / tau, 1e-9);
        }
        assert_true(a.first_stop_plateau.ok);
        assert_int_equal(a.first_stop_plateau.n, 3);
        assert_float_equal(a.first_stop_plateau.value, mean, 1e-9);
        assert_float_equal(a.first_stop_plateau.se, sqrt(ss / 2 / 3), 1e-9);
        char *js = idm_analysis_json(&set, &a);
        cJSON *j = cJSON_Parse(js);
        free(js);
        const cJSON *st = cJSON_GetObjectItemCaseSensitive(j, "settling");
        const cJSON *fp = cJSON_GetObjectItemCaseSensitive(st, "first_stop_plateau");
        assert_non_null(fp);
        assert_float_equal(cJSON_GetObjectItemCaseSensitive(fp, "value")->valuedouble, mean, 1e-9);
        cJSON_Delete(j);
        idm_analysis_free(&a);
        idm_runs_free(&set);
        if (pass == 0)
            put_series_away(dir, 5);
    }
    remove_folder(dir);
}

/* The bed jackknife by hand: six runs in the plateau (v_i/V = 3) on beds
 * 1, 1, 2, 3, 3, 3 and one below it (v_i/V = 1) on bed 4. The plateau made
 * without each of beds 1-3 is the mean of the other runs; bed 4 holds none
 * of its runs and is not a sample of it: se_J^2 = (2/3) sum (theta_b - mean)^2
 * over the three. Beds 1 and 3 at another x0 are other packings. */
static void bed_jackknife_by_hand(void **state)
{
    (void)state;
    char dir[400], run[480];
    make_folder(dir, sizeof dir, "jack");
    const double d = 0.02, R = 1, V = sqrt(R * G * d), tau = sqrt(R * d / G);
    const int bed[7] = {1, 1, 2, 3, 3, 3, 4};
    const double ts[7] = {0.10, 0.12, 0.11, 0.14, 0.13, 0.16, 0.3}, u[7] = {3, 3, 3, 3, 3, 3, 1};
    for (int k = 0; k < 7; k++) {
        snprintf(run, sizeof run, "%s/r%d", dir, k);
        write_run_rising(run, d, R, u[k] * V, 1, ts[k] / 0.1, bed[k], 0.5, 0.0);
    }
    double theta[3], mean = 0;
    for (int b = 1; b <= 3; b++) {
        double sum = 0;
        int n = 0;
        for (int k = 0; k < 6; k++)
            if (bed[k] != b) {
                sum += ts[k] / tau;
                n++;
            }
        theta[b - 1] = sum / n;
        mean += theta[b - 1] / 3;
    }
    double ss = 0;
    for (int b = 0; b < 3; b++)
        ss += (theta[b] - mean) * (theta[b] - mean);
    idm_run_set set;
    idm_analysis a;
    analyse_folder(dir, 7, &set, &a);
    assert_true(a.ts_plateau.ok);
    assert_int_equal(a.ts_plateau.n, 6);
    assert_int_equal(a.ts_plateau.jackknife_beds, 3);
    assert_float_equal(a.ts_plateau.se_jackknife, sqrt(2.0 / 3.0 * ss), 1e-12);
    idm_analysis_free(&a);
    idm_runs_free(&set);
    /* the same beds at another x0 are other packings: five of them */
    snprintf(run, sizeof run, "%s/r0/summary.json", dir);
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "sed -i 's/\"x0\": 0.5/\"x0\": 0.25/' %s %s/r3/summary.json", run, dir);
    assert_int_equal(system(cmd), 0);
    analyse_folder(dir, 7, &set, &a);
    assert_int_equal(a.ts_plateau.jackknife_beds, 5);
    idm_analysis_free(&a);
    idm_runs_free(&set);
    remove_folder(dir);
}

/* Every series.csv renamed away (a campaign commits force_points.json, not
 * the series): the analysis must be the one made from the series, bit for
 * bit, and a window the cache was not made with must not be served. */
static void rename_series(const char *from, const char *to)
{
    for (int g = 0; g < 3; g++)
        for (int k = 0; k < 4; k++) {
            char a[600], b[600];
            snprintf(a, sizeof a, "%s/%sg%d_v%d/%s", root, k % 2 ? "runs/" : "", g, k, from);
            snprintf(b, sizeof b, "%s/%sg%d_v%d/%s", root, k % 2 ? "runs/" : "", g, k, to);
            assert_int_equal(rename(a, b), 0);
        }
}

static void cached_points_replace_a_missing_series(void **state)
{
    (void)state;
    idm_run_set set;
    assert_int_equal(idm_runs_load(root, &set), IDM_OK);
    idm_analysis_options o;
    idm_analysis_options_default(&o);
    o.depths[0] = 0.5;
    o.depths[1] = 0.8;
    o.depths[2] = 1.1;
    idm_analysis from_series, from_cache, other_window;
    assert_int_equal(idm_analysis_run(&set, &o, &from_series), IDM_OK); /* writes force_points.json */
    assert_true(from_series.n_points >= 24 && from_series.a_z.ok && from_series.fig1_run >= 0);
    rename_series("series.csv", "series.csv.away");
    assert_int_equal(idm_analysis_run(&set, &o, &from_cache), IDM_OK);
    for (int i = 0; i < set.n; i++)
        assert_null(from_cache.series_problem[i]);
    assert_int_equal(from_cache.n_points, from_series.n_points);
    for (int k = 0; k < from_series.n_points; k++) {
        const idm_force_point *p = &from_cache.points[k], *q = &from_series.points[k];
        assert_int_equal(p->run, q->run);
        assert_int_equal(p->depth_index, q->depth_index);
        assert_int_equal(p->rows, q->rows);
        const double pv[4] = {p->depth, p->v2, p->reduced_accel, p->z_mean};
        const double qv[4] = {q->depth, q->v2, q->reduced_accel, q->z_mean};
        assert_memory_equal(pv, qv, sizeof pv);
    }
    assert_memory_equal(&from_cache.a_z.value, &from_series.a_z.value, sizeof(double));
    assert_memory_equal(&from_cache.a_v.se, &from_series.a_v.se, sizeof(double));
    assert_int_equal(from_cache.fig1_run, from_series.fig1_run); /* its z(t), thinned, is in the cache */
    /* the thinned z(t) keeps the rows around the crossings of 0.99 delta and
     * v = 0 (2050 rows thinned to ~400: the crossings fall between kept rows) */
    int settled = 0;
    for (int i = 0; i < set.n; i++) {
        assert_memory_equal(&from_cache.t_99_over_tau_z[i], &from_series.t_99_over_tau_z[i], sizeof(double));
        assert_memory_equal(&from_cache.t_first_over_tau_z[i], &from_series.t_first_over_tau_z[i], sizeof(double));
        settled += isfinite(from_series.t_99_over_tau_z[i]);
    }
    assert_int_equal(settled, set.n);
    o.window = 0.2;
    assert_int_equal(idm_analysis_run(&set, &o, &other_window), IDM_OK);
    assert_int_equal(other_window.n_points, 0);
    assert_false(other_window.a_z.ok);
    assert_non_null(other_window.series_problem[0]);
    rename_series("series.csv.away", "series.csv");
    idm_analysis_free(&from_series);
    idm_analysis_free(&from_cache);
    idm_analysis_free(&other_window);
    idm_runs_free(&set);
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    const long n = ftell(f);
    rewind(f);
    char *b = calloc((size_t)n + 1, 1);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    return b;
}

static void same_force_points(const idm_analysis *a, const idm_analysis *b)
{
    assert_int_equal(a->n_points, b->n_points);
    for (int k = 0; k < a->n_points; k++) {
        const double av[3] = {a->points[k].depth, a->points[k].v2, a->points[k].reduced_accel};
        const double bv[3] = {b->points[k].depth, b->points[k].v2, b->points[k].reduced_accel};
        assert_memory_equal(av, bv, sizeof av);
    }
    assert_memory_equal(&a->a_z.value, &b->a_z.value, sizeof(double));
    assert_memory_equal(&a->a_v.value, &b->a_v.value, sizeof(double));
}

/* An analysis at other depths adds them to each run's force_points.json
 * (the earlier depths stay servable), and one with another window leaves
 * the file byte for byte as it was. */
static void cache_grows_with_depths_and_ignores_other_windows(void **state)
{
    (void)state;
    idm_run_set set;
    assert_int_equal(idm_runs_load(root, &set), IDM_OK);
    idm_analysis_options def, other_depths, other_window;
    idm_analysis_options_default(&def);
    other_depths = def;
    other_depths.depths[0] = 0.6;
    other_depths.depths[1] = 0.9;
    other_depths.depths[2] = 1.2;
    other_window = def;
    other_window.window = 0.2;
    idm_analysis a_def, a_depths, a_window, c_def, c_depths;
    assert_int_equal(idm_analysis_run(&set, &def, &a_def), IDM_OK);
    assert_int_equal(idm_analysis_run(&set, &other_depths, &a_depths), IDM_OK);
    assert_true(a_def.a_z.ok && a_depths.a_z.ok && a_def.n_points >= 24);
    char path[600];
    snprintf(path, sizeof path, "%s/g0_v0/force_points.json", root);
    char *before = slurp(path);
    assert_int_equal(idm_analysis_run(&set, &other_window, &a_window), IDM_OK);
    assert_true(a_window.n_points >= 24 && a_window.a_z.ok); /* made from the series */
    char *after = slurp(path);
    assert_string_equal(before, after);
    free(before);
    free(after);
    rename_series("series.csv", "series.csv.away");
    assert_int_equal(idm_analysis_run(&set, &def, &c_def), IDM_OK);
    assert_int_equal(idm_analysis_run(&set, &other_depths, &c_depths), IDM_OK);
    rename_series("series.csv.away", "series.csv");
    same_force_points(&c_def, &a_def);
    same_force_points(&c_depths, &a_depths);
    idm_analysis_free(&a_def);
    idm_analysis_free(&a_depths);
    idm_analysis_free(&a_window);
    idm_analysis_free(&c_def);
    idm_analysis_free(&c_depths);
    idm_runs_free(&set);
}

static void missing_directory_is_an_error(void **state)
{
    (void)state;
    idm_run_set set;
    assert_int_equal(idm_runs_load("/nonexistent/idm/dir", &set), IDM_ERR_IO);
    assert_non_null(strstr(idm_last_error(), "/nonexistent/idm/dir"));
}

/* Points a figure script draws: its terminal made SVG, run through gnuplot,
 * and the point markers counted after the SVG's definitions (-1: gnuplot
 * missing or failed). */
static int drawn_points(const char *dir, const char *fig)
{
    char cmd[1400];
    snprintf(cmd, sizeof cmd,
             "cd '%s' && command -v gnuplot > /dev/null && "
             "sed -e \"s/^set terminal pngcairo.*/set terminal svg size 900,650/\" -e \"s/^set output '%s.png'/set output '%s.svg'/\" "
             "%s.gp > %s_svg.gp && gnuplot %s_svg.gp 2> %s_svg.log && sed -n '/<\\/defs>/,$p' %s.svg | grep -o '#gpPt' | wc -l",
             dir, fig, fig, fig, fig, fig, fig, fig);
    FILE *p = popen(cmd, "r");
    if (!p)
        return -1;
    int n = -1;
    if (fscanf(p, "%d", &n) != 1)
        n = -1;
    return pclose(p) == 0 ? n : -1;
}

/* Every figure with data draws its DEM points on a one-density input (all
 * runs at the steel ball's 7800/2520 of issue 33: gnuplot's logarithmic
 * colour range of rho/rho_g is then empty, and it drew no point) and on
 * a one-run input (figs. 4 and 6 need three runs per line; their points
 * are still drawn). */
static void figures_draw_points_with_one_density_and_one_run(void **state)
{
    (void)state;
    char dir[300], figs[400];
    make_folder(dir, sizeof dir, "one_density");
    const double ds[2] = {0.02, 0.04};
    for (int k = 0; k < 2; k++)
        for (int s = 0; s < 4; s++) {
            char run[400];
            snprintf(run, sizeof run, "%s/d%g_v%d", dir, 1e3 * ds[k], s);
            write_run(run, ds[k], 7800.0 / 2520.0, SPEEDS[s] * sqrt(7800.0 / 2520.0 * ds[k] * G));
        }
    idm_run_set set;
    idm_analysis a;
    analyse_folder(dir, 8, &set, &a);
    snprintf(figs, sizeof figs, "%s/figs", dir);
    assert_int_equal(idm_analysis_write_figures(&set, &a, figs, NULL), IDM_OK);
    if (drawn_points(figs, "fig2") < 0) {
        print_message("gnuplot missing: figure test skipped\n");
    } else {
        /* fig. 2 and alpha at the one density the runs have (none at rho_g) */
        assert_true(a.alpha.ok && fabs(a.alpha_rho_ratio - 7800.0 / 2520.0) < 1e-12);
        static const char *const with_points[] = {"fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig7b"};
        for (size_t k = 0; k < sizeof with_points / sizeof with_points[0]; k++) {
            const int n = drawn_points(figs, with_points[k]);
            if (n < 1)
                fail_msg("%s draws %d points on a one-density input", with_points[k], n);
        }
    }
    idm_analysis_free(&a);
    idm_runs_free(&set);
    remove_folder(dir);

    make_folder(dir, sizeof dir, "one_run");
    char run[400];
    snprintf(run, sizeof run, "%s/only", dir);
    write_run(run, 0.03, 2.0, 3 * sqrt(2.0 * 0.03 * G));
    analyse_folder(dir, 1, &set, &a);
    assert_int_equal(idm_analysis_write_figures(&set, &a, figs, NULL), IDM_OK);
    if (drawn_points(figs, "fig2") >= 0) {
        static const char *const with_points[] = {"fig4", "fig7", "fig7b"}; /* fig. 3 needs alpha: 3 runs */
        for (size_t k = 0; k < sizeof with_points / sizeof with_points[0]; k++) {
            const int n = drawn_points(figs, with_points[k]);
            if (n < 1)
                fail_msg("%s draws %d points on a one-run input", with_points[k], n);
        }
    }
    idm_analysis_free(&a);
    idm_runs_free(&set);
    remove_folder(dir);

    /* no run yet (a campaign's part not started): every script still runs,
     * fig. 7b drawing the paper's eq. (4.2), which needs no run */
    make_folder(dir, sizeof dir, "no_run");
    analyse_folder(dir, 0, &set, &a);
    assert_int_equal(idm_analysis_write_figures(&set, &a, figs, NULL), IDM_OK);
    if (drawn_points(figs, "fig2") >= 0) {
        const char *const *names;
        const int n_figs = idm_analysis_figure_names(&a, &names);
        for (int k = 0; k < n_figs; k++)
            if (drawn_points(figs, names[k]) < 0)
                fail_msg("gnuplot fails on %s.gp without runs", names[k]);
    }
    idm_analysis_free(&a);
    idm_runs_free(&set);
    remove_folder(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(recovers_model_coefficients),
        cmocka_unit_test(too_few_runs_give_null),
        cmocka_unit_test(bed_to_bed_scatter_by_hand),
        cmocka_unit_test(rise_counted_by_hand),
        cmocka_unit_test(settling_time_by_hand),
        cmocka_unit_test(first_stop_by_hand),
        cmocka_unit_test(bed_jackknife_by_hand),
        cmocka_unit_test(grain_scale_exponent_recovered),
        cmocka_unit_test(size_range_keeps_reference_runs_out_of_the_fits),
        cmocka_unit_test(split_by_friction_keeps_one_coefficient),
        cmocka_unit_test(cached_points_replace_a_missing_series),
        cmocka_unit_test(cache_grows_with_depths_and_ignores_other_windows),
        cmocka_unit_test(missing_directory_is_an_error),
        cmocka_unit_test(figures_draw_points_with_one_density_and_one_run),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
