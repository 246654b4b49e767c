/* Sweep plans: value lists and ranges, the refusals (with file:line), the
 * expansion into runs and beds, and the eq. (2.1) depth estimate against a
 * hand-computed value. No simulation is run. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cmocka.h>

#include "impactdem/sweep.h"
#include "run/sweep_internal.h"

static const char *write_plan(const char *text)
{
    static char path[64];
    snprintf(path, sizeof path, "/tmp/idm_test_sweep_plan_%d.ini", (int)getpid());
    FILE *f = fopen(path, "w");
    fputs(text, f);
    fclose(f);
    return path;
}

static void expect_refused(const char *text, const char *needle)
{
    const char *path = write_plan(text);
    idm_sweep_plan plan;
    assert_int_equal(idm_sweep_plan_load(path, &plan), IDM_ERR_CONFIG);
    print_message("refused: %s\n", idm_last_error());
    if (!strstr(idm_last_error(), needle))
        fail_msg("message '%s' lacks '%s'", idm_last_error(), needle);
    assert_null(plan.runs);
    unlink(path);
}

static void value_lists_and_ranges(void **st)
{
    (void)st;
    double v[32];
    int n;
    assert_int_equal(idm_sweep_parse_values("0.02, 0.03,0.05", "t", v, 32, &n), IDM_OK);
    assert_int_equal(n, 3);
    assert_true(v[0] == 0.02 && v[1] == 0.03 && v[2] == 0.05);
    /* a range includes its stop, values without accumulated rounding noise */
    assert_int_equal(idm_sweep_parse_values("0.02:0.07:0.01", "t", v, 32, &n), IDM_OK);
    assert_int_equal(n, 6);
    for (int i = 0; i < 6; i++)
        assert_true(v[i] == 0.02 + 0.01 * i || fabs(v[i] - (0.02 + 0.01 * i)) < 1e-15);
    assert_true(v[5] == 0.07);
    /* a range that does not land on stop, mixed with numbers, a trailing comma */
    assert_int_equal(idm_sweep_parse_values("1, 2:3.5:1, 7,", "t", v, 32, &n), IDM_OK);
    assert_int_equal(n, 4);
    assert_true(v[0] == 1 && v[1] == 2 && v[2] == 3 && v[3] == 7);
    assert_int_equal(idm_sweep_parse_values("5:5:1", "t", v, 32, &n), IDM_OK);
    assert_int_equal(n, 1);
    /* refusals */
    assert_int_equal(idm_sweep_parse_values("0.02:0.01:0.01", "here", v, 32, &n), IDM_ERR_CONFIG);
    assert_non_null(strstr(idm_last_error(), "stop is below start"));
    assert_non_null(strstr(idm_last_error(), "here"));
    assert_int_equal(idm_sweep_parse_values("0:1:0", "t", v, 32, &n), IDM_ERR_CONFIG);
    assert_non_null(strstr(idm_last_error(), "step must be > 0"));
    assert_int_equal(idm_sweep_parse_values("0:1:-1", "t", v, 32, &n), IDM_ERR_CONFIG);
    assert_int_equal(idm_sweep_parse_values("0:1", "t", v, 32, &n), IDM_ERR_CONFIG);
    assert_non_null(strstr(idm_last_error(), "bad range"));
    assert_int_equal(idm_sweep_parse_values("0:1:2:3", "t", v, 32, &n), IDM_ERR_CONFIG);
    assert_int_equal(idm_sweep_parse_values("a:1:0.1", "t", v, 32, &n), IDM_ERR_CONFIG);
    assert_int_equal(idm_sweep_parse_values("1,,2", "t", v, 32, &n), IDM_ERR_CONFIG);
    assert_int_equal(idm_sweep_parse_values("1, abc", "t", v, 32, &n), IDM_ERR_CONFIG);
    assert_non_null(strstr(idm_last_error(), "'abc'"));
    assert_int_equal(idm_sweep_parse_values("", "t", v, 32, &n), IDM_ERR_CONFIG);
    assert_int_equal(idm_sweep_parse_values("inf", "t", v, 32, &n), IDM_ERR_CONFIG);
    assert_int_equal(idm_sweep_parse_values("0:100:1", "t", v, 32, &n), IDM_ERR_CONFIG);
    assert_non_null(strstr(idm_last_error(), "more than 32"));
}

/* Eq. (2.1) for d = 30 mm, rho = rho_g, v_i = 1 m/s, g = 9.8: h = 1/19.6 m;
 * x = delta/d solves x = 0.92 (h/d + x)^0.31. Fixed-point by hand:
 * x = 1.27 -> 1.2894 -> 1.29197 -> 1.29232 -> 1.29237: x = 1.2924, delta = 38.77 mm. */
static void depth_estimate_by_hand(void **st)
{
    (void)st;
    double delta = idm_sweep_depth_estimate(0.03, 1.0, 1.0, 9.8);
    print_message("delta = %.8g m\n", delta);
    assert_true(fabs(delta / 0.03 - 1.2924) < 2e-4);
    /* it solves the equation */
    double h = 1.0 / 19.6;
    assert_true(fabs(delta - 0.03 * 0.92 * pow((h + delta) / 0.03, 0.31)) < 1e-12);
    /* no fall height: delta/d = (A R^beta)^(1/(1-alpha)) */
    double d0 = idm_sweep_depth_estimate(0.02, 4.0, 0.0, 9.8);
    assert_true(fabs(d0 / 0.02 - pow(0.92 * pow(4.0, 0.74), 1.0 / 0.69)) < 1e-10);
    /* deeper for faster and denser projectiles */
    assert_true(idm_sweep_depth_estimate(0.03, 1.0, 2.0, 9.8) > delta);
    assert_true(idm_sweep_depth_estimate(0.03, 2.0, 1.0, 9.8) > delta);
    assert_true(isnan(idm_sweep_depth_estimate(-1, 1, 1, 9.8)));
    assert_true(isnan(idm_sweep_depth_estimate(0.03, 1, 1, 0)));
}

/* The kappa law for the paper grid's d = 70 mm, rho_g, v_i = 4.97 m/s:
 * x = 0.489 70^0.146 (h/d + x)^0.346, h = 4.97^2/19.6 m; iterated by hand
 * (python, 200 steps) x = 2.5897, delta = 181.3 mm, against 182.9 mm
 * measured and 163.9 mm from eq. (2.1); with no fall height x =
 * (0.489 20^0.146)^(1/0.654) at d = 20 mm. */
static void kappa_depth_estimate_by_hand(void **st)
{
    (void)st;
    const double delta = idm_sweep_depth_estimate_kappa(0.07, 70, 1.0, 4.97, 9.8);
    assert_true(fabs(delta / 0.07 - 2.58965) < 1e-4);
    const double h = 4.97 * 4.97 / 19.6;
    assert_true(fabs(delta - 0.07 * 0.489 * pow(70, 0.146) * pow((h + delta) / 0.07, 0.346)) < 1e-12);
    const double d0 = idm_sweep_depth_estimate_kappa(0.02, 20, 1.0, 0.0, 9.8);
    assert_true(fabs(d0 / 0.02 - pow(0.489 * pow(20, 0.146), 1.0 / 0.654)) < 1e-10);
    assert_true(delta > idm_sweep_depth_estimate(0.07, 1.0, 4.97, 9.8));
    assert_true(isnan(idm_sweep_depth_estimate_kappa(0.07, 0, 1, 1, 9.8)));
}

static void effective_ratio_of_mass_models(void **st)
{
    (void)st;
    idm_params p;
    idm_params_default(&p);
    assert_true(fabs(idm_sweep_effective_ratio(&p, 0.03, 2.0) - 2.0) < 1e-12);
    p.mass.model = IDM_MASS_SPHERE;
    assert_true(fabs(idm_sweep_effective_ratio(&p, 0.03, 2.0) - 2.0 * 30.0) < 1e-9); /* R d / d_g */
}

static void plan_expands_in_order(void **st)
{
    (void)st;
    const char *path = write_plan("; a comment\n"
                                  "[sweep]\n"
                                  "d = 0.02:0.03:0.01\n"
                                  "rho_ratio = 1, 2\n"
                                  "vi = 0.5,\n"
                                  "     1.5\n"
                                  "seeds = 1, 2\n"
                                  "[sweep.second]\n"
                                  "d = 0.02\n"
                                  "rho_ratio = 1\n"
                                  "vi_over_V = 1\n"
                                  "x0 = 0.4\n"
                                  "[sweep.dup]\n"
                                  "d = 0.02\n"
                                  "rho_ratio = 1\n"
                                  "vi = 0.5\n"
                                  "[contact]\n"
                                  "gamma = 0.05\n"
                                  "[mass]\n"
                                  "model = slab\n"
                                  "[impact]\n"
                                  "max_time = 0.5 ; inline comment\n"
                                  "[bed]\n"
                                  "width_factor = 10\n"
                                  "margin_factor = 2\n"
                                  "fill_fraction = 0.5\n");
    idm_sweep_plan plan;
    assert_int_equal(idm_sweep_plan_load(path, &plan), IDM_OK);
    assert_int_equal(plan.n_series, 3);
    assert_int_equal(plan.n_runs, 2 * 2 * 2 * 2 + 1); /* the [sweep.dup] run is a duplicate */
    assert_int_equal(plan.n_duplicates, 1);
    assert_true(plan.params.contact.gamma == 0.05);
    assert_true(plan.params.impact.max_time == 0.5);
    assert_true(plan.params.bed.fill_fraction == 0.5);
    assert_true(plan.rules.width_factor == 10 && plan.rules.margin_factor == 2);
    /* order: d outermost, then rho, vi, x0, seed */
    assert_string_equal(plan.runs[0].name, "d20_rho1_v0.5_x0.5_s1");
    assert_string_equal(plan.runs[1].name, "d20_rho1_v0.5_x0.5_s2");
    assert_string_equal(plan.runs[2].name, "d20_rho1_v1.5_x0.5_s1");
    assert_string_equal(plan.runs[4].name, "d20_rho2_v0.5_x0.5_s1");
    assert_string_equal(plan.runs[8].name, "d30_rho1_v0.5_x0.5_s1");
    /* vi_over_V: V = sqrt(9.8 * 0.02) = 0.4427 m/s, rounded to 4 digits */
    assert_string_equal(plan.runs[16].name, "d20_rho1_v0.4427_x0.4_s1");
    assert_true(plan.runs[16].vi == 0.4427);
    assert_int_equal(plan.runs[16].series, 1);
    /* beds: one per (d, seed); widths 10 d; the height serves the deepest run */
    assert_int_equal(plan.n_beds, 4);
    for (int i = 0; i < plan.n_runs; i++) {
        const idm_sweep_run *r = &plan.runs[i];
        const idm_sweep_bed *b = &plan.beds[r->bed];
        assert_true(fabs(b->width - 10 * r->d) < 1e-12);
        assert_true(b->seed == r->seed);
        assert_true(b->height >= r->delta_estimate + 2 * r->d - 1e-12);
        assert_true(b->height >= 2 * r->d);
        assert_true(r->cost > 0 && r->sim_time > 0 && r->sim_time <= 0.5);
    }
    const idm_sweep_bed *b0 = &plan.beds[plan.runs[0].bed];
    /* the deepest run on the d = 20 mm bed: rho = 2, v_i = 1.5 m/s */
    double deepest = idm_sweep_depth_estimate(0.02, 2.0, 1.5, 9.8);
    assert_true(fabs(b0->deepest - deepest) < 1e-12);
    assert_true(fabs(b0->height - ceil((deepest + 0.04) * 2000 - 1e-6) / 2000) < 1e-12);
    assert_string_equal(b0->tag, "w200_h100.5_s1"); /* deepest 60.5 mm + 2 d */
    idm_sweep_plan_free(&plan);
    unlink(path);
}

static void min_width_shares_a_bed(void **st)
{
    (void)st;
    const char *path = write_plan("[sweep]\nd = 0.004, 0.005\nrho_ratio = 1\nvi = 0.3, 0.8\n"
                                  "[bed]\nmin_width = 0.04\nmin_height_factor = 3\n"
                                  "[impact]\nmax_time = 0.02\n");
    idm_sweep_plan plan;
    assert_int_equal(idm_sweep_plan_load(path, &plan), IDM_OK);
    assert_int_equal(plan.n_runs, 4);
    assert_int_equal(plan.n_beds, 1);
    assert_true(fabs(plan.beds[0].width - 0.04) < 1e-12);
    assert_int_equal(plan.beds[0].n_runs, 4);
    /* the depth is capped by the free fall from v_i within impact.max_time */
    for (int i = 0; i < plan.n_runs; i++) {
        const idm_sweep_run *r = &plan.runs[i];
        assert_true(r->delta_estimate <= r->vi * 0.02 + 0.5 * 9.8 * 0.02 * 0.02 + 1e-15);
        assert_true(plan.beds[0].height >= 3 * r->d);
    }
    idm_sweep_plan_free(&plan);
    unlink(path);
}

/* mu as a grid axis: one run per coefficient (names with _mu<M>, a series
 * without mu named as before), frictional beds one per coefficient
 * (tags with _mu<M>), frictionless beds ([bed] frictionless) one for all,
 * each prepared with the friction the rule says */
static void mu_axis_and_frictionless_beds(void **st)
{
    (void)st;
    const char *base = "[sweep.rough]\nd = 0.004\nrho_ratio = 1\nvi = 0.3, 0.8\nmu = 0, 0.3\nseeds = 1, 2\n"
                       "[sweep.plain]\nd = 0.004\nrho_ratio = 1\nvi = 0.3\n"
                       "[bed]\nmin_width = 0.04\n%s[impact]\nmax_time = 0.02\n";
    char text[600];
    snprintf(text, sizeof text, base, "");
    const char *path = write_plan(text);
    idm_sweep_plan plan;
    assert_int_equal(idm_sweep_plan_load(path, &plan), IDM_OK);
    assert_int_equal(plan.n_runs, 9);
    /* d, rho_ratio, mu, v_i, x0, seed: mu before the speeds */
    assert_string_equal(plan.runs[0].name, "d4_rho1_v0.3_x0.5_s1_mu0");
    assert_string_equal(plan.runs[1].name, "d4_rho1_v0.3_x0.5_s2_mu0");
    assert_string_equal(plan.runs[2].name, "d4_rho1_v0.8_x0.5_s1_mu0");
    assert_string_equal(plan.runs[4].name, "d4_rho1_v0.3_x0.5_s1_mu0.3");
    assert_string_equal(plan.runs[8].name, "d4_rho1_v0.3_x0.5_s1");
    assert_true(plan.runs[4].mu == 0.3 && isnan(plan.runs[8].mu));
    assert_int_equal(plan.n_beds, 5); /* 2 seeds x (mu 0, mu 0.3), and seed 1 with the plan's own */
    char tag[64];
    const idm_sweep_bed *rough = &plan.beds[plan.runs[4].bed], *plain = &plan.beds[plan.runs[8].bed];
    snprintf(tag, sizeof tag, "w40_h%g_s1_mu0.3", 1e3 * rough->height);
    assert_string_equal(rough->tag, tag);
    snprintf(tag, sizeof tag, "w40_h%g_s1", 1e3 * plain->height);
    assert_string_equal(plain->tag, tag);
    idm_params p = plan.params;
    idm__sweep_bed_friction(&plan, plan.runs[4].bed, &p);
    assert_true(p.friction.mu == 0.3);
    /* a bed written before the friction rules' keys (read as LAMMPS's
     * rules: interpolate_start false, reset_with_dashpot true), or with
     * either rule alone changed: the mu = 0 packing still serves, the
     * frictional one is made again */
    for (int frictional = 0; frictional < 2; frictional++)
        for (int legacy = 1; legacy < 4; legacy++) { /* bit 0: the start rule, bit 1: the reset */
            const int b = plan.runs[frictional ? 4 : 0].bed;
            idm_bed old = {0};
            old.n = plan.beds[b].grains;
            old.width = plan.beds[b].width;
            old.params = plan.params;
            idm__sweep_bed_friction(&plan, b, &old.params);
            old.params.bed.seed = plan.beds[b].seed;
            old.params.friction.interpolate_start = !(legacy & 1);
            old.params.friction.reset_with_dashpot = (legacy & 2) != 0;
            char why[300];
            const bool refused = idm__sweep_bed_refused(&plan, b, &old, why, sizeof why);
            print_message("mu %g bed, LAMMPS's rules %d: %s\n", old.params.friction.mu, legacy,
                          refused ? why : "reused");
            assert_true(refused == (frictional == 1));
            old.params.friction.interpolate_start = true;
            old.params.friction.reset_with_dashpot = false;
            assert_false(idm__sweep_bed_refused(&plan, b, &old, why, sizeof why));
        }
    idm_sweep_plan_free(&plan);
    snprintf(text, sizeof text, base, "frictionless = true\n[friction]\nmu = 0.2\nmu_wall = 0.1\n");
    path = write_plan(text);
    assert_int_equal(idm_sweep_plan_load(path, &plan), IDM_OK);
    assert_int_equal(plan.n_runs, 9);
    assert_int_equal(plan.n_beds, 2); /* one per seed */
    snprintf(tag, sizeof tag, "w40_h%g_s1", 1e3 * plan.beds[plan.runs[4].bed].height);
    assert_string_equal(plan.beds[plan.runs[4].bed].tag, tag);
    assert_int_equal(plan.runs[4].bed, plan.runs[8].bed);
    p = plan.params;
    idm__sweep_bed_friction(&plan, plan.runs[4].bed, &p);
    assert_true(p.friction.mu == 0 && p.friction.mu_wall == 0 && p.friction.mu_projectile == 0 &&
                p.friction.mu_roll == 0);
    idm_sweep_plan_free(&plan);
    unlink(path);
    /* a coefficient the engine refuses, alone or with the plan's other keys */
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\nmu = -0.5\n", ":5: friction.mu = -0.5 is out of range");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\nmu = 0, 0.5\n[friction]\nmu = 0.2\nmu_roll = 0.1\n",
                   ":5: mu = 0: friction.mu_roll = 0.1 without friction");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\n[bed]\nfrictionless = maybe\n",
                   ":6: bed.frictionless = 'maybe' must be true or false");
}

/* The bed height a run needs, restated from docs/sweeps.md */
static double height_needed(const idm_sweep_run *r, double margin, double min_factor)
{
    return fmax(r->delta_estimate + margin * r->d, min_factor * r->d);
}

static double up_to_half_mm(double h)
{
    return ceil(h * 2000.0 - 1e-6) / 2000.0;
}

static void height_tiers_split_a_deep_bed(void **st)
{
    (void)st;
    const char *grid = "[sweep.light]\nd = 0.02\nrho_ratio = 0.5\nvi_over_V = 1\n"
                       "[sweep.mid]\nd = 0.02\nrho_ratio = 2\nvi_over_V = 2\n"
                       "[sweep.heavy]\nd = 0.02\nrho_ratio = 6\nvi_over_V = 6\n";
    char text[512];
    idm_sweep_plan one, three;
    snprintf(text, sizeof text, "%s", grid);
    const char *path = write_plan(text);
    assert_int_equal(idm_sweep_plan_load(path, &one), IDM_OK);
    assert_int_equal(one.n_beds, 1);
    snprintf(text, sizeof text, "%s[bed]\nheight_tiers = 3\n", grid);
    path = write_plan(text);
    assert_int_equal(idm_sweep_plan_load(path, &three), IDM_OK);
    assert_int_equal(three.n_runs, 3);
    /* the needs (delta_est + 1.5 d, at least 2 d) are about 40.1, 85.6 and
     * 338.3 mm: with H the deepest, 40.1 <= H/4, H/4 < 85.6 <= H/2, so one
     * run per tier, each bed as deep as its run needs */
    assert_int_equal(three.n_beds, 3);
    const double H = height_needed(&three.runs[2], 1.5, 2.0);
    assert_true(fabs(one.beds[0].height - up_to_half_mm(H)) < 1e-12);
    for (int i = 0; i < 3; i++) {
        const idm_sweep_run *r = &three.runs[i];
        const idm_sweep_bed *b = &three.beds[r->bed];
        const double need = height_needed(r, 1.5, 2.0);
        assert_true(fabs(b->height - up_to_half_mm(need)) < 1e-12);
        assert_int_equal(b->n_runs, 1);
        assert_true(fabs(b->width - 0.16) < 1e-12);
        assert_true(r->cost < one.runs[i].cost || i == 2);
    }
    assert_true(height_needed(&three.runs[0], 1.5, 2.0) <= H / 4);
    assert_true(height_needed(&three.runs[1], 1.5, 2.0) > H / 4);
    assert_true(height_needed(&three.runs[1], 1.5, 2.0) <= H / 2);
    assert_string_equal(three.beds[three.runs[2].bed].tag, "w160_h338.5_s1");
    idm_sweep_plan_free(&one);
    idm_sweep_plan_free(&three);
    unlink(path);
}

static void height_tiers_that_round_together_are_one_bed(void **st)
{
    (void)st;
    /* needs = 20 d (margin 0, slow throws): 81.1, 81.4 and 324.8 mm, H/4 =
     * 81.2 mm: the first is in tier 2, the second in tier 1, and both round
     * up to 81.5 mm, so they must share one bed */
    const char *path = write_plan("[sweep]\nd = 0.004055, 0.00407, 0.01624\nrho_ratio = 1\nvi = 0.2\n"
                                  "[bed]\nmin_width = 0.14\nmargin_factor = 0\nmin_height_factor = 20\n"
                                  "height_tiers = 3\n");
    idm_sweep_plan plan;
    assert_int_equal(idm_sweep_plan_load(path, &plan), IDM_OK);
    assert_int_equal(plan.n_runs, 3);
    for (int i = 0; i < 3; i++)
        assert_true(plan.runs[i].delta_estimate < 20 * plan.runs[i].d);
    assert_int_equal(plan.n_beds, 2);
    assert_int_equal(plan.runs[0].bed, plan.runs[1].bed);
    assert_int_equal(plan.beds[plan.runs[0].bed].n_runs, 2);
    assert_string_equal(plan.beds[plan.runs[0].bed].tag, "w140_h81.5_s1");
    assert_string_equal(plan.beds[plan.runs[2].bed].tag, "w140_h325_s1");
    idm_sweep_plan_free(&plan);
    unlink(path);
}

static void refusals_name_file_and_line(void **st)
{
    (void)st;
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\n[contact]\ngama = 0.1\n", ":6: unknown key 'gama'");
    /* a 4 m projectile: its bed (8 d = 32 m wide, at least 2 d deep) holds
     * over 2.7e8 grains of 1 mm, a count once past int (the fuzzer's find) */
    expect_refused("[sweep]\nd = 4\nrho_ratio = 2\nvi = 0.4, 1, 140\n", "(over 1e8)");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\n[nope]\nx = 1\n", ":6: unknown section [nope]");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nspeed = 1\n", ":4: unknown key 'speed' in section [sweep]");
    expect_refused("[sweep]\nd = 0.03:0.02:0.01\nrho_ratio = 1\nvi = 1\n", ":2: d: bad range");
    expect_refused("[sweep]\nd = 0.02:0.03:0\nrho_ratio = 1\nvi = 1\n", ":2: d: bad range");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\nd = 0.03\n", ":5: 'd' is given twice in [sweep] (first at line 2)");
    expect_refused("[sweep]\nd = -0.02\nrho_ratio = 1\nvi = 1\n", ":2: impact.diameter = -0.02 is out of range");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\nx0 = 1.5\n", ":5: impact.x0 = 1.5 is out of range");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\nseeds = 1.5\n", ":5: seeds = 1.5");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\n", ":1: [sweep]: give exactly one of vi (m/s) and vi_over_V");
    expect_refused("\n[sweep.a]\nrho_ratio = 1\nvi = 1\n", ":2: [sweep.a]: d (projectile diameters, m) is required");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\nvi_over_V = 2\n", "give exactly one of vi");
    expect_refused("[contact]\ngamma = 0.1\n", "no [sweep] section");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\n[bed]\nheight_tiers = 0\n",
                   ":6: bed.height_tiers = '0' must be a whole number from 1 to 16");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\n[bed]\nheight_tiers = 2.5\n", "height_tiers = '2.5'");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\n[impact]\ndiameter = 0.03\n",
                   ":6: impact.diameter cannot be set in a plan");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\n[bed]\nseed = 3\n", ":6: bed.seed cannot be set in a plan");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\n[bed]\nwidth_factor = 0.5\n", ":6: bed.width_factor = 0.5 is out of range");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\n[contact]\ngamma = 0.1\n  0.2\n",
                   ":7: continuation line for 'gamma'");
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\ngarbage line\n", ":5: malformed line");
    /* a value the engine's cross-checks refuse (time step too large for the grains) */
    expect_refused("[sweep]\nd = 0.02\nrho_ratio = 1\nvi = 1\n[integration]\ndt = 1e-5\n", "integration.dt");
    /* a line too long for the INI parser is refused, not split */
    char big[600] = "[sweep]\nrho_ratio = 1\nvi = 1\nd = 0.02";
    for (int i = 0; i < 60; i++)
        strcat(big, ", 0.02");
    strcat(big, "\n");
    expect_refused(big, ":4: line longer than 198 characters");
    idm_sweep_plan plan;
    assert_int_equal(idm_sweep_plan_load("/nonexistent/plan.ini", &plan), IDM_ERR_CONFIG);
    assert_non_null(strstr(idm_last_error(), "cannot open plan '/nonexistent/plan.ini'"));
}

/* The MPI sweep's dealing, worked by hand: the longest-processing-time rule
 * (dearest first, to the least loaded rank; ties to the plan's order and the
 * lowest rank), and what it fixes in dealing k % N. */
static void mpi_dealing_balances_costs(void **state)
{
    (void)state;
    int owner[6];
    /* 10, 1, 10, 1 over 2 ranks: k % 2 loads 20 / 2; the rule 11 / 11 */
    const double a[4] = {10, 1, 10, 1};
    const bool all[6] = {true, true, true, true, true, true};
    assert_true(idm__sweep_deal(a, all, 4, 2, owner, NULL));
    const int want_a[4] = {0, 0, 1, 1};
    assert_memory_equal(owner, want_a, sizeof want_a);
    /* 5, 4, 3, 3, 3 over 2 ranks: 5 -> 0, 4 -> 1, 3 -> 1 (4 < 5), 3 -> 0 (5 < 7), 3 -> 1 (7 < 8): loads 8 / 10,
     * within 4/3 of the best split (9 / 9) */
    const double b[5] = {5, 4, 3, 3, 3};
    double busiest;
    assert_true(idm__sweep_deal(b, all, 5, 2, owner, &busiest));
    const int want_b[5] = {0, 1, 1, 0, 1};
    assert_memory_equal(owner, want_b, sizeof want_b);
    assert_true(busiest == 10.0);
    /* items not to do are dealt to no rank and weigh nothing; one rank takes all */
    const double c[6] = {7, 100, 2, 2, 100, 3};
    const bool some[6] = {true, false, true, true, false, true};
    assert_true(idm__sweep_deal(c, some, 6, 3, owner, NULL));
    assert_int_equal(owner[1], -1);
    assert_int_equal(owner[4], -1);
    assert_int_equal(owner[0], 0); /* 7 first */
    assert_int_equal(owner[5], 1); /* then 3 */
    assert_int_equal(owner[2], 2); /* then 2 (plan order among equals) */
    assert_int_equal(owner[3], 2); /* and 2 to the least loaded: rank 2 (2) against 3 and 7 */
    assert_true(idm__sweep_deal(c, all, 6, 1, owner, NULL));
    for (int k = 0; k < 6; k++)
        assert_int_equal(owner[k], 0);
}

/* The progress of a run in progress, from its series.csv: the last whole
 * row's t over the plan's simulated time, capped; a row being written (no
 * newline yet), the header alone or no file at all count as nothing. */
static void run_progress_from_the_series(void **state)
{
    (void)state;
    char path[80];
    snprintf(path, sizeof path, "/tmp/idm_test_progress_%d.csv", (int)getpid());
    unlink(path);
    assert_true(idm__sweep_run_progress(path, 0.1, 0.9) == 0.0);
    FILE *f = fopen(path, "w");
    fputs("t,z,v\n", f);
    fclose(f);
    assert_true(idm__sweep_run_progress(path, 0.1, 0.9) == 0.0);
    f = fopen(path, "a");
    fputs("0,0,1\n0.01,1e-3,0.9\n0.025,2e-3,0.8\n0.03,2.5e-3", f); /* the last row cut */
    fclose(f);
    assert_float_equal(idm__sweep_run_progress(path, 0.1, 0.9), 0.25, 1e-12);
    /* a long series: only its end is read */
    f = fopen(path, "w");
    fputs("t,z,v\n", f);
    for (int i = 0; i <= 5000; i++)
        fprintf(f, "%.17g,1e-3,0.5\n", 1e-5 * i);
    fclose(f);
    assert_float_equal(idm__sweep_run_progress(path, 0.1, 0.9), 0.5, 1e-12);
    assert_float_equal(idm__sweep_run_progress(path, 0.04, 0.9), 0.9, 0); /* past the plan's time: the cap */
    unlink(path);
}

/* The speed of the run going on, for the ETA: 10 ms simulated at 1e-7 s a
 * step is 1e5 steps; on 1000 grains that is 1e8 particle-steps, and 10 s of
 * wall time for them is 100 ns each. Less than a step, or no wall time
 * between the rows, gives nothing. */
static void live_speed_between_two_rows(void **state)
{
    (void)state;
    assert_float_equal(idm__sweep_live_ns(1000, 1e-7, 0.01, 5.0, 0.02, 15.0), 100.0, 1e-9);
    assert_true(idm__sweep_live_ns(1000, 1e-7, 0.01, 5.0, 0.01, 15.0) == 0.0);
    assert_true(idm__sweep_live_ns(1000, 1e-7, 0.01, 5.0, 0.02, 5.0) == 0.0);
    assert_true(idm__sweep_live_ns(0, 1e-7, 0.01, 5.0, 0.02, 15.0) == 0.0);
}

/* The ETA's text: 3723 s is 1 h 2 min 3 s; a run past the plan's time for
 * it makes the ETA a lower bound, said so with the run's name; a buffer too
 * short for the note is cut, not overrun. */
static void eta_text_and_lower_bound(void **state)
{
    (void)state;
    char out[256];
    idm__sweep_eta_format(out, sizeof out, 3723.4, NULL, NULL);
    assert_string_equal(out, "ETA 1h02m03s");
    idm__sweep_eta_format(out, sizeof out, 59.0, " (estimated)", NULL);
    assert_string_equal(out, "ETA 0h00m59s (estimated)");
    idm__sweep_eta_format(out, sizeof out, 7200.0, " (at this sweep's present speed)", "d100_rho0.5_v4.2_x0.5_s1");
    assert_string_equal(out, "ETA at least 2h00m00s (at this sweep's present speed) (d100_rho0.5_v4.2_x0.5_s1 is past "
                             "the simulated time the plan expects of it)");
    idm__sweep_eta_format(out, sizeof out, NAN, NULL, NULL);
    assert_string_equal(out, "ETA 0h00m00s");
    char small[20];
    idm__sweep_eta_format(small, sizeof small, 3723.4, NULL, "run");
    assert_string_equal(small, "ETA at least 1h02m0");
}

/* The measured speed for a thread count: the runs of that count when at
 * least 3 are done, else every run scaled by its count over the one asked. */
static void measured_speed_by_thread_count(void **state)
{
    (void)state;
    const char *path = write_plan("[sweep]\nd = 0.01\nrho_ratio = 1\nvi = 0.3, 0.5, 0.8, 1\n");
    idm_sweep_plan plan;
    assert_int_equal(idm_sweep_plan_load(path, &plan), IDM_OK);
    unlink(path);
    assert_int_equal(plan.n_runs, 4);
    char dir[80], p[300];
    snprintf(dir, sizeof dir, "/tmp/idm_test_speed_%d", (int)getpid());
    snprintf(p, sizeof p, "%s/runs", dir);
    assert_int_equal(mkdir(dir, 0777) == 0 || errno == EEXIST, 1);
    assert_int_equal(mkdir(p, 0777) == 0 || errno == EEXIST, 1);
    for (int k = 0; k < 4; k++) { /* three runs of 1 thread at 10 ns, one of 2 at 4 ns */
        snprintf(p, sizeof p, "%s/runs/%s", dir, plan.runs[k].name);
        assert_int_equal(mkdir(p, 0777), 0);
        snprintf(p, sizeof p, "%s/runs/%s/summary.json", dir, plan.runs[k].name);
        FILE *f = fopen(p, "w");
        fprintf(f, "{\"grains\": 1000, \"steps\": %.17g, \"ns_per_particle_step\": %g, \"threads\": %d}\n",
                plan.runs[k].cost / 1000, k < 3 ? 10.0 : 4.0, k < 3 ? 1 : 2);
        fclose(f);
    }
    double ns, ratio;
    assert_int_equal(idm_sweep_measured_speed(&plan, dir, 0, &ns, &ratio, NULL), 4);
    assert_float_equal(ns, 10.0, 1e-12); /* median of 10, 10, 10, 4 */
    assert_float_equal(ratio, 1.0, 1e-9);
    assert_int_equal(idm_sweep_measured_speed(&plan, dir, 1, &ns, &ratio, NULL), 4);
    assert_float_equal(ns, 10.0, 1e-12); /* the three of 1 thread */
    assert_int_equal(idm_sweep_measured_speed(&plan, dir, 2, &ns, &ratio, NULL), 4);
    assert_float_equal(ns, 5.0, 1e-12); /* one of 2 is too few: 10 x 1/2 three times and 4 x 2/2 */
    for (int k = 0; k < 4; k++) {
        snprintf(p, sizeof p, "%s/runs/%s/summary.json", dir, plan.runs[k].name);
        unlink(p);
        snprintf(p, sizeof p, "%s/runs/%s", dir, plan.runs[k].name);
        rmdir(p);
    }
    snprintf(p, sizeof p, "%s/runs", dir);
    rmdir(p);
    rmdir(dir);
    idm_sweep_plan_free(&plan);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(value_lists_and_ranges),
        cmocka_unit_test(depth_estimate_by_hand), cmocka_unit_test(kappa_depth_estimate_by_hand),
        cmocka_unit_test(effective_ratio_of_mass_models),
        cmocka_unit_test(plan_expands_in_order),
        cmocka_unit_test(min_width_shares_a_bed),
        cmocka_unit_test(mu_axis_and_frictionless_beds),
        cmocka_unit_test(height_tiers_split_a_deep_bed),
        cmocka_unit_test(height_tiers_that_round_together_are_one_bed),
        cmocka_unit_test(refusals_name_file_and_line),
        cmocka_unit_test(mpi_dealing_balances_costs),
        cmocka_unit_test(run_progress_from_the_series),
        cmocka_unit_test(live_speed_between_two_rows),
        cmocka_unit_test(eta_text_and_lower_bound),
        cmocka_unit_test(measured_speed_by_thread_count),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
