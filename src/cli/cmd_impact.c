/* `impactdem impact`: one impact run on a prepared bed. */
#include <cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>

#include "cli.h"
#include "cli_output.h"
#include "impactdem/impact.h"
#include "impactdem/render.h"

static const char *HELP =
    "usage: impactdem impact --bed BED.h5 --d D --rho-ratio R --vi V --out DIR [options]\n"
    "Throws a projectile of diameter D (m) and density R * rho_g onto the bed so that it\n"
    "touches the first grain at V (m/s); records z(t), v(t), a(t) and the force until it stops.\n"
    "The run uses the bed's own material, contact law, masses, gravity and [bed] values;\n"
    "--config and --set may not contradict them.\n"
    "  --bed FILE            prepared bed (impactdem prepare)\n"
    "  --d D                 projectile diameter, m (required, or impact.diameter in --config/--set)\n"
    "  --rho-ratio R         projectile / grain density (required, or impact.density_ratio)\n"
    "  --vi V                impact speed, m/s (required, or impact.impact_speed)\n"
    "  --x0 X                drop abscissa as a fraction of the box width (default 0.5)\n"
    "  --out DIR             output folder (series.csv/.h5, summary.json, frames/)\n"
    "  --snapshot-every S    snapshots every S simulated seconds: the grains' states in frames/frames.idmf\n"
    "                        (`impactdem movie DIR` makes the movie from them)\n"
    "  --movie               also DIR/movie.mp4, encoded as the run goes (snapshots every 1 ms unless given)\n"
    "  --png                 also a PNG picture per snapshot (frames/frame_NNNNN.png)\n"
    "  --dump                also LAMMPS dump frames (frames/dump.lammpstrj)\n" CLI_VIEW_HELP
    "  --resume              continue an interrupted run from DIR/checkpoint.h5 (same bed and\n"
    "                        arguments: a difference is refused, each named)\n"
    "  --overwrite           replace the run DIR holds (finished, failed or interrupted); without\n"
    "                        it such a folder is refused and left as it is\n"
    "  --bed-differs         let --config/--set change the bed's material, contact law, masses,\n"
    "                        gravity or [bed] values (a study on one packing); the summary lists\n"
    "                        each difference under bed.parameters_differ\n" CLI_COMMON_HELP;

int cmd_impact(int argc, char **argv)
{
    static const struct option opts[] = {
        {"bed", required_argument, 0, 'b'},       {"d", required_argument, 0, 'd'},
        {"rho-ratio", required_argument, 0, 'r'}, {"vi", required_argument, 0, 'v'},
        {"x0", required_argument, 0, 'x'},        {"out", required_argument, 0, 'o'},
        {"snapshot-every", required_argument, 0, 's'}, {"dump", no_argument, 0, 'u'},
        {"no-png", no_argument, 0, 'n'},          {"resume", no_argument, 0, 'R'},
        {"png", no_argument, 0, 'P'},             {"movie", no_argument, 0, 'M'},
        {"overwrite", no_argument, 0, 'O'},       {"bed-differs", no_argument, 0, 'D'},
        CLI_VIEW_OPTIONS,                         CLI_COMMON_OPTIONS,
        {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    const char *bed_path = NULL, *out = NULL;
    double d = NAN, rr = NAN, vi = NAN, x0 = NAN, snap = NAN;
    bool dump = false, png = false, resume = false, movie = false, overwrite = false, bed_may_differ = false;
    idm_movie_options view = {0};
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 1) continue;
        if ((h = cli_view_option("impact", &view, NULL, opt, optarg)) < 0) return 2;
        if (h == 1) continue;
        switch (opt) {
        case 'b': bed_path = optarg; break;
        case 'o': out = optarg; break;
        case 'd': if (!cli_parse_double("--d", optarg, &d)) return 2; break;
        case 'r': if (!cli_parse_double("--rho-ratio", optarg, &rr)) return 2; break;
        case 'v': if (!cli_parse_double("--vi", optarg, &vi)) return 2; break;
        case 'x': if (!cli_parse_double("--x0", optarg, &x0)) return 2; break;
        case 's': if (!cli_parse_double("--snapshot-every", optarg, &snap)) return 2; break;
        case 'u': dump = true; break;
        case 'n': png = false; break; /* the default now; kept for scripts */
        case 'P': png = true; break;
        case 'M': movie = true; break;
        case 'R': resume = true; break;
        case 'O': overwrite = true; break;
        case 'D': bed_may_differ = true; break;
        default: return cli_usage_error("impact", argv, HELP);
        }
    }
    if (optind < argc) {
        cli_error("impact", "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    if (!bed_path || !out) {
        cli_error("impact", "--bed and --out are required");
        return 2;
    }
    if (resume && overwrite) {
        cli_error("impact", "--resume and --overwrite exclude each other");
        return 2;
    }
    if (!cli_output_ok("impact", "--out", out, true, NULL))
        return 2;
    idm_bed bed;
    int rc = cli_load_bed("impact", bed_path, &bed); /* exit 2 also for a missing bed file */
    if (rc)
        return rc;
    /* the bed's own material, contact law, masses, gravity and [bed] values,
     * then --config and --set (checked against them by idm_impact_run);
     * NAN marks the three values the run needs to be given */
    idm_params base, p;
    idm_params_default(&base);
    idm_bed_inherit_params(&bed, &base);
    base.impact.diameter = base.impact.density_ratio = base.impact.impact_speed = NAN;
    rc = cli_load_params_from(&c, &base, &p);
    if (rc) {
        idm_bed_free(&bed);
        return rc;
    }
    if (movie && isnan(snap) && !(p.impact.snapshot_interval > 0))
        snap = 1e-3;
    /* command-line values go through the same validation as the INI keys */
    struct { double v; const char *key; } given[] = {{d, "diameter"}, {rr, "density_ratio"}, {vi, "impact_speed"},
                                                     {x0, "x0"}, {snap, "snapshot_interval"}};
    for (size_t k = 0; k < sizeof given / sizeof given[0]; k++)
        if (!isnan(given[k].v) && !cli_set_number("impact", &p, "impact", given[k].key, given[k].v)) {
            idm_bed_free(&bed);
            return 2;
        }
    const char *missing[3];
    int n_missing = 0;
    if (isnan(p.impact.diameter)) missing[n_missing++] = "--d (impact.diameter)";
    if (isnan(p.impact.density_ratio)) missing[n_missing++] = "--rho-ratio (impact.density_ratio)";
    if (isnan(p.impact.impact_speed)) missing[n_missing++] = "--vi (impact.impact_speed)";
    if (n_missing) {
        cli_error("impact", "%s%s%s%s%s %s required (on the command line, or in --config or --set)", missing[0],
                  n_missing > 1 ? (n_missing > 2 ? ", " : " and ") : "", n_missing > 1 ? missing[1] : "",
                  n_missing > 2 ? " and " : "", n_missing > 2 ? missing[2] : "", n_missing > 1 ? "are" : "is");
        idm_bed_free(&bed);
        return 2;
    }
    idm_status st;
    if (p.impact.diameter >= bed.width) {
        cli_error("impact", "projectile diameter %g m is not smaller than the bed width %g m", p.impact.diameter,
                  bed.width);
        idm_bed_free(&bed);
        return 2;
    }
    if (bed.width < 8 * p.impact.diameter)
        fprintf(stderr, "impactdem impact: warning: bed width %.6g m is under 8 d = %.6g m (%.4g d): side walls may matter\n",
                bed.width, 8 * p.impact.diameter, bed.width / p.impact.diameter);
    idm_impact_options o = {.out_dir = out, .bed_path = bed_path, .quiet = c.quiet, .resume = resume,
                            .overwrite = overwrite, .bed_may_differ = bed_may_differ, .png = png, .dump = dump,
                            .movie = movie, .view = &view};
    if (movie)
        idm_movie_codec_messages(false);
    idm_impact_result r;
    st = idm_impact_run(&p, &bed, &o, &r);
    idm_bed_free(&bed);
    if ((png || movie) && p.impact.snapshot_interval > 0)
        idm_render_release_caches(); /* after the last picture: clean under valgrind */
    if (st != IDM_OK)
        return cli_report("impact", st);
    if (c.json) {
        cJSON *j = cJSON_CreateObject();
        cJSON_AddStringToObject(j, "out", out);
        cJSON_AddNumberToObject(j, "delta", r.delta);
        cJSON_AddNumberToObject(j, "t_s", r.t_s);
        cJSON_AddNumberToObject(j, "v_i", r.v_i);
        cJSON_AddNumberToObject(j, "h", r.h);
        cJSON_AddNumberToObject(j, "H", r.H);
        cJSON_AddNumberToObject(j, "rise", r.rise);
        cJSON_AddNumberToObject(j, "grains", r.grains);
        cJSON_AddNumberToObject(j, "steps", (double)r.steps);
        cJSON_AddNumberToObject(j, "wall_seconds", r.wall_seconds);
        cJSON_AddNumberToObject(j, "ns_per_particle_step", r.ns_per_particle_step);
        cJSON_AddNumberToObject(j, "frames", (double)r.frames);
        if (r.movie.frames > 0) {
            cJSON *mv = cJSON_AddObjectToObject(j, "movie");
            cJSON_AddNumberToObject(mv, "frames", (double)r.movie.frames);
            cJSON_AddNumberToObject(mv, "width", r.movie.width);
            cJSON_AddNumberToObject(mv, "height", r.movie.height);
            cJSON_AddNumberToObject(mv, "bytes", (double)r.movie.bytes);
            cJSON_AddNumberToObject(mv, "seconds", r.movie.seconds);
        }
        cli_print_json(j);
    } else {
        printf("impact run in %s\n  delta = %.5g m (%.4g d), t_s = %.5g s, rise = %.3g m\n  v_i = %.5g m/s, "
               "H = %.5g m\n  %d grains, %llu steps, %.1f s wall, %.2f ns per particle-step\n  stop: %s\n",
               out, r.delta, r.delta / p.impact.diameter, r.t_s, r.rise, r.v_i, r.H, r.grains,
               (unsigned long long)r.steps, r.wall_seconds, r.ns_per_particle_step, r.stop_reason);
        if (r.frames > 0)
            printf("  frames: %lld in %s/frames/%s%s\n", (long long)r.frames, out, IDM_FRAMES_FILE,
                   r.movie.frames > 0 ? "" : " (`impactdem movie` makes the movie)");
        if (r.movie.frames > 0)
            printf("  movie: %s/%s: %lld frames, %d x %d px, %.2f MB, %.1f s to draw and encode\n", out,
                   IDM_MOVIE_FILE, (long long)r.movie.frames, r.movie.width, r.movie.height, r.movie.bytes / 1e6,
                   r.movie.seconds);
        if (r.touched_floor)
            printf("  warning: the projectile reached the floor: the bed is too shallow for this impact\n");
    }
    return 0;
}
