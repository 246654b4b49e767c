/* `impactdem prepare`: a bed by sedimentation, saved as HDF5. */
#include <cJSON.h>
#include <getopt.h>
#include <math.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_output.h"
#include "impactdem/prepare.h"
#include "util/progress.h"

static const char *HELP =
    "usage: impactdem prepare --out BED.h5 --width W (--height H | --grains N) [--seed S] [options]\n"
    "Prepares a bed by sedimentation (protocol in docs/bed.md) and saves it.\n"
    "  --out FILE     bed file to write (HDF5)\n"
    "  --width W      box width, m\n"
    "  --height H     bed height, m (grains computed for packing fraction 0.83)\n"
    "  --grains N     number of grains\n"
    "  --seed S       random seed (default bed.seed)\n"
    "  --checkpoint FILE  save the preparation's state to FILE every impact.checkpoint_minutes\n"
    "                 and at SIGINT/SIGTERM (exit 1), and go on from FILE when it exists;\n"
    "                 FILE is removed once the bed is written\n" CLI_COMMON_HELP;

static bool on_progress(void *user, const idm_prepare_progress *pr)
{
    idm_progress *prog = user;
    char text[200];
    snprintf(text, sizeof text, "%-8s t=%.4fs KE/grain=%.2e J vmax=%.2e m/s", pr->stage, pr->sim_time,
             pr->kinetic_per_grain, pr->max_speed);
    /* fraction: rough, from the kinetic energy's approach to the threshold */
    idm_progress_update(prog, pr->stage[0] == 's' ? 0.3 : (pr->stage[0] == 'h' ? 0.6 : 0.95), text, false);
    return !cli_stop_requested(NULL); /* a signal is caught only with --checkpoint; else it ends the process */
}

int cmd_prepare(int argc, char **argv)
{
    static const struct option opts[] = {{"out", required_argument, 0, 'o'}, {"width", required_argument, 0, 'w'},
                                         {"height", required_argument, 0, 'h'}, {"grains", required_argument, 0, 'n'},
                                         {"seed", required_argument, 0, 's'}, {"checkpoint", required_argument, 0, 'c'},
                                         CLI_COMMON_OPTIONS, {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    const char *out = NULL, *checkpoint = NULL;
    double width = 0, height = 0;
    long grains = 0;
    const char *seed = NULL;
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 1) continue;
        switch (opt) {
        case 'o': out = optarg; break;
        case 'w': if (!cli_parse_double("--width", optarg, &width)) return 2; break;
        case 'h': if (!cli_parse_double("--height", optarg, &height)) return 2; break;
        case 'n': if (!cli_parse_int("--grains", optarg, &grains)) return 2; break;
        case 's': seed = optarg; break;
        case 'c': checkpoint = optarg; break;
        default: return cli_usage_error("prepare", argv, HELP);
        }
    }
    if (optind < argc) {
        cli_error("prepare", "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    idm_params p;
    int rc = cli_load_params(&c, &p);
    if (rc)
        return rc;
    if (width == 0) width = p.bed.width;
    if (height == 0) height = p.bed.height;
    if (grains == 0) grains = p.bed.grains;
    if (!out) {
        cli_error("prepare", "--out is required");
        return 2;
    }
    /* the bed and the checkpoint are two files, and neither is the configuration */
    const idm__input_ref out_inputs[] = {{"--checkpoint", checkpoint}, {"--config", c.config}, {NULL, NULL}};
    const idm__input_ref ckpt_inputs[] = {{"--config", c.config}, {NULL, NULL}};
    if (!cli_output_ok("prepare", "--out", out, false, out_inputs) ||
        (checkpoint && !cli_output_ok("prepare", "--checkpoint", checkpoint, false, ckpt_inputs)))
        return 2;
    if (!(width > 0)) {
        cli_error("prepare", "--width must be positive");
        return 2;
    }
    if ((height > 0) == (grains > 0)) {
        cli_error("prepare", "give exactly one of --height (> 0) and --grains (> 0)");
        return 2;
    }
    if (height < 0 || grains < 0 || grains > 100000000L) {
        cli_error("prepare", "--height and --grains must be positive (grains <= 1e8)");
        return 2;
    }
    /* a 64-bit integer, through the key table (never a double: docs/bed-format.md) */
    if (seed && idm_params_set_value(&p, "bed", "seed", seed, "--seed") != IDM_OK)
        return cli_error("prepare", "%s", idm_last_error());
    if (height > 0) {
        grains = idm_prepare_grains_for_height(&p, width, height, 0.83);
        if (grains < 1 || grains > 100000000L) {
            cli_error("prepare", "--width %g x --height %g m holds %s%ld grains at phi = 0.83: it must be 1 to 1e8",
                      width, height, grains == INT_MAX ? "over " : "", (long)grains);
            return 2;
        }
    }
    /* the bed records its geometry as given (a sweep's check reads it: docs/sweeps.md) */
    p.bed.width = width;
    p.bed.height = height;
    p.bed.grains = (int)grains;
    idm_progress prog;
    idm_progress_init(&prog, c.quiet); /* progress goes to stderr, so --json output stays clean */
    if (checkpoint)
        cli_signals_catch();
    idm_bed bed;
    idm_status st = idm_bed_prepare_resumable(&p, width, (int)grains, checkpoint, &bed, on_progress, &prog);
    idm_progress_done(&prog);
    if (checkpoint)
        cli_signals_release();
    if (st != IDM_OK)
        return cli_report("prepare", st);
    st = idm_bed_save(&bed, out);
    if (st != IDM_OK) {
        idm_bed_free(&bed);
        return cli_report("prepare", st);
    }
    if (checkpoint)
        remove(checkpoint); /* only once the bed is safely on disk */
    const idm_bed_properties *b = &bed.props;
    if (c.json) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "file", out);
        cJSON_AddNumberToObject(o, "grains", bed.n);
        cJSON_AddNumberToObject(o, "width", bed.width);
        cJSON_AddNumberToObject(o, "packing_fraction", b->packing_fraction);
        cJSON_AddNumberToObject(o, "surface_y", b->surface_y);
        cJSON_AddNumberToObject(o, "surface_roughness", b->surface_roughness);
        cJSON_AddNumberToObject(o, "coordination", b->coordination);
        cJSON_AddNumberToObject(o, "kinetic_energy", b->kinetic_energy);
        cJSON_AddNumberToObject(o, "max_speed", b->max_speed);
        cJSON_AddNumberToObject(o, "max_overlap", b->max_overlap);
        cJSON_AddNumberToObject(o, "steps", (double)bed.prov.steps);
        cJSON_AddNumberToObject(o, "sim_time", bed.prov.sim_time);
        cJSON_AddNumberToObject(o, "wall_seconds", bed.prov.wall_seconds);
        cJSON_AddNumberToObject(o, "seed", (double)bed.prov.seed);
        cJSON_AddStringToObject(o, "protocol", bed.prov.protocol);
        cli_print_json(o);
    } else {
        printf("bed written to %s\n  grains %d, box width %.4g m\n  packing fraction %.4f, surface y %.5g m "
               "(roughness %.3g m), coordination %.3f\n  kinetic energy %.3g J, max speed %.3g m/s, max overlap %.3g m\n"
               "  %llu steps, %.3g s simulated, %.1f s wall\n",
               out, bed.n, bed.width, b->packing_fraction, b->surface_y, b->surface_roughness, b->coordination,
               b->kinetic_energy, b->max_speed, b->max_overlap, (unsigned long long)bed.prov.steps, bed.prov.sim_time,
               bed.prov.wall_seconds);
    }
    idm_bed_free(&bed);
    return 0;
}
