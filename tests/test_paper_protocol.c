/* Figs. 4-7 by the paper's protocols (paper_protocol.h) on synthetic runs
 * made from eq. (4.2) itself with known a_z = 1.2, a_v = 0.6 (not the
 * paper's): then at every fixed depth F_z/m = a_z g z/(R d) and
 * d_1 = R d/a_v exactly, so each figure's coefficient is known by hand:
 *   d_1 of fig. 5a = 20 mm / 0.6, c of figs. 5b and 5c = 1/0.6, every a_v
 *   0.6, every a_z 1.2 and the intercept of fig. 6a 0;
 * to the window's bias (the mean depth of a window's rows is not exactly
 * its centre: 1 % is asserted, as test_analyze does). The plateau, its
 * bootstrap error (that of a mean: sd sqrt((n - 1)/n)/sqrt(n)) and the use
 * of extra runs are checked by hand too. */
#define _XOPEN_SOURCE 700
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
#include "impactdem/model.h"
#include "impactdem/paper_protocol.h"

static const double A_Z = 1.2, A_V = 0.6, G = 9.8, RHO_G = 2520, DG = 1e-3;
static char root[256];

/* What an unsealed summary (written before summaries were sealed) must
 * carry besides the numbers to count as a result (src/run/run_folder.c). */
#define LEGACY_FIELDS " \"steps\": 1000, \"stop_reason\": \"rest\", \"program_version\": \"0.1.0\", \"parameters\": {}"

/* A run of eq. (4.2): summary.json (with t_first_stop = t_s and
 * z_contact = 0, as the model has them) and, when `series`, series.csv */
static void write_run(const char *dir, double d, double R, double q, bool series, double *ts_over_tau)
{
    char path[512];
    assert_int_equal(mkdir(dir, 0777), 0);
    const double V = sqrt(R * G * d), vi = q * V;
    idm_model m = {d, R, G, A_Z, A_V};
    idm_model_result r;
    assert_int_equal(idm_model_solve(&m, vi, &r), IDM_OK);
    if (ts_over_tau)
        *ts_over_tau = r.t_s / sqrt(R * d / G);
    const double mass = RHO_G * R * M_PI * d * d / 4 * (2.0 / 3.0) * DG, h = vi * vi / (2 * G);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "{\"delta\": %.17g, \"t_s\": %.17g, \"v_i\": %.17g, \"v_i_requested\": %.17g, \"h\": %.17g, \"H\": %.17g,\n"
               " \"rise\": 0, \"d\": %.17g, \"rho_ratio\": %.17g, \"grain_density\": %g, \"grain_diameter\": %g,\n"
               " \"gravity\": %g, \"mass_model\": \"slab\", \"projectile_mass\": %.17g, \"t_first_stop\": %.17g,\n"
               " \"z_first_stop\": %.17g, \"z_contact\": 0,\n" LEGACY_FIELDS "}\n",
            r.delta, r.t_s, vi, vi, h, h + r.delta, d, R, RHO_G, DG, G, mass, r.t_s, r.delta);
    fclose(f);
    if (!series)
        return;
    enum { ROWS = 4000 };
    static double t[ROWS], z[ROWS], v[ROWS];
    for (int k = 0; k < ROWS; k++)
        t[k] = r.t_s * k / (ROWS - 1.0);
    assert_int_equal(idm_model_trajectory(&m, vi, t, ROWS, z, v, NULL), IDM_OK);
    snprintf(path, sizeof path, "%s/series.csv", dir);
    f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "t,z,v,a,f_x,f_y,contacts,grain_kinetic_energy\n");
    for (int k = 0; k < ROWS; k++) {
        const double a = G - A_Z * G * z[k] / (R * d) - A_V * v[k] * v[k] / (R * d);
        fprintf(f, "%.17g,%.17g,%.17g,%.17g,0,%.17g,10,0\n", t[k], z[k], v[k], a, mass * (G - a));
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

/* the groups of the figures: d = 20 mm at rho_g fast enough for 50 mm, the
 * rho_g diameters of fig. 5b, the densities of fig. 5c */
static const struct {
    double d, R;
} GROUPS[] = {{0.02, 1}, {0.03, 1}, {0.04, 1}, {0.07, 1}, {0.02, 2}, {0.02, 3}};
static const double SPEEDS[] = {1, 3, 6, 9, 12, 15}; /* planned v_i/V */
enum { NG = sizeof GROUPS / sizeof GROUPS[0], NS = sizeof SPEEDS / sizeof SPEEDS[0] };
static double ts_over_tau[NG][NS];

static void folder(char *out, size_t size, const char *name)
{
    snprintf(out, size, "%s/%s", root, name);
    assert_int_equal(mkdir(out, 0777), 0);
}

/* `which`: 0 every group with series; 1 the rho_g groups of d > 20 mm without
 * series (and no cache); 2 only those groups, with series (the extras) */
static void write_set(const char *dir, int which)
{
    for (int g = 0; g < NG; g++) {
        const bool wide = GROUPS[g].d > 0.025 && GROUPS[g].R == 1;
        if (which == 2 && !wide)
            continue;
        for (int s = 0; s < NS; s++) {
            char run[400];
            snprintf(run, sizeof run, "%s/g%d_s%d", dir, g, s);
            write_run(run, GROUPS[g].d, GROUPS[g].R, SPEEDS[s], !(which == 1 && wide), &ts_over_tau[g][s]);
        }
    }
}

static int setup(void **state)
{
    (void)state;
    snprintf(root, sizeof root, "/tmp/idm_test_protocol_%d", (int)getpid());
    return mkdir(root, 0777);
}

static int teardown(void **state)
{
    (void)state;
    return nftw(root, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
}

static void run_protocol(const char *dir, const char *extra_dir, idm_paper_protocol *p)
{
    idm_run_set set, extra = {0};
    assert_int_equal(idm_runs_load(dir, &set), IDM_OK);
    if (extra_dir)
        assert_int_equal(idm_runs_load(extra_dir, &extra), IDM_OK);
    idm_protocol_options o;
    idm_protocol_options_default(&o);
    o.bootstrap = 400;
    assert_int_equal(idm_paper_protocol_run(&set, extra_dir ? &extra : NULL, &o, p), IDM_OK);
    idm_runs_free(&set);
    idm_runs_free(&extra);
}

static void near(const idm_protocol_value *v, double expected, double rel, const char *what)
{
    if (!v->ok)
        fail_msg("%s undetermined: %s", what, v->reason);
    if (!(fabs(v->value - expected) <= rel * fabs(expected)))
        fail_msg("%s = %.6g, expected %.6g within %g", what, v->value, expected, rel);
}

static void coefficients_of_eq_4_2_recovered(void **state)
{
    (void)state;
    char dir[300];
    folder(dir, sizeof dir, "all");
    write_set(dir, 0);
    idm_paper_protocol p;
    run_protocol(dir, NULL, &p);
    const idm_protocol_value *v = p.value;
    near(&v[IDM_PROTOCOL_D1_FIG5A], 0.02 / A_V, 0.01, "d_1 of fig. 5a");
    near(&v[IDM_PROTOCOL_D1_OVER_D_FIG5A], 1 / A_V, 0.01, "d_1/d of fig. 5a");
    near(&v[IDM_PROTOCOL_C_FIG5B], 1 / A_V, 0.01, "c of fig. 5b");
    near(&v[IDM_PROTOCOL_C_FIG5C], 1 / A_V, 0.01, "c of fig. 5c");
    near(&v[IDM_PROTOCOL_AV_FIG5A], A_V, 0.01, "a_v of fig. 5a");
    near(&v[IDM_PROTOCOL_AV_FIG5B], A_V, 0.01, "a_v of fig. 5b");
    near(&v[IDM_PROTOCOL_AV_FIG5C], A_V, 0.01, "a_v of fig. 5c");
    near(&v[IDM_PROTOCOL_AZ_FIG6A], A_Z, 0.01, "a_z of fig. 6a");
    near(&v[IDM_PROTOCOL_AZ_FIG6A_ORIGIN], A_Z, 0.01, "a_z of fig. 6a through 0");
    near(&v[IDM_PROTOCOL_AZ_FIG6B], A_Z, 0.01, "a_z of fig. 6b");
    near(&v[IDM_PROTOCOL_AZ_FIG6C], A_Z, 0.01, "a_z of fig. 6c");
    /* the intercept of fig. 6a against the scale of F_z/m there (a_z g z/(R d) at 50 mm) */
    assert_true(v[IDM_PROTOCOL_FZ0_FIG6A].ok);
    assert_true(fabs(v[IDM_PROTOCOL_FZ0_FIG6A].value) < 0.01 * A_Z * G * 0.05 / 0.02);
    /* fig. 5a at the three depths; fig. 5b: four diameters at 20 mm */
    assert_int_equal(v[IDM_PROTOCOL_D1_FIG5A].n, 3);
    assert_int_equal(v[IDM_PROTOCOL_C_FIG5B].n, 4);
    assert_int_equal(v[IDM_PROTOCOL_C_FIG5C].n, 3);
    /* the plateau by hand: runs planned above v_i/V = 2 */
    double y[NG * NS];
    int n = 0;
    for (int g = 0; g < NG; g++)
        for (int s = 0; s < NS; s++)
            if (SPEEDS[s] > 2)
                y[n++] = ts_over_tau[g][s];
    double mean = 0, ss = 0;
    for (int k = 0; k < n; k++)
        mean += y[k] / n;
    for (int k = 0; k < n; k++)
        ss += (y[k] - mean) * (y[k] - mean);
    const double sd = sqrt(ss / (n - 1));
    near(&v[IDM_PROTOCOL_PLATEAU], mean, 1e-12, "t_s plateau");
    assert_int_equal(v[IDM_PROTOCOL_PLATEAU].n, n);
    assert_true(fabs(v[IDM_PROTOCOL_PLATEAU].se_fit - sd / sqrt(n)) < 1e-12);
    /* the bootstrap of a mean: sd sqrt((n - 1)/n) / sqrt(n), to its Monte Carlo error (400 replicates: ~4 %) */
    const double boot = sd * sqrt((n - 1.0) / n) / sqrt(n);
    assert_true(fabs(v[IDM_PROTOCOL_PLATEAU].se_boot - boot) < 0.15 * boot);
    /* first stops are the maxima here, and z(0) = 0: the same numbers */
    near(&v[IDM_PROTOCOL_FIRST_STOP_PLATEAU], mean, 1e-12, "first-stop plateau");
    assert_true(v[IDM_PROTOCOL_KAPPA].ok && v[IDM_PROTOCOL_KAPPA_CONTACT].ok);
    assert_true(fabs(v[IDM_PROTOCOL_KAPPA].value - v[IDM_PROTOCOL_KAPPA_CONTACT].value) < 1e-12);
    assert_int_equal(p.runs_with_first_stop, NG * NS);
    /* every determined value has a bootstrap error, from half the replicates at least (fig. 6a needs three
     * depths, each reached by three runs: resamples often lack them) */
    for (int q = 0; q < IDM_PROTOCOL_VALUES; q++)
        if (v[q].ok && q != IDM_PROTOCOL_KAPPA && q != IDM_PROTOCOL_KAPPA_CONTACT)
            if (!(isfinite(v[q].se_boot) && v[q].boot_ok >= 200))
                fail_msg("%s: bootstrap %d of 400, se %g", p.name[q], v[q].boot_ok, v[q].se_boot);
    idm_paper_protocol_free(&p);
}

/* Runs without series or points (the grid's d > 20 mm runs, whose series
 * were not kept) leave fig. 5b undetermined; the same impacts again with
 * their series, as extras, give it back exactly; extras never replace a
 * depth a main run of the same impact knows. */
static void extra_runs_fill_missing_depths_only(void **state)
{
    (void)state;
    char main_dir[300], extra_dir[300], all_dir[300];
    folder(main_dir, sizeof main_dir, "main");
    write_set(main_dir, 1);
    folder(extra_dir, sizeof extra_dir, "extra");
    write_set(extra_dir, 2);
    idm_paper_protocol p, q, all;
    run_protocol(main_dir, NULL, &p);
    assert_false(p.value[IDM_PROTOCOL_C_FIG5B].ok);
    run_protocol(main_dir, extra_dir, &q);
    folder(all_dir, sizeof all_dir, "all2");
    write_set(all_dir, 0);
    run_protocol(all_dir, NULL, &all);
    assert_true(q.value[IDM_PROTOCOL_C_FIG5B].ok);
    assert_true(fabs(q.value[IDM_PROTOCOL_C_FIG5B].value - all.value[IDM_PROTOCOL_C_FIG5B].value) < 1e-12);
    assert_int_equal(q.extra_runs, 3 * NS);
    /* every figure point names its run, a main or an extra one, after both
     * sets are freed (run_protocol frees them, as the CLI does before it
     * draws): the group it was written for is the point's d and rho */
    assert_true(q.n_points > 0);
    for (int k = 0; k < q.n_points; k++) {
        int g = -1, sp = -1;
        assert_int_equal(sscanf(q.points[k].run, "g%d_s%d", &g, &sp), 2);
        assert_true(g >= 0 && g < NG && sp >= 0 && sp < NS);
        assert_float_equal(q.points[k].d, GROUPS[g].d, 1e-15);
        assert_float_equal(q.points[k].rho_ratio, GROUPS[g].R, 1e-15);
    }
    /* the plateau is the main runs' only */
    assert_true(fabs(q.value[IDM_PROTOCOL_PLATEAU].value - p.value[IDM_PROTOCOL_PLATEAU].value) < 1e-15);
    /* an extra set of the d = 20 mm group (known in main) changes nothing of fig. 5a */
    idm_paper_protocol r;
    run_protocol(main_dir, all_dir, &r);
    assert_true(fabs(r.value[IDM_PROTOCOL_D1_FIG5A].value - q.value[IDM_PROTOCOL_D1_FIG5A].value) < 1e-15);
    idm_paper_protocol_free(&p);
    idm_paper_protocol_free(&q);
    idm_paper_protocol_free(&r);
    idm_paper_protocol_free(&all);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(coefficients_of_eq_4_2_recovered),
        cmocka_unit_test(extra_runs_fill_missing_depths_only),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
