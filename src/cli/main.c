/* impactdem: the command-line program, a thin layer over libimpactdem. */
#include <getopt.h>
#include <gsl/gsl_errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "impactdem/version.h"

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command COMMANDS[] = {
    {"collide", cmd_collide, "two grains (or a grain and a wall) meeting: e_n, e_t, spins, contact time t_c"},
    {"config", cmd_config, "print the full effective configuration with units"},
    {"model", cmd_model, "eq. (4.2) of the paper: delta and t_s of the two-force model"},
    {"plan", cmd_plan, "what one experiment takes before it runs: its depth, bed, time and cost"},
    {"fit", cmd_fit, "a measured z(t): its force law k, d_1 (eq. 4.1), a_z, a_v, beside eq. (4.2) and a run"},
    {"analyze", cmd_analyze, "a sweep of runs: alpha, beta, A, a_z, a_v, d_1, t_s plateau; figs. 1-7"},
    {"prepare", cmd_prepare, "prepare a granular bed by sedimentation (HDF5 bed file)"},
    {"impact", cmd_impact, "throw the projectile onto a bed: z(t), v(t), force, delta, t_s"},
    {"demo", cmd_demo, "the main job: a small bed, one impact, z(t) plot, snapshot and movie"},
    {"bench", cmd_bench, "cost per particle-step on a settled bed (PERF line)"},
    {"inspect", cmd_inspect, "a bed file: grains, box, measured properties, provenance"},
    {"export", cmd_export, "a bed file as LAMMPS data (atom_style sphere) and/or VTK (.vtp)"},
    {"render", cmd_render, "a bed file as a PNG picture coloured by speed, pressure or id"},
    {"movie", cmd_movie, "a run's frames as an MP4 movie (H.264), time, depth and speed on each frame"},
    {"import", cmd_import, "a LAMMPS data file (atom_style sphere, 2D) as a bed file"},
    {"sweep", cmd_sweep, "many runs from a plan: shared beds, restart, local workers or MPI ranks"},
    {"reproduce", cmd_reproduce, "the paper end to end: plan, sweep, analysis, figures and REPORT.md"},
};
enum { N_COMMANDS = sizeof COMMANDS / sizeof COMMANDS[0] };

static void usage(FILE *out)
{
    fprintf(out, "impactdem %s: 2D DEM of a sphere impacting a granular bed, frictionless or frictional\n"
                 "(Seguin, Bertho, Gondret & Crassous, EPL 2009)\n\n"
                 "usage: impactdem <command> [options]   (impactdem <command> --help for its options)\n\n"
                 "commands:\n", IDM_VERSION_STRING);
    for (int i = 0; i < N_COMMANDS; i++)
        fprintf(out, "  %-10s %s\n", COMMANDS[i].name, COMMANDS[i].summary);
    fprintf(out, "\n  --version  print the version\n  --help     this text\n");
}

/* OpenMP's idle threads. With no wait policy given, libgomp spins 300,000
 * times (~11 ms here) at every barrier before it sleeps: on a machine with
 * other work, a thread spinning on one core while the thread it waits for
 * shares the other with someone else slows each step to a scheduler time
 * slice (2 threads ran 50-100 times slower than 1 beside a busy core). A
 * spin of 1,000 (~36 us) covers the serial gap between a step's parallel
 * regions, so a normal run keeps its speed, and yields the core when the
 * wait is long (measurements and the choice in bench/NOTES.md, "OpenMP
 * wait policy"). libgomp reads the
 * policy only as it loads, before main(), so unless the user chose one
 * (OMP_WAIT_POLICY or GOMP_SPINCOUNT in the environment), the program runs
 * itself again with GOMP_SPINCOUNT set. Process-level, so here, never in
 * the library. IMPACTDEM_OMP_WAIT tells `bench` whose choice it is. */
#define IDM_GOMP_SPINCOUNT "1000"

static void choose_omp_wait(char **argv)
{
    if (getenv("OMP_WAIT_POLICY") || getenv("GOMP_SPINCOUNT"))
        return;
    if (setenv("GOMP_SPINCOUNT", IDM_GOMP_SPINCOUNT, 1) != 0)
        return;
    setenv("IMPACTDEM_OMP_WAIT", "GOMP_SPINCOUNT=" IDM_GOMP_SPINCOUNT " (set by impactdem)", 1);
    execv("/proc/self/exe", argv);
    /* no /proc: go on as libgomp chose, and say nothing was set */
    unsetenv("GOMP_SPINCOUNT");
    unsetenv("IMPACTDEM_OMP_WAIT");
}

int main(int argc, char **argv)
{
    choose_omp_wait(argv);
    /* the library reports GSL's errors as status codes; GSL's default
     * handler would abort the program instead */
    gsl_set_error_handler_off();
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return 0;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("impactdem %s (source commit %s)\n", IDM_VERSION_STRING, idm_source_commit);
        return 0;
    }
    opterr = 0; /* getopt's own messages: cli_usage_error words them, as JSON too */
    for (int i = 2; i < argc; i++) /* anywhere: an error may come before getopt reaches it */
        if (strcmp(argv[i], "--json") == 0)
            cli_set_json(true);
    idm_roots roots; /* a bad IDM_ROOTS is refused before any command starts */
    if (!cli_roots(&roots))
        return cli_finish(2);
    for (int i = 0; i < N_COMMANDS; i++)
        if (strcmp(argv[1], COMMANDS[i].name) == 0)
            return cli_finish(COMMANDS[i].run(argc - 1, argv + 1));
    cli_error(NULL, "unknown command '%s' (impactdem --help lists them)", argv[1]);
    return 2;
}
