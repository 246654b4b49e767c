/* impactdem: the command-line program, a thin layer over libimpactdem. */
#include <gsl/gsl_errno.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "impactdem/version.h"

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command COMMANDS[] = {
    {"collide", cmd_collide, "two-grain collision: restitution e_n and contact time t_c"},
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
    fprintf(out, "impactdem %s: 2D DEM of a sphere impacting a frictionless granular bed\n"
                 "(Seguin, Bertho, Gondret & Crassous, EPL 2009)\n\n"
                 "usage: impactdem <command> [options]   (impactdem <command> --help for its options)\n\n"
                 "commands:\n", IDM_VERSION_STRING);
    for (int i = 0; i < N_COMMANDS; i++)
        fprintf(out, "  %-10s %s\n", COMMANDS[i].name, COMMANDS[i].summary);
    fprintf(out, "\n  --version  print the version\n  --help     this text\n");
}

int main(int argc, char **argv)
{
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
    for (int i = 0; i < N_COMMANDS; i++)
        if (strcmp(argv[1], COMMANDS[i].name) == 0)
            return COMMANDS[i].run(argc - 1, argv + 1);
    fprintf(stderr, "impactdem: error: unknown command '%s' (impactdem --help lists them)\n", argv[1]);
    return 2;
}
