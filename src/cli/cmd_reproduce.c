/* `impactdem reproduce --scale quick|paper|tiny --out DIR`: the paper end to
 * end. Writes the built-in plan of the scale to DIR/plan.ini (and the
 * mass-model side study to DIR/sphere/plan.ini), prints their estimated
 * cost, runs both sweeps, analyses DIR/runs (figures fig1..fig7 into DIR)
 * and DIR/sphere/runs, and writes DIR/REPORT.md: every number the paper
 * states beside the reproduced one, with its standard error, the number of
 * runs and whether the two agree within the combined error.
 *
 * The plans are fixed text, so that a scale means the same runs every time
 * and a second invocation continues the first (a DIR holding the plan of
 * another scale is refused rather than mixed). Their rationale is in
 * docs/sweeps.md.
 */
#include <cJSON.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "cli.h"
#include "cli_output.h"
#include "impactdem/analyze.h"
#include "impactdem/fit.h"
#include "impactdem/model.h"
#include "impactdem/paper_protocol.h"
#include "impactdem/version.h"
#include "io/io_internal.h"
#include "mpi_wrap.h"
#include "run/run_folder.h"
#include "sweep_cli.h"

/* ------------------------------------------------------------ plans */

static const char PAPER_MAIN[] =
    "; impactdem reproduce --scale paper: the grid of Seguin et al. (EPL 2009), figs. 2, 3 and 7\n"
    "; five impact speeds per series, v_i/V from 0.3 to 6 (V = sqrt(rho g d / rho_g))\n"
    "[sweep.rho0.5]\n"
    "d = 0.02, 0.03, 0.04, 0.06, 0.08, 0.1\n"
    "rho_ratio = 0.5\n"
    "vi_over_V = 0.3, 1, 2, 4, 6\n"
    "[sweep.rho1]\n"
    "d = 0.02, 0.03, 0.04, 0.07\n"
    "rho_ratio = 1\n"
    "vi_over_V = 0.3, 1, 2, 4, 6\n"
    "[sweep.rho1.5]\n"
    "d = 0.03\n"
    "rho_ratio = 1.5\n"
    "vi_over_V = 0.3, 1, 2, 4, 6\n"
    "[sweep.rho2]\n"
    "d = 0.02, 0.03\n"
    "rho_ratio = 2\n"
    "vi_over_V = 0.3, 1, 2, 4, 6\n"
    "[sweep.rho3]\n"
    "d = 0.02\n"
    "rho_ratio = 3\n"
    "vi_over_V = 0.3, 1, 2, 4, 6\n"
    "[sweep.rho4]\n"
    "d = 0.03\n"
    "rho_ratio = 4\n"
    "vi_over_V = 0.3, 1, 2, 4, 6\n"
    "[sweep.rho6]\n"
    "d = 0.02\n"
    "rho_ratio = 6\n"
    "vi_over_V = 0.3, 1, 2, 4, 6\n"
    "[sweep.repeats]\n"
    "; the bed-to-bed scatter: one impact of the rho1 series again on three other beds\n"
    "d = 0.02\n"
    "rho_ratio = 1\n"
    "vi_over_V = 2\n"
    "seeds = 2, 3, 4\n"
    "[sweep.fig4]\n"
    "; the paper's fig. 4 (d = 20 d_g, rho = rho_g at z = 30, 40 and 50 mm) needs depths the grid's\n"
    "; v_i/V <= 6 never reaches at this d: eight faster impacts on two beds\n"
    "d = 0.02\n"
    "rho_ratio = 1\n"
    "vi_over_V = 7, 8, 9, 10, 11, 12, 13.5, 15\n"
    "seeds = 1, 2\n"
    "[sweep.sphere_reference]\n"
    "; the slab runs the side study (sphere/plan.ini) is compared with at d = 10 mm (its d = 20 mm\n"
    "; has the rho1 series); d = 25 mm was the reference of the study's second plan, done, kept\n"
    "d = 0.010, 0.025\n"
    "rho_ratio = 1\n"
    "vi_over_V = 0.3, 1\n"
    "[bed]\n"
    "; d = 20 and 30 mm carry density ratios up to 6 and 4, whose beds are over 30 cm deep: the\n"
    "; light runs go on beds of a half and a quarter of that depth (20 % of the campaign's cost)\n"
    "height_tiers = 3\n"
    "[impact]\n"
    "checkpoint_minutes = 10\n";

static const char PAPER_SPHERE[] =
    "; impactdem reproduce --scale paper: side study, projectile and grains with the mass of a sphere\n"
    "[sweep]\n"
    "; the sphere mass makes a d = 20 d_g projectile 20 times denser per unit area: its beds are\n"
    "; near half a metre deep; at equal H/d eq. (2.1) then puts d = 20 mm (20/10)^0.74 = 1.67\n"
    "; times deeper than d = 10 mm (the second plan, d = 20 and 25 mm, would have cost 14 h for\n"
    "; a separation of 1.18; no run of it had started when it changed, 2026-12-16)\n"
    "d = 0.01, 0.02\n"
    "rho_ratio = 1\n"
    "vi_over_V = 0.3, 1\n"
    "[mass]\n"
    "model = sphere\n"
    "[impact]\n"
    "checkpoint_minutes = 10\n";

static const char QUICK_MAIN[] =
    "; impactdem reproduce --scale quick: small diameters (6-16 d_g) so that the whole reproduction\n"
    "; runs in under an hour on 2 cores; three impact speeds per series, v_i/V = 1, 3, 6\n"
    "[sweep.rho1]\n"
    "; fig. 2: several diameters at rho = rho_g\n"
    "d = 0.006, 0.008, 0.010, 0.012, 0.016\n"
    "rho_ratio = 1\n"
    "vi_over_V = 1, 3, 6\n"
    "[sweep.rho_d8]\n"
    "; fig. 3: density ratios at d = 8 d_g; bed seed 2, so that the deep beds these need are\n"
    "; not also imposed on the rho = rho_g runs (one bed per (d, seed))\n"
    "d = 0.008\n"
    "rho_ratio = 0.5, 2, 4\n"
    "vi_over_V = 1, 3, 6\n"
    "seeds = 2\n"
    "[sweep.rho_d12]\n"
    "d = 0.012\n"
    "rho_ratio = 0.5, 2\n"
    "vi_over_V = 1, 3, 6\n"
    "seeds = 2\n"
    "[sweep.repeats]\n"
    "; the bed-to-bed scatter: one impact of the rho1 series again on three other beds\n"
    "d = 0.010\n"
    "rho_ratio = 1\n"
    "vi_over_V = 3\n"
    "seeds = 3, 4, 5\n"
    "[impact]\n"
    "; a cap on the cost: by eq. (4.2) the slowest run of this grid stops after 0.14 s; a run\n"
    "; cut here is counted in REPORT.md\n"
    "max_time = 0.3\n"
    "checkpoint_minutes = 5\n";

static const char QUICK_SPHERE[] =
    "; impactdem reproduce --scale quick: side study, projectile and grains with the mass of a sphere\n"
    "[sweep]\n"
    "d = 0.006, 0.008\n"
    "rho_ratio = 1\n"
    "vi_over_V = 1, 3\n"
    "[mass]\n"
    "model = sphere\n"
    "[impact]\n"
    "max_time = 0.4\n"
    "checkpoint_minutes = 5\n";

static const char TINY_MAIN[] =
    "; impactdem reproduce --scale tiny: a check of the pipeline for CI, not of the physics:\n"
    "; four runs on one bed of a few hundred grains, each cut at impact.max_time = 20 ms\n"
    "[sweep]\n"
    "d = 0.004, 0.005\n"
    "rho_ratio = 1\n"
    "vi = 0.3, 0.8\n"
    "[bed]\n"
    "; both diameters on one 40 mm bed (8 d for d = 5 mm)\n"
    "min_width = 0.04\n"
    "[impact]\n"
    "max_time = 0.02\n"
    "stop_hold = 0.005\n"
    "checkpoint_minutes = 0\n"
    "[integration]\n"
    "; beds of a few hundred grains: one thread is fastest, and CI runs tests side by side\n"
    "threads = 1\n";

static const char TINY_SPHERE[] =
    "; impactdem reproduce --scale tiny: side study, projectile and grains with the mass of a sphere\n"
    "[sweep]\n"
    "d = 0.004, 0.005\n"
    "rho_ratio = 1\n"
    "vi = 0.3, 0.5\n"
    "[bed]\n"
    "min_width = 0.04\n"
    "[mass]\n"
    "model = sphere\n"
    "[impact]\n"
    "max_time = 0.02\n"
    "stop_hold = 0.005\n"
    "checkpoint_minutes = 0\n"
    "[integration]\n"
    "; beds of a few hundred grains: one thread is fastest, and CI runs tests side by side\n"
    "threads = 1\n";

static const char QUICK_COST[] =
    "The quick scale keeps the paper's physics (grains, contact law, time step, bed preparation) but not its "
    "grid. What that costs: (i) the projectiles are 6 to 16 grains wide instead of 20 to 100, so the sphere "
    "meets far fewer grains, force fluctuations are relatively larger and the continuum scalings (d_1 "
    "proportional to d, F_z proportional to z) are less settled: alpha, beta and the force prefactors may "
    "differ from the paper's because of the scale itself, not only by chance; (ii) three impact speeds per "
    "series instead of five, v_i/V = 1, 3, 6 without the paper's slow 0.3: the low-speed branch of fig. 7 is "
    "reduced to one point per series, and each force line of fig. 4 rests on at most three runs, so a_z, a_v "
    "and d_1 have few degrees of freedom and wide errors, and a depth reached by fewer than three runs of a "
    "group is dropped; (iii) four density ratios, at two diameters only, instead of seven at up to six "
    "diameters: beta rests on fewer independent points; (iv) each series is thrown on one bed at one drop "
    "abscissa, and the run-to-run scatter at fixed parameters is sampled at one impact only (d = 10 d_g, "
    "rho = rho_g, v_i/V = 3, on three more beds: the bed-to-bed scatter below), so the standard errors of "
    "the fits do not contain the part a series' runs share. Agreement or disagreement below is therefore weaker evidence than at the paper scale.";

static const char TINY_COST[] =
    "The tiny scale is a test of the pipeline, not a reproduction: four runs on one bed of a few hundred "
    "grains, at a single density ratio, each cut at impact.max_time = 20 ms, before most projectiles have "
    "stopped, so delta and t_s below are the depth and time at the cut, not the paper's stopping depth and "
    "time. beta, A, the force decomposition and the t_s plateau cannot be determined and are reported as "
    "such; any number that does come out (alpha) says nothing about the paper.";

typedef struct scale_def {
    const char *name;
    const char *main_plan, *sphere_plan;
    const char *cost_text; /* NULL: the paper's grid */
    /* the main sweep's fits use the runs with fit_lo <= d/d_g <= fit_hi: at the
     * paper scale the paper's 20-100 d_g, so that reference runs outside it
     * (the side study's d = 10 mm) do not move the paper's numbers */
    double fit_lo, fit_hi;
} scale_def;

static const scale_def SCALES[] = {
    {"paper", PAPER_MAIN, PAPER_SPHERE, NULL, 20, 100},
    {"quick", QUICK_MAIN, QUICK_SPHERE, QUICK_COST, 0, INFINITY},
    {"tiny", TINY_MAIN, TINY_SPHERE, TINY_COST, 0, INFINITY},
};

static const char *HELP =
    "usage: impactdem reproduce --scale quick|paper|tiny --out DIR [--workers N] [--threads T] [--progress-every S]\n"
    "                           [--dry-run | --report-only] [--quiet]\n"
    "Writes the built-in plan of the scale to DIR/plan.ini (and the mass_model = sphere side study to\n"
    "DIR/sphere/plan.ini), prints their estimated cost, runs both sweeps (continuing a previous\n"
    "invocation), analyses the runs (fig1..fig7.png into DIR) and writes DIR/REPORT.md: every number the\n"
    "paper states beside the reproduced value, its standard error, the runs behind it and whether they agree.\n"
    "  --scale S     paper: the paper's grid (~1.4e13 particle-steps: about a day of a 2-core machine at\n"
    "                ~4 ns each on 2 threads); quick: small diameters, under an hour on 2 cores; tiny: 4 + 4\n"
    "                runs of a few hundred grains (CI, under a minute)\n"
    "  --out DIR     output folder\n"
    "  --workers N   local worker processes (default 1; see impactdem sweep)\n"
    "  --threads T   OpenMP threads per run (default: the cores / workers)\n"
    "  --dry-run     write the plans and print the runs, beds and estimated cost; run nothing\n"
    "  --report-only analyse the runs DIR holds now and write the report (marked partial where runs are\n"
    "                missing), figures and analysis.json; run nothing (a sweep may be running into DIR)\n"
    "  --progress-every S  a progress line at least every S seconds of wall time during runs (default 300)\n"
    "  --quiet       no progress lines\n"
    "  --help        this text\n";

/* --------------------------------------------------------- utilities */

/* --report-only: the state of each run of a plan from its folder, as the
 * sweep records it (run/run_folder.h: a summary that verifies is done,
 * failed.json failed, anything else pending). */
static void folder_state(const idm_sweep_plan *plan, const char *dir, idm_sweep_report *r)
{
    memset(r, 0, sizeof *r);
    r->runs = plan->n_runs;
    for (int k = 0; k < plan->n_runs; k++) {
        char p[4200];
        snprintf(p, sizeof p, "%s/runs/%s", dir, plan->runs[k].name);
        const idm__folder_state state = idm__run_folder_state(p, NULL, 0);
        if (state == IDM__RUN_FINISHED)
            r->done++;
        else if (state == IDM__RUN_FAILED)
            r->failed++;
        else
            r->pending++;
    }
}

static int make_dir(const char *dir)
{
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        cli_error("reproduce", "cannot create '%s': %s", dir, strerror(errno));
        return 1;
    }
    return 0;
}

static char *slurp(const char *path)
{
    FILE *f = idm__input_fopen(path, "plan");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = n >= 0 ? malloc((size_t)n + 1) : NULL;
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    if (b)
        b[n] = '\0';
    fclose(f);
    return b;
}

/* Write the plan, or check that the one there is the same. */
static int put_plan(const char *path, const char *text, const char *scale)
{
    char *old = slurp(path);
    if (old) {
        int same = strcmp(old, text) == 0;
        free(old);
        if (same)
            return 0;
        cli_error("reproduce", "'%s' exists and is not the plan of --scale %s: this folder "
                        "holds another reproduction; use another --out", path, scale);
        return 2;
    }
    if (idm__temp_write_bytes(path, "plan", text, strlen(text)) != IDM_OK) {
        cli_error("reproduce", "%s", idm_last_error());
        return 1;
    }
    return 0;
}

/* The plan's estimate, and when dir holds runs already done, what they
 * measured of this machine for the runs still to do. */
static void print_cost(const char *what, const idm_sweep_plan *plan, const char *dir)
{
    double rs, bs;
    idm_sweep_plan_cost(plan, &rs, &bs);
    double s = (rs + bs) * IDM_SWEEP_NS_PER_STEP * 1e-9;
    printf("%s: %d runs, %d beds, estimated %.3g particle-steps = %.2f h at %g ns per particle-step (2 threads)\n",
           what, plan->n_runs, plan->n_beds, rs + bs, s / 3600.0, IDM_SWEEP_NS_PER_STEP);
    double ns, ratio, left;
    const int m = idm_sweep_measured_speed(plan, dir, 0, &ns, &ratio, &left);
    if (m == 0)
        return;
    const double h = left * ratio * ns * 1e-9 / 3600.0;
    printf("    measured on the %d run%s done: %.3g ns per particle-step of a run, %.3g times the estimate; the runs "
           "left take %.3g h of one worker (%.3g h on 2), beds not included\n",
           m, m == 1 ? "" : "s", ns, ratio, h, h / 2);
}

/* -------------------------------------------------------- the report */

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

/* d_1/d = c rho/rho_g over the groups (fig. 5c). */
static idm_estimate fit_d1_slope(const idm_analysis *a)
{
    idm_estimate e = {0};
    e.value = e.se = e.se_jackknife = NAN;
    double *x = malloc((size_t)(a->n_groups + 1) * sizeof *x), *y = malloc((size_t)(a->n_groups + 1) * sizeof *y);
    int n = 0;
    for (int k = 0; x && y && k < a->n_groups; k++)
        if (a->groups[k].d1_over_d.ok) {
            x[n] = a->groups[k].rho_ratio;
            y[n++] = a->groups[k].d1_over_d.value;
        }
    e.n = n;
    idm_line_fit lf;
    if (n >= 2 && idm_fit_proportional(x, y, n, &lf) == IDM_OK) {
        e.ok = true;
        e.value = lf.slope;
        e.se = lf.slope_se;
    } else {
        snprintf(e.reason, sizeof e.reason, "needs d_1/d of at least 2 groups (d, rho/rho_g), have %d", n);
    }
    free(x);
    free(y);
    return e;
}


/* The grid's fits without the runs planned above v_i/V = 6 (the fig. 4
 * series, v_i/V 7-15 at d = 20 d_g, rho_g): the fits of eq. (2.1) move
 * with the range of H/d they cover, and the reports before that series
 * were made over v_i/V <= 6. Both are given; nothing is dropped. */
static void put_without_fast(FILE *f, const char *dir, double lo, double hi, const idm_analysis *ma)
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
static void put_protocol(FILE *f, const idm_analysis *ma)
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
    const idm_estimate c5c = fit_d1_slope(ma);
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
    put_protocol_row(f, "the first stop (first v <= 0) over tau_z, the same runs", "7", "–", &ma->t99_plateau,
                     "today: t_99", &v[IDM_PROTOCOL_FIRST_STOP_PLATEAU], 1, 1);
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
    fprintf(f, "\n");
}

/* A model check as an estimate-like row: the largest |relative error|. */
static void put_check_row(FILE *f, const char *quantity, const char *paper, const idm_model_check *c, bool t_s,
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
static void put_rise_row(FILE *f, const idm_analysis *a)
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

static int cmp_double(const void *x, const void *y)
{
    const double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

/* Median of the n values in x (sorted in place); NaN for none. */
static double median_of(double *x, int n)
{
    if (n == 0)
        return NAN;
    qsort(x, (size_t)n, sizeof *x, cmp_double);
    return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

/* The rise at the end per density ratio: the paper saw "a few percent";
 * whether a projectile lighter than the bed it displaces floats back is
 * what this table shows. */
static void put_rise_by_density(FILE *f, const idm_run_set *set, const idm_analysis *a)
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
    qsort(R, (size_t)nR, sizeof *R, cmp_double);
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
        fprintf(f, "| %g | %d | %d | %.1f %% | %.1f %% (%.2g) |\n", R[k], n, rising, 100 * median_of(q, n), 100 * big,
                big_u);
    }
    fprintf(f, "\n");
    free(q);
}

/* Eq. (4.2) with its coefficients from the forces, from the paper and
 * fitted to the depths, each against every run's delta, t_s and t_99. */
static void put_depth_fit(FILE *f, const idm_analysis *a)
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
static void put_settling(FILE *f, const idm_analysis *a)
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

typedef struct collapse {
    int n;
    bool ok;
    double alpha, alpha_se, scatter; /* fig. 2's power law: rms residual of ln(delta/d) against H/d */
    int n_d;
    double d[8], offset[8];           /* mean residual per diameter (ln) */
    int count[8];
    /* delta/d of the largest d over that of the smallest at equal h/d,
     * measured and by eq. (2.1) at the model's effective density ratio */
    int pairs;
    double separation, separation_lo, separation_hi, separation_eq21;
} collapse;

/* ln(delta/d) of the runs at one diameter by ln(h/d), ascending; runs at
 * equal h/d (repeats on other beds) enter as their mean. */
typedef struct depth_curve {
    int n;
    double *ln_x, *sum_ln_y, *sum_ln_y21; /* ln(h/d); sums of ln(delta/d) and of eq. (2.1)'s */
    int *count;
} depth_curve;

static void add_to_curve(depth_curve *c, double x, double y, double y21)
{
    const double lx = log(x);
    int i = 0;
    while (i < c->n && c->ln_x[i] < lx - 1e-9)
        i++;
    if (i == c->n || fabs(c->ln_x[i] - lx) > 1e-9) {
        for (int k = c->n; k > i; k--) {
            c->ln_x[k] = c->ln_x[k - 1];
            c->sum_ln_y[k] = c->sum_ln_y[k - 1];
            c->sum_ln_y21[k] = c->sum_ln_y21[k - 1];
            c->count[k] = c->count[k - 1];
        }
        c->ln_x[i] = lx;
        c->sum_ln_y[i] = c->sum_ln_y21[i] = 0;
        c->count[i] = 0;
        c->n++;
    }
    c->sum_ln_y[i] += log(y);
    c->sum_ln_y21[i] += log(y21);
    c->count[i]++;
}

/* Log-log interpolation of curve `c` at ln_x. False outside its range, but
 * for a 2 % margin: the impact speed is measured at the first contact, so
 * runs planned at equal v_i/V differ in h/d by a few 0.1 %; across the
 * margin the end segment is extended. */
static bool curve_at(const depth_curve *c, double ln_x, double *ln_y, double *ln_y21)
{
    const double margin = log(1.02);
    if (c->n == 0 || ln_x < c->ln_x[0] - margin || ln_x > c->ln_x[c->n - 1] + margin)
        return false;
    int i = 0;
    while (i + 2 < c->n && c->ln_x[i + 1] < ln_x)
        i++;
    const double y0 = c->sum_ln_y[i] / c->count[i], y21_0 = c->sum_ln_y21[i] / c->count[i];
    if (c->n == 1) {
        *ln_y = y0;
        *ln_y21 = y21_0;
        return true;
    }
    const double w = (ln_x - c->ln_x[i]) / (c->ln_x[i + 1] - c->ln_x[i]);
    *ln_y = y0 + w * (c->sum_ln_y[i + 1] / c->count[i + 1] - y0);
    *ln_y21 = y21_0 + w * (c->sum_ln_y21[i + 1] / c->count[i + 1] - y21_0);
    return true;
}

/* Fig. 2's collapse over the runs of `s` and `more` (NULL: none) at
 * rho = rho_g whose d is one of `ds`, in two ways. In fig. 2's axes
 * (delta/d against H/d, H = h + delta): the common power law and each
 * d's offset from it. At equal drop height h/d, which at equal rho is equal
 * v_i/V: the largest d's delta/d over the smallest's, interpolated in
 * log-log between the smallest d's runs; this one still sees a separation
 * when delta >> h puts every run on delta = H, where fig. 2's axes cannot.
 * `p`: the plan's parameters, for eq. (2.1) at the effective density
 * ratio of its mass model. Each run measured is a row of `csv` (NULL:
 * none), named by `model`. */
static collapse measure_collapse(const idm_run_set *s, const idm_run_set *more, const double *ds, int nds,
                                 const idm_params *p, FILE *csv, const char *model)
{
    collapse c;
    memset(&c, 0, sizeof c);
    c.alpha = c.alpha_se = c.scatter = NAN;
    c.separation = c.separation_lo = c.separation_hi = c.separation_eq21 = NAN;
    const int n_s = s->n, n = n_s + (more ? more->n : 0);
    double *x = malloc((size_t)(n + 1) * sizeof *x), *y = malloc((size_t)(n + 1) * sizeof *y);
    double *h = malloc((size_t)(n + 1) * sizeof *h), *y21 = malloc((size_t)(n + 1) * sizeof *y21);
    double *curve_buf = malloc((size_t)(3 * (n + 1)) * sizeof *curve_buf);
    int *which = malloc((size_t)(n + 1) * sizeof *which), *curve_count = malloc((size_t)(n + 1) * sizeof *curve_count);
    if (!x || !y || !h || !y21 || !curve_buf || !which || !curve_count)
        goto out;
    c.n_d = nds < 8 ? nds : 8;
    for (int j = 0; j < c.n_d; j++)
        c.d[j] = ds[j];
    for (int i = 0; i < n; i++) {
        const idm_run *r = i < n_s ? &s->runs[i] : &more->runs[i - n_s];
        if (fabs(r->rho_ratio - 1.0) > 1e-6 || !(r->delta > 0) || !(r->H > 0) || !(r->h > 0))
            continue;
        int j = -1;
        for (int q = 0; q < c.n_d; q++)
            if (fabs(r->d - ds[q]) <= 1e-6 * ds[q])
                j = q;
        if (j < 0)
            continue;
        x[c.n] = r->H / r->d;
        y[c.n] = r->delta / r->d;
        h[c.n] = r->h / r->d;
        y21[c.n] = idm_sweep_depth_estimate(r->d, idm_sweep_effective_ratio(p, r->d, r->rho_ratio), r->v_i,
                                            r->gravity) / r->d;
        if (csv)
            fprintf(csv, "%s,%.9g,%.9g,%.9g,%.9g,%.9g,%s\n", model, 1e3 * r->d, h[c.n], x[c.n], y[c.n], y21[c.n],
                    r->name);
        which[c.n++] = j;
    }
    idm_power_fit pf;
    if (c.n >= 3 && idm_fit_power(x, y, c.n, &pf) == IDM_OK) {
        c.ok = true;
        c.alpha = pf.exponent;
        c.alpha_se = pf.exponent_se;
        double ss = 0;
        double sum[8] = {0};
        for (int i = 0; i < c.n; i++) {
            double res = log(y[i]) - (pf.log_prefactor + pf.exponent * log(x[i]));
            ss += res * res;
            sum[which[i]] += res;
            c.count[which[i]]++;
        }
        c.scatter = sqrt(ss / c.n);
        for (int j = 0; j < c.n_d; j++)
            c.offset[j] = c.count[j] ? sum[j] / c.count[j] : NAN;
    } else {
        for (int i = 0; i < c.n; i++)
            c.count[which[i]]++;
    }
    if (c.n_d >= 2) {
        int lo = 0, hi = 0; /* the smallest and the largest d, in whatever order the plan lists them */
        for (int j = 1; j < c.n_d; j++) {
            lo = c.d[j] < c.d[lo] ? j : lo;
            hi = c.d[j] > c.d[hi] ? j : hi;
        }
        depth_curve small = {0, curve_buf, curve_buf + n + 1, curve_buf + 2 * (n + 1), curve_count};
        for (int i = 0; i < c.n; i++)
            if (which[i] == lo && isfinite(y21[i]) && y21[i] > 0)
                add_to_curve(&small, h[i], y[i], y21[i]);
        double sum = 0, sum21 = 0;
        for (int i = 0; i < c.n; i++) {
            double ln_y, ln_y21;
            if (which[i] != hi || !isfinite(y21[i]) || !(y21[i] > 0) || !curve_at(&small, log(h[i]), &ln_y, &ln_y21))
                continue;
            const double ratio = y[i] / exp(ln_y);
            c.separation_lo = c.pairs ? fmin(c.separation_lo, ratio) : ratio;
            c.separation_hi = c.pairs ? fmax(c.separation_hi, ratio) : ratio;
            sum += log(ratio);
            sum21 += log(y21[i]) - ln_y21;
            c.pairs++;
        }
        if (c.pairs) {
            c.separation = exp(sum / c.pairs);
            c.separation_eq21 = exp(sum21 / c.pairs);
        }
    }
out:
    free(x);
    free(y);
    free(h);
    free(y21);
    free(curve_buf);
    free(which);
    free(curve_count);
    return c;
}

static void put_collapse(FILE *f, const char *model, const collapse *c)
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
static void write_commits(FILE *f, const idm_run_set *const *sets, int n_sets)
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
static void count_stops(const idm_run_set *s, int *time_limit, int *floor_hits)
{
    *time_limit = *floor_hits = 0;
    for (int i = 0; i < s->n; i++) {
        char p[4200];
        snprintf(p, sizeof p, "%s/summary.json", s->runs[i].dir);
        char *t = slurp(p);
        cJSON *j = t ? cJSON_Parse(t) : NULL;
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

static void put_config(FILE *f, const idm_sweep_plan *plan)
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
static int write_side_figure(const char *dir, const double *ds, int nds, bool quiet)
{
    char path[4200], tmp[4300];
    snprintf(path, sizeof path, "%s/side_study.gp", dir);
    FILE *g;
    if (idm__temp_fopen(path, "gnuplot script", tmp, sizeof tmp, &g) != IDM_OK) {
        cli_error("reproduce", "%s", idm_last_error());
        return 1;
    }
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
    if (idm__temp_fclose_commit(g, tmp, path, "gnuplot script") != IDM_OK) {
        cli_error("reproduce", "%s", idm_last_error());
        return 1;
    }
    static const char *const names[] = {"side_study"};
    idm_analysis_render(dir, names, 1, quiet ? NULL : stderr);
    return 0;
}

static int write_report(const char *dir, const scale_def *sc, const idm_sweep_plan *mp, const idm_sweep_plan *sp,
                        const idm_sweep_report *mr, const idm_sweep_report *sr, const idm_run_set *ms,
                        const idm_run_set *ms_outside, const idm_analysis *ma, const idm_run_set *ss, double wall,
                        bool report_only, bool quiet)
{
    char path[4200], tmp[4300];
    snprintf(path, sizeof path, "%s/REPORT.md", dir);
    FILE *f; /* written whole to a temporary name, then renamed over the old report */
    if (idm__temp_fopen(path, "report", tmp, sizeof tmp, &f) != IDM_OK) {
        cli_error("reproduce", "%s", idm_last_error());
        return 1;
    }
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
    count_stops(ms, &tl, &fl);
    count_stops(ms_outside, &tl_out, &fl_out);
    fprintf(f, "Runs: %d done, %d failed, %d not finished (of %d); %d analysed, %d skipped by the analysis. "
               "%d stopped at the time limit impact.max_time (their delta and t_s are the depth and time at the limit, "
               "not at the stop); %d reached the floor of the bed.\n\n",
            mr->done, mr->failed, mr->pending, mr->runs, ms->n, ms->n_skipped, tl + tl_out, fl + fl_out);
    const idm_run_set *finished[] = {ms, ms_outside, ss};
    write_commits(f, finished, 3);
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
        {"c of d_1/d = c rho/rho_g (fig. 5c)", 1.2, 0.05, "≈ 1.2", fit_d1_slope(ma)},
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
    put_check_row(f, "eq. (4.2) with a_z = 1, a_v = 0.8: t_s against the runs", "within 20 %", &ma->check_paper, true,
                  0.2);
    put_check_row(f, "eq. (4.2) with a_z = 1, a_v = 0.8: delta against the runs", "within 50 %", &ma->check_paper,
                  false, 0.5);
    put_check_row(f, "eq. (4.2) with the fitted a_z, a_v: t_s", "within 20 %", &ma->check_fitted, true, 0.2);
    put_check_row(f, "eq. (4.2) with the fitted a_z, a_v: delta", "within 50 %", &ma->check_fitted, false, 0.5);
    put_rise_row(f, ma);
    put_without_fast(f, dir, sc->fit_lo, sc->fit_hi, ma);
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

    put_protocol(f, ma);
    put_rise_by_density(f, ms, ma);
    put_settling(f, ma);
    put_depth_fit(f, ma);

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
    if (idm__temp_fopen(csv_path, "side study data", csv_tmp, sizeof csv_tmp, &csv) != IDM_OK) {
        cli_error("reproduce", "%s", idm_last_error());
        idm__temp_abandon(f, tmp);
        return 1;
    }
    fprintf(csv, "model,d_mm,h_over_d,H_over_d,delta_over_d,eq21_delta_over_d,run\n");
    collapse cs = measure_collapse(ms, ms_outside, ds, nds, &mp->params, csv, "slab"),
             cp = measure_collapse(ss, NULL, ds, nds, &sp->params, csv, "sphere");
    if (idm__temp_fclose_commit(csv, csv_tmp, csv_path, "side study data") != IDM_OK) {
        cli_error("reproduce", "%s", idm_last_error());
        idm__temp_abandon(f, tmp);
        return 1;
    }
    if (write_side_figure(dir, ds, nds, quiet) != 0) {
        idm__temp_abandon(f, tmp);
        return 1;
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
    put_collapse(f, "slab (main sweep)", &cs);
    put_collapse(f, "sphere", &cp);
    int tl_s, fl_s;
    count_stops(ss, &tl_s, &fl_s);
    if (tl_s || fl_s) /* a sphere-mass projectile goes far deeper than eq. (2.1) at its rho says */
        fprintf(f, "\n**%d of the side study's runs reached the floor of their bed and %d the time limit**: their "
                   "delta is bounded by the bed or the clock, not a depth of penetration.\n", fl_s, tl_s);
    fprintf(f, "\n");

    fprintf(f, "## Modelling choices\n\n");
    put_config(f, mp);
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
    if (idm__temp_fclose_commit(f, tmp, path, "report") != IDM_OK) {
        cli_error("reproduce", "%s", idm_last_error());
        return 1;
    }
    return 0;
}

/* Analyse one sweep folder: load DIR/runs, move the runs with d/d_g outside
 * [lo, hi] to `outside`, fit the rest, figures into `figdir` (NULL: none). */
/* The runs of DIR/fixed_depth/<study>/runs, if any: the same impacts again
 * with their series kept, for force points at the paper's fixed depths */
static idm_status load_fixed_depth(const char *dir, idm_run_set *extra)
{
    memset(extra, 0, sizeof *extra);
    static const char *const studies[] = {"full", "d70"};
    for (size_t k = 0; k < sizeof studies / sizeof studies[0]; k++) {
        char path[4200];
        snprintf(path, sizeof path, "%s/fixed_depth/%s/runs", dir, studies[k]);
        struct stat sb;
        if (stat(path, &sb) != 0 || !S_ISDIR(sb.st_mode))
            continue;
        idm_run_set more;
        idm_status st = idm_runs_load(path, &more);
        if (st == IDM_OK)
            st = idm_runs_append(extra, &more);
        if (st != IDM_OK) {
            idm_runs_free(extra);
            return st;
        }
    }
    return IDM_OK;
}

static int analyse(const char *runs_dir, double lo, double hi, const char *figdir, bool quiet, idm_run_set *set,
                   idm_run_set *outside, idm_analysis *a, const char *protocol_dir, idm_paper_protocol *pp)
{
    idm_status st = idm_runs_load(runs_dir, set);
    if (st == IDM_OK && (st = idm_runs_split_by_size(set, lo, hi, outside)) != IDM_OK)
        idm_runs_free(set);
    if (st != IDM_OK) {
        cli_error("reproduce", "%s", idm_last_error());
        return 1;
    }
    idm_analysis_options ao;
    idm_analysis_options_default(&ao);
    ao.d_over_dg_min = lo;
    ao.d_over_dg_max = hi;
    st = idm_analysis_run(set, &ao, a);
    if (st != IDM_OK) {
        cli_error("reproduce", "%s", idm_last_error());
        idm_runs_free(set);
        idm_runs_free(outside);
        return 1;
    }
    if (protocol_dir) {
        idm_run_set extra;
        idm_protocol_options po;
        idm_protocol_options_default(&po);
        st = load_fixed_depth(protocol_dir, &extra);
        if (st == IDM_OK) {
            st = idm_paper_protocol_run(set, &extra, &po, pp);
            idm_runs_free(&extra);
        }
        if (st != IDM_OK) {
            cli_error("reproduce", "%s", idm_last_error());
            idm_analysis_free(a);
            idm_runs_free(set);
            idm_runs_free(outside);
            return 1;
        }
        a->protocol = pp;
    }
    if (figdir) {
        st = idm_analysis_write_figures(set, a, figdir, true, quiet ? NULL : stderr);
        if (st != IDM_OK) {
            cli_error("reproduce", "%s", idm_last_error());
            if (pp && a->protocol)
                idm_paper_protocol_free(pp);
            idm_analysis_free(a);
            idm_runs_free(set);
            idm_runs_free(outside);
            return 1;
        }
    }
    return 0;
}

int cmd_reproduce(int argc, char **argv)
{
    enum { O_SCALE = 1, O_OUT, O_WORKERS, O_THREADS, O_PROGRESS, O_DRY, O_REPORT, O_QUIET, O_HELP };
    static const struct option opts[] = {{"scale", required_argument, 0, O_SCALE},
                                         {"out", required_argument, 0, O_OUT},
                                         {"workers", required_argument, 0, O_WORKERS},
                                         {"threads", required_argument, 0, O_THREADS},
                                         {"progress-every", required_argument, 0, O_PROGRESS},
                                         {"dry-run", no_argument, 0, O_DRY},
                                         {"report-only", no_argument, 0, O_REPORT},
                                         {"quiet", no_argument, 0, O_QUIET},
                                         {"help", no_argument, 0, O_HELP},
                                         {0, 0, 0, 0}};
    const scale_def *sc = NULL;
    const char *out = NULL;
    long workers = 1, threads = 0;
    double progress = 0; /* 0: the sweep's default */
    bool dry = false, report_only = false, quiet = false;
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        switch (opt) {
        case O_SCALE:
            for (size_t i = 0; i < sizeof SCALES / sizeof SCALES[0]; i++)
                if (strcmp(optarg, SCALES[i].name) == 0)
                    sc = &SCALES[i];
            if (!sc) {
                cli_error("reproduce", "--scale '%s': expected quick, paper or tiny", optarg);
                return 2;
            }
            break;
        case O_OUT: out = optarg; break;
        case O_WORKERS:
            if (!cli_parse_int("--workers", optarg, &workers)) return 2;
            if (workers < 1 || workers > 1024) {
                cli_error("reproduce", "--workers %ld: must be between 1 and 1024", workers);
                return 2;
            }
            break;
        case O_THREADS:
            if (!cli_parse_int("--threads", optarg, &threads)) return 2;
            if (threads < 1 || threads > 1024) {
                cli_error("reproduce", "--threads %ld: must be between 1 and 1024", threads);
                return 2;
            }
            break;
        case O_PROGRESS:
            if (!cli_parse_positive("reproduce", "--progress-every", optarg, "seconds", &progress)) return 2;
            break;
        case O_DRY: dry = true; break;
        case O_REPORT: report_only = true; break;
        case O_QUIET: quiet = true; break;
        case O_HELP: fputs(HELP, stdout); return 0;
        default: return cli_usage_error("reproduce", argv, HELP);
        }
    }
    if (optind < argc) {
        cli_error("reproduce", "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    if (!sc || !out) {
        cli_error("reproduce", "--scale and --out are required");
        fputs(HELP, stderr);
        return 2;
    }
    if (strlen(out) > 3000) {
        cli_error("reproduce", "--out path too long");
        return 2;
    }
    if (!dry && !cli_output_ok("reproduce", "--out", out, true, NULL))
        return 2;
    idm_sweep_comm comm = {.rank = 0, .size = 1};
    int rc = dry ? 0 : cli_mpi_init(&argc, &argv, &comm);
    if (rc)
        return rc;
    if (comm.size > 1 && workers > 1) {
        if (comm.rank == 0)
            cli_error("reproduce", "--workers does not combine with mpirun: use -np");
        cli_mpi_finalize();
        return 2;
    }
    const bool rank0 = comm.rank == 0;
    const double t0 = (double)time(NULL);
    char main_plan[3100], sphere_dir[3100], sphere_plan[3200];
    snprintf(main_plan, sizeof main_plan, "%s/plan.ini", out);
    snprintf(sphere_dir, sizeof sphere_dir, "%s/sphere", out);
    snprintf(sphere_plan, sizeof sphere_plan, "%s/plan.ini", sphere_dir);
    if (rank0) {
        rc = make_dir(out);
        if (!rc)
            rc = make_dir(sphere_dir);
        if (!rc)
            rc = put_plan(main_plan, sc->main_plan, sc->name);
        if (!rc)
            rc = put_plan(sphere_plan, sc->sphere_plan, sc->name);
    }
    if (comm.size > 1) {
        int flag = rc;
        comm.allreduce_max(comm.user, &flag, 1);
        rc = flag;
    }
    if (rc) {
        cli_mpi_finalize();
        return rc;
    }
    idm_sweep_plan mp, sp;
    if (idm_sweep_plan_load(main_plan, &mp) != IDM_OK) {
        if (rank0)
            cli_error("reproduce", "%s", idm_last_error());
        cli_mpi_finalize();
        return 1;
    }
    if (idm_sweep_plan_load(sphere_plan, &sp) != IDM_OK) {
        if (rank0)
            cli_error("reproduce", "%s", idm_last_error());
        idm_sweep_plan_free(&mp);
        cli_mpi_finalize();
        return 1;
    }
    if (rank0) {
        printf("reproduce --scale %s into %s\n", sc->name, out);
        print_cost("  main sweep (plan.ini)", &mp, out);
        print_cost("  side study (sphere/plan.ini)", &sp, sphere_dir);
        fflush(stdout);
    }
    if (dry) {
        idm_sweep_plan_print(&mp, out, IDM_SWEEP_NS_PER_STEP, stdout);
        printf("\n");
        idm_sweep_plan_print(&sp, sphere_dir, IDM_SWEEP_NS_PER_STEP, stdout);
        idm_sweep_plan_free(&mp);
        idm_sweep_plan_free(&sp);
        return 0;
    }
    idm_sweep_options o = {.out_dir = out, .workers = (int)workers, .quiet = quiet,
                           .comm = comm.size > 1 ? &comm : NULL, .ns_per_step = IDM_SWEEP_NS_PER_STEP,
                           .progress_seconds = progress};
    o.threads = threads > 0 ? (int)threads : cli_sweep_default_threads(&mp, (int)workers);
    idm_sweep_report mr, sr;
    idm_status st = IDM_OK;
    if (report_only) {
        folder_state(&mp, out, &mr);
        folder_state(&sp, sphere_dir, &sr);
        /* a sweep not started yet has no runs folder: analyse it as empty */
        char runs[3300];
        snprintf(runs, sizeof runs, "%s/runs", out);
        rc = rank0 ? make_dir(runs) : 0;
        snprintf(runs, sizeof runs, "%s/runs", sphere_dir);
        if (!rc && rank0)
            rc = make_dir(runs);
        if (rc)
            st = IDM_ERR_IO;
    } else {
        st = idm_sweep_execute(&mp, &o, &mr);
    }
    if (st == IDM_OK && !report_only) {
        o.out_dir = sphere_dir;
        o.threads = threads > 0 ? (int)threads : cli_sweep_default_threads(&sp, (int)workers);
        st = idm_sweep_execute(&sp, &o, &sr);
    }
    if (st != IDM_OK) {
        if (rank0)
            cli_error("reproduce", "%s", idm_last_error());
        idm_sweep_plan_free(&mp);
        idm_sweep_plan_free(&sp);
        cli_mpi_finalize();
        return st == IDM_ERR_INTERRUPTED ? 1 : idm_status_exit_code(st);
    }
    rc = 0;
    if (rank0) {
        char runs_dir[3100], sphere_runs[3200];
        snprintf(runs_dir, sizeof runs_dir, "%s/runs", out);
        snprintf(sphere_runs, sizeof sphere_runs, "%s/runs", sphere_dir);
        idm_run_set ms, ms_outside, ss, ss_outside;
        idm_analysis ma, sa;
        idm_paper_protocol mpp;
        rc = analyse(runs_dir, sc->fit_lo, sc->fit_hi, out, quiet, &ms, &ms_outside, &ma, out, &mpp);
        if (!rc) {
            /* the side study is fitted over all its runs: it is outside the paper's grid by design */
            rc = analyse(sphere_runs, 0, INFINITY, sphere_dir, true, &ss, &ss_outside, &sa, NULL, NULL);
            if (!rc) {
                rc = write_report(out, sc, &mp, &sp, &mr, &sr, &ms, &ms_outside, &ma, &ss, (double)time(NULL) - t0,
                                  report_only, quiet);
                if (!rc && !quiet) {
                    idm_analysis_print(&ms, &ma, stdout);
                    printf("\nreport: %s/REPORT.md, figures: %s/fig1.png ... fig7.png\n", out, out);
                }
                idm_analysis_free(&sa);
                idm_runs_free(&ss);
                idm_runs_free(&ss_outside);
            }
            idm_paper_protocol_free(&mpp);
            idm_analysis_free(&ma);
            idm_runs_free(&ms);
            idm_runs_free(&ms_outside);
        }
        if (!rc && (mr.failed || sr.failed)) {
            fprintf(stderr, "impactdem reproduce: %d + %d runs failed (see sweep.json); the report says so\n",
                    mr.failed, sr.failed);
            rc = 1;
        }
    }
    idm_sweep_plan_free(&mp);
    idm_sweep_plan_free(&sp);
    cli_mpi_finalize();
    return rc;
}
