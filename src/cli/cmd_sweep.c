/* `impactdem sweep PLAN.ini --out DIR`: many impact runs from a plan, with
 * shared beds, restart, local workers or MPI ranks (docs/sweeps.md). */
#include <getopt.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "cli_output.h"
#include "mpi_wrap.h"
#include "sweep_cli.h"

static const char *HELP =
    "usage: impactdem sweep PLAN.ini --out DIR [--workers N] [--threads T] [--retry-failed]\n"
    "                         [--progress-every S] [--quiet]\n"
    "       impactdem sweep PLAN.ini --dry-run [--out DIR] [--ns-per-step X]\n"
    "       mpirun -np N impactdem sweep PLAN.ini --out DIR [--threads T]\n"
    "Runs every impact of the plan (an INI file: [sweep] d, rho_ratio, vi or vi_over_V, x0, seeds;\n"
    "[bed] width_factor, min_width, margin_factor, min_height_factor; engine sections as for --config;\n"
    "see docs/sweeps.md). Beds go to DIR/beds, runs to DIR/runs/<name>/, the record to DIR/sweep.json.\n"
    "Rerunning continues: done runs are skipped, failed ones kept (unless --retry-failed), checkpointed\n"
    "ones resumed.\n"
    "  --out DIR            sweep folder\n"
    "  --workers N          local worker processes, one run each at a time (default 1)\n"
    "  --threads T          OpenMP threads per run (default: the cores / (workers x local ranks))\n"
    "  --retry-failed       run again the runs that have failed.json\n"
    "  --dry-run            print the runs, beds, their state in DIR and the estimated cost; run nothing\n"
    "  --ns-per-step X      cost of a particle-step for the estimate, ns (default 12: 2 threads here)\n"
    "  --progress-every S   a progress line at least every S seconds of wall time during runs (default 300)\n"
    "  --quiet              no progress lines\n"
    "  --help               this text\n"
    "exit: 0 every run done, 1 some runs failed or the sweep was interrupted, 2 bad plan or arguments\n";

int cli_sweep_default_threads(const idm_sweep_plan *plan, int workers)
{
    if (plan->params.integration.threads > 0)
        return plan->params.integration.threads;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    if (cores < 1)
        cores = 1;
    long share = cores / ((long)(workers > 0 ? workers : 1) * cli_mpi_local_size());
    return share >= 1 ? (int)share : 1;
}

int cli_sweep_plan_execute(const char *command, const char *plan_path, const idm_sweep_options *o,
                           idm_sweep_report *report)
{
    idm_sweep_plan plan;
    const bool rank0 = !o->comm || o->comm->rank == 0;
    idm_status st = idm_sweep_plan_load(plan_path, &plan);
    if (st != IDM_OK) {
        if (rank0)
            cli_error(command, "%s", idm_last_error());
        return cli_exit_code(st);
    }
    idm_sweep_options opt = *o;
    /* Processes and threads beyond the processors only slow every run down
     * (each step ends at a barrier that waits for a descheduled thread):
     * workers x local ranks x threads is capped to them, the same on every
     * rank, warned about once. */
    const int procs = omp_get_num_procs(), ranks = cli_mpi_local_size() > 0 ? cli_mpi_local_size() : 1;
    if (procs > 0 && opt.workers * ranks > procs) {
        const int w = procs / ranks > 0 ? procs / ranks : 1;
        if (rank0)
            fprintf(stderr, "impactdem %s: warning: --workers %d%s is more than the %d processors this process may "
                            "use: using %d\n", command, opt.workers, ranks > 1 ? " on each of the local ranks" : "",
                    procs, w);
        opt.workers = w;
    }
    const bool asked = opt.threads > 0;
    if (opt.threads <= 0)
        opt.threads = cli_sweep_default_threads(&plan, opt.workers);
    const int share = procs / (opt.workers * ranks) > 0 ? procs / (opt.workers * ranks) : 1;
    if (procs > 0 && opt.threads > share) {
        if (rank0)
            fprintf(stderr, "impactdem %s: warning: %s %d on %d worker%s%s is more than the %d processors this "
                            "process may use: using %d thread%s per run\n", command,
                    asked ? "--threads" : "integration.threads", opt.threads, opt.workers, opt.workers > 1 ? "s" : "",
                    ranks > 1 ? " per local rank" : "", procs, share, share > 1 ? "s" : "");
        opt.threads = share;
    }
    st = cli_sweep_execute(&plan, &opt, report);
    idm_sweep_plan_free(&plan);
    if (st != IDM_OK) {
        if (rank0 || st != IDM_ERR_INTERRUPTED)
            cli_error(command, "%s", idm_last_error());
        return st == IDM_ERR_ARGUMENT ? 2 : 1;
    }
    if (report->failed > 0 || report->pending > 0) {
        if (rank0)
            fprintf(stderr, "impactdem %s: %d of %d runs failed%s (see %s/sweep.json)\n", command, report->failed,
                    report->runs, report->pending ? ", some are pending" : "", o->out_dir);
        return 1;
    }
    return 0;
}

int cmd_sweep(int argc, char **argv)
{
    enum { O_OUT = 1, O_WORKERS, O_THREADS, O_RETRY, O_DRY, O_NS, O_PROGRESS, O_QUIET, O_HELP };
    static const struct option opts[] = {{"out", required_argument, 0, O_OUT},
                                         {"workers", required_argument, 0, O_WORKERS},
                                         {"threads", required_argument, 0, O_THREADS},
                                         {"retry-failed", no_argument, 0, O_RETRY},
                                         {"dry-run", no_argument, 0, O_DRY},
                                         {"ns-per-step", required_argument, 0, O_NS},
                                         {"progress-every", required_argument, 0, O_PROGRESS},
                                         {"quiet", no_argument, 0, O_QUIET},
                                         {"help", no_argument, 0, O_HELP},
                                         {0, 0, 0, 0}};
    const char *out = NULL;
    long workers = 1, threads = 0;
    double ns = IDM_SWEEP_NS_PER_STEP, progress = 300.0;
    bool retry = false, dry = false, quiet = false;
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        switch (opt) {
        case O_OUT: out = optarg; break;
        case O_WORKERS:
            if (!cli_parse_int("--workers", optarg, &workers)) return 2;
            if (workers < 1 || workers > 1024) {
                cli_error("sweep", "--workers %ld: must be between 1 and 1024", workers);
                return 2;
            }
            break;
        case O_THREADS:
            if (!cli_parse_int("--threads", optarg, &threads)) return 2;
            if (threads < 1 || threads > 1024) {
                cli_error("sweep", "--threads %ld: must be between 1 and 1024", threads);
                return 2;
            }
            break;
        case O_RETRY: retry = true; break;
        case O_DRY: dry = true; break;
        case O_NS:
            if (!cli_parse_positive("sweep", "--ns-per-step", optarg, NULL, &ns)) return 2;
            break;
        case O_PROGRESS:
            if (!cli_parse_positive("sweep", "--progress-every", optarg, "seconds", &progress)) return 2;
            break;
        case O_QUIET: quiet = true; break;
        case O_HELP: fputs(HELP, stdout); return 0;
        default: return cli_usage_error("sweep", argv, HELP);
        }
    }
    if (optind >= argc) {
        cli_error("sweep", "the plan file PLAN.ini is required");
        fputs(HELP, stderr);
        return 2;
    }
    if (optind + 1 < argc) {
        cli_error("sweep", "unexpected argument '%s'", argv[optind + 1]);
        return 2;
    }
    const char *plan_path = argv[optind];
    if (dry) {
        idm_sweep_plan plan;
        idm_status st = idm_sweep_plan_load(plan_path, &plan);
        if (st != IDM_OK) {
            cli_error("sweep", "%s", idm_last_error());
            return cli_exit_code(st);
        }
        const int refused = idm_sweep_plan_print(&plan, out, ns, stdout);
        idm_sweep_plan_free(&plan);
        if (refused > 0) /* the plan's load refuses them too: a bed changed since */
            cli_error("sweep", "%d bed file%s the plan names cannot be used (above)", refused, refused == 1 ? "" : "s");
        return refused > 0 ? 2 : 0;
    }
    if (!out) {
        cli_error("sweep", "--out DIR is required");
        return 2;
    }
    if (!cli_output_ok("sweep", "--out", out, true, NULL))
        return 2;
    idm_sweep_comm comm;
    int rc = cli_mpi_init(&argc, &argv, &comm);
    if (rc)
        return rc;
    if (comm.size > 1 && workers > 1) {
        if (comm.rank == 0)
            cli_error("sweep", "--workers does not combine with mpirun: use -np for the ranks");
        cli_mpi_finalize();
        return 2;
    }
    idm_sweep_options o = {.out_dir = out, .workers = (int)workers, .threads = (int)threads, .quiet = quiet,
                           .retry_failed = retry, .comm = comm.size > 1 ? &comm : NULL, .ns_per_step = ns,
                           .progress_seconds = progress};
    idm_sweep_report rep;
    rc = cli_sweep_plan_execute("sweep", plan_path, &o, &rep);
    cli_mpi_finalize();
    return rc;
}
