/* `impactdem movie`: the MP4 of a finished (or running, or killed) run,
 * drawn from its frames/frames.idmf; and the picture options that `impact`
 * and `demo` share with it. */
#include <cJSON.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "cli_output.h"
#include "impactdem/movie.h"

static const char *HELP =
    "usage: impactdem movie RUN_DIR [--out FILE.mp4] [--color speed|pressure|id] [--color-range LO:HI|scan]\n"
    "                       [--width-px N] [--fps N] [--crf Q]\n"
    "Encodes the frames a run stored (RUN_DIR/frames/frames.idmf: `impactdem impact --snapshot-every S`)\n"
    "into an H.264 MP4, with the time, depth and speed of the projectile on each frame and one colour\n"
    "range for the whole movie.\n"
    "  --out FILE           the movie (default RUN_DIR/movie.mp4; movie_pressure.mp4, movie_id.mp4,\n"
    "                       movie_spin.mp4)\n" CLI_VIEW_HELP
    "                       --color-range scan: from 0 (spin: from minus it) to the largest value over the\n"
    "                       frames (a first pass)\n"
    "  --crf Q              x264 quality, 1 (best, largest) to 51 (default 23)\n"
    "  --json               machine-readable output on stdout\n"
    "  --quiet              no output on success\n"
    "  --help               this text\n";

int cli_view_option(const char *command, idm_movie_options *v, bool *scan, int opt, const char *arg)
{
    switch (opt) {
    case OPT_COLOR:
        if (!idm_color_mode_parse(arg, &v->color)) {
            cli_error(command, "--color '%s': must be speed, pressure, id or spin", arg);
            return -1;
        }
        return 1;
    case OPT_COLOR_RANGE: {
        if (strcmp(arg, "scan") == 0) {
            if (!scan) {
                cli_error(command, "--color-range scan needs the finished run: give LO:HI, or make the movie "
                                   "afterwards with `impactdem movie`");
                return -1;
            }
            *scan = true;
            return 1;
        }
        const char *colon = strchr(arg, ':');
        char lo_text[64];
        double lo, hi;
        if (!colon || (size_t)(colon - arg) >= sizeof lo_text) {
            cli_error(command, "--color-range '%s': must be LO:HI (e.g. 0:1.5)%s", arg, scan ? " or scan" : "");
            return -1;
        }
        snprintf(lo_text, sizeof lo_text, "%.*s", (int)(colon - arg), arg);
        if (!cli_parse_double("--color-range LO", lo_text, &lo) || !cli_parse_double("--color-range HI", colon + 1, &hi))
            return -1;
        if (!(hi > lo)) {
            cli_error(command, "--color-range '%s': HI must be larger than LO", arg);
            return -1;
        }
        v->color_lo = lo;
        v->color_hi = hi;
        return 1;
    }
    case OPT_WIDTH_PX: {
        long w;
        if (!cli_parse_int("--width-px", arg, &w))
            return -1;
        if (w < 16 || w > 4096 || w % 2 != 0) {
            cli_error(command, "--width-px %ld: must be even, 16 to 4096 (H.264 in yuv420p)", w);
            return -1;
        }
        v->width_px = (int)w;
        return 1;
    }
    case OPT_FPS: {
        double fps;
        if (!cli_parse_double("--fps", arg, &fps))
            return -1;
        if (!(fps >= 1 && fps <= 240)) {
            cli_error(command, "--fps %s: must be 1 to 240", arg);
            return -1;
        }
        v->fps = fps;
        return 1;
    }
    default: return 0;
    }
}

int cmd_movie(int argc, char **argv)
{
    enum { OPT_OUT = 1200, OPT_CRF };
    static const struct option opts[] = {{"out", required_argument, 0, OPT_OUT}, {"crf", required_argument, 0, OPT_CRF},
                                         CLI_VIEW_OPTIONS, CLI_COMMON_OPTIONS, {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    idm_movie_options v = {0};
    bool scan = false;
    const char *out = NULL;
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 1) continue;
        if ((h = cli_view_option("movie", &v, &scan, opt, optarg)) < 0) return 2;
        if (h == 1) continue;
        if (opt == OPT_OUT) {
            out = optarg;
        } else if (opt == OPT_CRF) {
            long q;
            if (!cli_parse_int("--crf", optarg, &q))
                return 2;
            if (q < 1 || q > 51) {
                cli_error("movie", "--crf %ld: must be 1 to 51", q);
                return 2;
            }
            v.crf = (int)q;
        } else {
            return cli_usage_error("movie", argv, HELP);
        }
    }
    if (optind != argc - 1) {
        cli_error("movie", "give one run folder (RUN_DIR)");
        fputs(HELP, stderr);
        return 2;
    }
    if (c.config || c.nsets) {
        cli_error("movie", "--config and --set do not apply: the run's frames hold what the movie shows");
        return 2;
    }
    const char *run = argv[optind];
    char frames[4200], def_out[4200];
    snprintf(frames, sizeof frames, "%s/frames/%s", run, IDM_FRAMES_FILE);
    struct stat sb;
    if (lstat(frames, &sb) != 0) {
        cli_error("movie", "'%s' has no frames/%s (%s): make the run with `impactdem impact ... --snapshot-every S`",
                  run, IDM_FRAMES_FILE, strerror(errno));
        return 2;
    }
    const int fd = idm__input_open(frames, "frames file"); /* the input rule, before any work */
    if (fd < 0)
        return cli_report_input("movie", IDM_ERR_IO);
    close(fd);
    if (!out) {
        if (v.color == IDM_COLOR_SPEED)
            snprintf(def_out, sizeof def_out, "%s/%s", run, IDM_MOVIE_FILE);
        else
            snprintf(def_out, sizeof def_out, "%s/movie_%s.mp4", run, idm_color_mode_name(v.color));
        out = def_out;
    }
    const idm__input_ref inputs[] = {{"the frames file", frames}, {NULL, NULL}};
    if (!cli_output_ok("movie", "--out", out, false, inputs))
        return 2;
    idm_movie_codec_messages(false);
    idm_movie_stats ms;
    idm_status st = idm_movie_from_frames(frames, out, &v, scan, &ms);
    idm_render_release_caches();
    if (st != IDM_OK)
        return cli_report("movie", st);
    const char *unit = v.color == IDM_COLOR_SPEED      ? "m/s"
                       : v.color == IDM_COLOR_PRESSURE ? "N/m"
                       : v.color == IDM_COLOR_SPIN     ? "rad/s"
                                                       : "";
    if (c.json) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "movie", out);
        cJSON_AddStringToObject(o, "frames_file", frames);
        cJSON_AddNumberToObject(o, "frames", (double)ms.frames);
        cJSON_AddNumberToObject(o, "width", ms.width);
        cJSON_AddNumberToObject(o, "height", ms.height);
        cJSON_AddNumberToObject(o, "fps", ms.fps);
        cJSON_AddNumberToObject(o, "bytes", (double)ms.bytes);
        cJSON_AddNumberToObject(o, "seconds", ms.seconds);
        cJSON_AddStringToObject(o, "color", idm_color_mode_name(v.color));
        if (v.color != IDM_COLOR_ID) {
            cJSON_AddNumberToObject(o, "color_lo", ms.color_lo);
            cJSON_AddNumberToObject(o, "color_hi", ms.color_hi);
        }
        cli_print_json(o);
    } else if (!c.quiet) {
        printf("wrote %s: %lld frames at %g fps (%.1f s), %d x %d px, %.2f MB, %.1f s to draw and encode\n", out,
               (long long)ms.frames, ms.fps, ms.frames / ms.fps, ms.width, ms.height, ms.bytes / 1e6, ms.seconds);
        if (v.color != IDM_COLOR_ID)
            printf("  colour: %s from %.4g to %.4g %s in every frame\n", idm_color_mode_name(v.color), ms.color_lo,
                   ms.color_hi, unit);
    }
    return 0;
}
