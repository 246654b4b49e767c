/* `impactdem reproduce --scale quick|paper|tiny|friction|friction-tiny --out
 * DIR`: the paper end to end, or the friction campaign. The paper's scales: Writes the built-in plan of the scale to DIR/plan.ini (and the
 * mass-model side study to DIR/sphere/plan.ini), prints their estimated
 * cost, runs both sweeps, analyses DIR/runs (figures fig1..fig7 into DIR)
 * and DIR/sphere/runs, and writes DIR/REPORT.md: every number the paper
 * states beside the reproduced one, with its standard error, the number of
 * runs and whether the two agree within the combined error.
 *
 * The friction campaign's: three sweeps, DIR/mu, DIR/mu_flat and
 * DIR/exponents (plans/SCALE-PART.ini), the last analysed at mu = 0 and at
 * its frictional coefficient (figures in DIR/exponents/mu0 and mu<M>), and
 * DIR/REPORT.md (friction_report.h; docs/friction/plan.md).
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
#include "impactdem/friction_report.h"
#include "impactdem/model.h"
#include "impactdem/paper_protocol.h"
#include "impactdem/paper_report.h"
#include "impactdem/version.h"
#include "io/io_internal.h"
#include "mpi_wrap.h"
#include "run/run_folder.h"
#include "sweep_cli.h"

/* ------------------------------------------------------------ plans */

/* The plans are data (share/impactdem/plans/, installed with the program,
 * found by cli_data_read): SCALE.ini and SCALE-sphere.ini. */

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

static const char FRICTION_TINY_COST[] =
    "The tiny scale tests the pipeline, not the physics: one impact of a 4 mm projectile into beds of a few "
    "hundred grains at mu = 0 and 0.3, on two beds each, cut at impact.max_time = 20 ms (delta and t_s are the "
    "depth and time at the cut); the fits of delta(mu) need two coefficients above 0 and are reported as "
    "undetermined; the exponents and the force decomposition cannot be determined from four runs at one "
    "density.";

typedef struct scale_def {
    const char *name;
    bool friction; /* the friction campaign: plans/NAME-PART.ini, its own report */
    const char *main_plan, *sphere_plan; /* under share/impactdem/ */
    const char *cost_text; /* NULL: the paper's grid */
    /* the main sweep's fits use the runs with fit_lo <= d/d_g <= fit_hi: at the
     * paper scale the paper's 20-100 d_g, so that reference runs outside it
     * (the side study's d = 10 mm) do not move the paper's numbers */
    double fit_lo, fit_hi;
} scale_def;

static const scale_def SCALES[] = {
    {"paper", false, "plans/paper.ini", "plans/paper-sphere.ini", NULL, 20, 100},
    {"quick", false, "plans/quick.ini", "plans/quick-sphere.ini", QUICK_COST, 0, INFINITY},
    {"tiny", false, "plans/tiny.ini", "plans/tiny-sphere.ini", TINY_COST, 0, INFINITY},
    {"friction", true, NULL, NULL, NULL, 0, INFINITY},
    {"friction-tiny", true, NULL, NULL, FRICTION_TINY_COST, 0, INFINITY},
};

static const char *HELP =
    "usage: impactdem reproduce --scale quick|paper|tiny|friction|friction-tiny --out DIR [--workers N] [--threads T]\n"
    "                           [--progress-every S] [--dry-run | --report-only] [--quiet]\n"
    "Writes the built-in plan of the scale to DIR/plan.ini (and the mass_model = sphere side study to\n"
    "DIR/sphere/plan.ini), prints their estimated cost, runs both sweeps (continuing a previous\n"
    "invocation), analyses the runs (fig1..fig7.png into DIR) and writes DIR/REPORT.md: every number the\n"
    "paper states beside the reproduced value, its standard error, the runs behind it and whether they agree.\n"
    "  --scale S     paper: the paper's grid (~1.4e13 particle-steps: about a day of a 2-core machine at\n"
    "                ~4 ns each on 2 threads); quick: small diameters, under an hour on 2 cores; tiny: 4 + 4\n"
    "                runs of a few hundred grains (CI, under a minute); friction: the friction campaign\n"
    "                (docs/friction/plan.md), three sweeps DIR/mu, DIR/mu_flat, DIR/exponents and their\n"
    "                REPORT.md; friction-tiny: its pipeline on beds of a few hundred grains (CI)\n"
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
        snprintf(p, sizeof p, "%.3100s/runs/%s", dir, plan->runs[k].name);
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
    return idm__make_dir(dir, false) == IDM_OK ? 0 : (cli_error("reproduce", "%s", idm_last_error()), 1);
}

/* Write the plan (data file `plan`), or check that the one there is the same. */
static int put_plan_text(const char *path, const char *text, const char *scale)
{
    char *old = NULL; /* absent or unreadable: written (the output rule then judges the path) */
    if (idm__input_read(path, "plan", 1u << 20, &old, NULL) == IDM_OK) {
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

static int put_plan(const char *path, const char *plan, const char *scale)
{
    char *text = cli_data_read(plan);
    if (!text)
        return 1; /* the message is printed */
    const int rc = put_plan_text(path, text, scale);
    free(text);
    return rc;
}

/* The plan's estimate, and when dir holds runs already done, what they
 * measured of this machine for the runs still to do. */
static void print_cost(const char *what, const idm_sweep_plan *plan, const char *dir)
{
    double rs, bs, rw, bw;
    idm_sweep_plan_cost(plan, &rs, &bs);
    idm_sweep_plan_cost_weighted(plan, &rw, &bw);
    double s = (rw + bw) * IDM_SWEEP_NS_PER_STEP * 1e-9;
    char fr[64] = "";
    if (rw + bw > rs + bs)
        snprintf(fr, sizeof fr, ", a frictional one %g times that", idm_sweep_friction_cost(2));
    printf("%s: %d runs, %d beds, estimated %.3g particle-steps = %.2f h at %g ns per particle-step (2 threads)%s\n",
           what, plan->n_runs, plan->n_beds, rs + bs, s / 3600.0, IDM_SWEEP_NS_PER_STEP, fr);
    double ns, ratio, left;
    const int m = idm_sweep_measured_speed(plan, dir, 0, &ns, &ratio, &left);
    if (m == 0)
        return;
    const double h = left * ratio * ns * 1e-9 / 3600.0;
    printf("    measured on the %d run%s done: %.3g ns per particle-step of a run, %.3g times the estimate; the runs "
           "left take %.3g h of one worker (%.3g h on 2), beds not included\n",
           m, m == 1 ? "" : "s", ns, ratio, h, h / 2);
}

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

/* Analyse one sweep folder: load DIR/runs, move the runs with d/d_g outside
 * [lo, hi] to `outside`, fit the rest, figures into `figdir` (NULL: none). */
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
        st = cli_analysis_figures(set, a, figdir, quiet ? NULL : stderr);
        if (st != IDM_OK) {
            cli_error("reproduce", "%s", idm_last_error());
            const bool had_protocol = pp && a->protocol;
            idm_analysis_free(a); /* before the protocol it points to */
            if (had_protocol)
                idm_paper_protocol_free(pp);
            idm_runs_free(set);
            idm_runs_free(outside);
            return 1;
        }
    }
    return 0;
}

/* The friction campaign's part at coefficient mu: the runs of `all` at mu
 * moved into `set` (the rest stay), analysed, their figures into figdir. */
static int analyse_at_mu(idm_run_set *all, double mu, const char *figdir, bool quiet, idm_run_set *set,
                         idm_analysis *a)
{
    memset(a, 0, sizeof *a);
    idm_run_set rest;
    idm_status st = idm_runs_split_by_friction(all, mu, &rest); /* all: the runs at mu */
    if (st == IDM_OK) {
        *set = *all;
        *all = rest;
        memset(&rest, 0, sizeof rest);
        idm_analysis_options ao;
        idm_analysis_options_default(&ao);
        st = idm_analysis_run(set, &ao, a);
        if (st == IDM_OK && (st = cli_analysis_figures(set, a, figdir, quiet ? NULL : stderr)) != IDM_OK)
            idm_analysis_free(a);
        if (st != IDM_OK)
            idm_runs_free(set);
    }
    if (st != IDM_OK) {
        cli_error("reproduce", "%s", idm_last_error());
        return 1;
    }
    return 0;
}

/* --scale friction|friction-tiny: its three sweeps and REPORT.md (see the
 * top of this file); the MPI ranks as for the paper's scales. */
static int reproduce_friction(const scale_def *sc, const char *out, idm_sweep_comm *comm, long workers,
                              long threads, double progress, bool dry, bool report_only, bool quiet)
{
    enum { N = IDM_FRICTION_PARTS };
    const bool rank0 = comm->rank == 0;
    char dirs[N][3100], plan_paths[N][3200], data[N][96];
    int rc = rank0 ? make_dir(out) : 0;
    for (int k = 0; k < N; k++) {
        snprintf(dirs[k], sizeof dirs[k], "%.3000s/%s", out, idm_friction_part_names[k]);
        snprintf(plan_paths[k], sizeof plan_paths[k], "%.3050s/plan.ini", dirs[k]);
        snprintf(data[k], sizeof data[k], "plans/%s-%s.ini", sc->name, idm_friction_part_names[k]);
        if (!rc && rank0)
            rc = make_dir(dirs[k]);
        if (!rc && rank0)
            rc = put_plan(plan_paths[k], data[k], sc->name);
    }
    if (comm->size > 1) {
        int flag = rc;
        comm->allreduce_max(comm->user, &flag, 1);
        rc = flag;
    }
    idm_sweep_plan plans[N];
    memset(plans, 0, sizeof plans);
    for (int k = 0; k < N && !rc; k++)
        if (idm_sweep_plan_load(plan_paths[k], &plans[k]) != IDM_OK) {
            if (rank0)
                cli_error("reproduce", "%s", idm_last_error());
            rc = 1;
        }
    if (!rc && rank0) {
        printf("reproduce --scale %s into %s\n", sc->name, out);
        for (int k = 0; k < N; k++) {
            char what[64];
            snprintf(what, sizeof what, "  %s/plan.ini", idm_friction_part_names[k]);
            print_cost(what, &plans[k], dirs[k]);
        }
        fflush(stdout);
    }
    for (int k = 0; k < N && !rc && dry; k++) {
        idm_sweep_plan_print(&plans[k], dirs[k], IDM_SWEEP_NS_PER_STEP, stdout);
        printf("\n");
    }
    idm_sweep_report reps[N];
    memset(reps, 0, sizeof reps);
    for (int k = 0; k < N && !rc && !dry; k++) {
        if (report_only) {
            folder_state(&plans[k], dirs[k], &reps[k]);
            continue;
        }
        idm_sweep_options o = {.out_dir = dirs[k], .workers = (int)workers, .quiet = quiet,
                               .comm = comm->size > 1 ? comm : NULL, .ns_per_step = IDM_SWEEP_NS_PER_STEP,
                               .progress_seconds = progress};
        o.threads = threads > 0 ? (int)threads : cli_sweep_default_threads(&plans[k], (int)workers);
        const idm_status st = cli_sweep_execute(&plans[k], &o, &reps[k]);
        if (st != IDM_OK) {
            if (rank0)
                cli_error("reproduce", "%s", idm_last_error());
            rc = st == IDM_ERR_INTERRUPTED ? 1 : cli_exit_code(st);
        }
    }
    if (!rc && !dry && rank0) {
        /* every part's runs (a part not started yet has no runs folder: analysed as empty) */
        idm_run_set sets[N], plain, rough;
        idm_analysis pa, ra;
        memset(sets, 0, sizeof sets);
        for (int k = 0; k < N && !rc; k++) {
            char runs[3300];
            snprintf(runs, sizeof runs, "%.3050s/runs", dirs[k]);
            rc = make_dir(runs);
            if (!rc && idm_runs_load(runs, &sets[k]) != IDM_OK)
                rc = (cli_error("reproduce", "%s", idm_last_error()), 1);
        }
        const double mu = idm_friction_exponents_mu(&plans[IDM_FRICTION_EXPONENTS]);
        char fig0[3300], fig1[3300];
        snprintf(fig0, sizeof fig0, "%.3050s/mu0", dirs[IDM_FRICTION_EXPONENTS]);
        snprintf(fig1, sizeof fig1, "%.3050s/mu%g", dirs[IDM_FRICTION_EXPONENTS], mu);
        if (!rc && !(mu > 0))
            rc = (cli_error("reproduce", "%s has no frictional series", plan_paths[IDM_FRICTION_EXPONENTS]), 1);
        if (!rc && !(rc = analyse_at_mu(&sets[IDM_FRICTION_EXPONENTS], 0.0, fig0, quiet, &plain, &pa))) {
            if (!(rc = analyse_at_mu(&sets[IDM_FRICTION_EXPONENTS], mu, fig1, quiet, &rough, &ra))) {
                const idm_friction_report rep = {
                    .dir = out, .scale = sc->name, .cost_text = sc->cost_text,
                    .plans = {&plans[0], &plans[1], &plans[2]}, .states = {&reps[0], &reps[1], &reps[2]},
                    .mu_runs = &sets[IDM_FRICTION_MU], .flat_runs = &sets[IDM_FRICTION_FLAT],
                    .exponents_runs = {&plain, &rough}, .exponents_mu = mu,
                    .plain = &pa, .rough = &ra, .window = pa.options.window, .report_only = report_only};
                if (idm_friction_report_write(&rep) != IDM_OK)
                    rc = (cli_error("reproduce", "%s", idm_last_error()), 1);
                static const char *const figure[] = {"delta_mu"};
                if (!rc)
                    cli_gnuplot(out, figure, 1, quiet ? NULL : stderr);
                if (!rc && !quiet)
                    printf("report: %s/REPORT.md, figures: %s/delta_mu.png, %s/, %s/\n", out, out, fig0, fig1);
                idm_analysis_free(&ra);
                idm_runs_free(&rough);
            }
            idm_analysis_free(&pa);
            idm_runs_free(&plain);
        }
        for (int k = 0; k < N; k++)
            idm_runs_free(&sets[k]);
        if (!rc && (reps[0].failed || reps[1].failed || reps[2].failed)) {
            fprintf(stderr, "impactdem reproduce: %d + %d + %d runs failed (see each part's sweep.json); the report "
                            "says so\n", reps[0].failed, reps[1].failed, reps[2].failed);
            rc = 1;
        }
    }
    for (int k = 0; k < N; k++)
        idm_sweep_plan_free(&plans[k]);
    cli_mpi_finalize();
    return rc;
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
                cli_error("reproduce", "--scale '%s': expected quick, paper, tiny, friction or friction-tiny", optarg);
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
    if (sc->friction)
        return reproduce_friction(sc, out, &comm, workers, threads, progress, dry, report_only, quiet);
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
        st = cli_sweep_execute(&mp, &o, &mr);
    }
    if (st == IDM_OK && !report_only) {
        o.out_dir = sphere_dir;
        o.threads = threads > 0 ? (int)threads : cli_sweep_default_threads(&sp, (int)workers);
        st = cli_sweep_execute(&sp, &o, &sr);
    }
    if (st != IDM_OK) {
        if (rank0)
            cli_error("reproduce", "%s", idm_last_error());
        idm_sweep_plan_free(&mp);
        idm_sweep_plan_free(&sp);
        cli_mpi_finalize();
        return st == IDM_ERR_INTERRUPTED ? 1 : cli_exit_code(st);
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
                const idm_paper_report rep = {out, {sc->name, sc->cost_text, sc->fit_lo, sc->fit_hi}, &mp, &sp, &mr,
                                              &sr, &ms, &ms_outside, &ss, &ma, (double)time(NULL) - t0, report_only};
                rc = idm_paper_report_write(&rep) == IDM_OK ? 0 : (cli_error("reproduce", "%s", idm_last_error()), 1);
                static const char *const side[] = {"side_study"};
                if (!rc)
                    cli_gnuplot(out, side, 1, quiet ? NULL : stderr);
                if (!rc && !quiet) {
                    idm_analysis_print(&ms, &ma, stdout);
                    printf("\nreport: %s/REPORT.md, figures: %s/fig1.png ... fig7.png\n", out, out);
                }
                idm_analysis_free(&sa);
                idm_runs_free(&ss);
                idm_runs_free(&ss_outside);
            }
            idm_analysis_free(&ma); /* before the protocol it points to */
            idm_paper_protocol_free(&mpp);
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
