/* `impactdem render`: a picture of a bed file. */
#include <cJSON.h>
#include <getopt.h>
#include <stdlib.h>

#include "cli.h"
#include "cli_output.h"
#include "impactdem/bed.h"
#include "impactdem/render.h"

static const char *HELP =
    "usage: impactdem render BED.h5 --png FILE [--color speed|pressure|id|spin] [--width-px N]\n"
    "Draw the grains of a bed file (y up, walls and floor drawn, a legend strip below).\n"
    "  --png FILE           the picture to write (required)\n"
    "  --color MODE         speed (default), pressure (contact pressure proxy, N/m), id or spin\n"
    "                       (rad/s: a frictional bed's grains)\n"
    "  --width-px N         picture width in pixels, 16 to 16384 (default 1200)\n"
    "  --view-height H      height shown above the floor, m (default: fit the grains)\n"
    "  --label TEXT         legend text (default: the file name and grain count)\n"
    "  --json               machine-readable output on stdout\n"
    "  --quiet              no output on success\n"
    "  --help               this text\n";

int cmd_render(int argc, char **argv)
{
    static const struct option opts[] = {{"png", required_argument, 0, 'p'},
                                         {"color", required_argument, 0, 'c'},
                                         {"width-px", required_argument, 0, 'w'},
                                         {"view-height", required_argument, 0, 'h'},
                                         {"label", required_argument, 0, 'l'},
                                         CLI_COMMON_OPTIONS,
                                         {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    const char *png = NULL, *label = NULL;
    idm_color_mode mode = IDM_COLOR_SPEED;
    long width_px = 1200;
    double view_height = 0.0;
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 1) continue;
        switch (opt) {
        case 'p': png = optarg; break;
        case 'l': label = optarg; break;
        case 'c':
            if (!idm_color_mode_parse(optarg, &mode)) {
                cli_error("render", "--color '%s': must be speed, pressure, id or spin", optarg);
                return 2;
            }
            break;
        case 'w':
            if (!cli_parse_int("--width-px", optarg, &width_px))
                return 2;
            if (width_px < 16 || width_px > 16384) {
                cli_error("render", "--width-px %ld: must be between 16 and 16384", width_px);
                return 2;
            }
            break;
        case 'h':
            if (!cli_parse_double("--view-height", optarg, &view_height))
                return 2;
            if (!(view_height > 0)) {
                cli_error("render", "--view-height %s: must be > 0 (m)", optarg);
                return 2;
            }
            break;
        default: return cli_usage_error("render", argv, HELP);
        }
    }
    const char *path;
    int rc = cli_bed_arguments("render", &c, argc, argv, optind, &path, HELP);
    if (rc)
        return rc;
    if (!png) {
        cli_error("render", "--png FILE is required");
        fputs(HELP, stderr);
        return 2;
    }
    const idm__input_ref inputs[] = {{"the bed file", path}, {NULL, NULL}};
    if (!cli_output_ok("render", "--png", png, false, inputs))
        return 2;
    idm_bed bed;
    if ((rc = cli_load_bed("render", path, &bed)) != 0)
        return rc;
    char deflabel[512];
    if (!label) {
        snprintf(deflabel, sizeof deflabel, "%s: %d grains", path, bed.n);
        label = deflabel;
    }
    idm_status st = idm_render_bed(&bed, mode, (int)width_px, view_height, label, png);
    int n = bed.n;
    idm_bed_free(&bed);
    idm_render_release_caches(); /* the last picture of this process */
    if (st != IDM_OK)
        return cli_report("render", st);
    if (c.json) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "file", path);
        cJSON_AddStringToObject(o, "png", png);
        cJSON_AddStringToObject(o, "color", idm_color_mode_name(mode));
        cJSON_AddNumberToObject(o, "width_px", (double)width_px);
        cJSON_AddNumberToObject(o, "grains", n);
        cli_print_json(o);
    } else if (!c.quiet) {
        printf("wrote %s: %d grains coloured by %s\n", png, n, idm_color_mode_name(mode));
    }
    return 0;
}
