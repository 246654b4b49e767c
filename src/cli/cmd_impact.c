/* `impactdem impact`: one impact run on a prepared bed. */
#include <cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_bed_auto.h"
#include "cli_experiment.h"
#include "cli_output.h"
#include "cli_plot.h"
#include "impactdem/impact.h"
#include "impactdem/render.h"
#include "impactdem/sweep.h"
#include "run/run_folder.h"

static const char *HELP =
    "usage: impactdem impact --bed (BED.h5 | auto) --d D (--rho-ratio R | --density RHO)\n"
    "                        (--vi V | --drop-height H) --out DIR [options]\n"
    "Throws a projectile of diameter D (m) and density R * rho_g onto the bed so that it\n"
    "touches the first grain at V (m/s); records z(t), v(t), a(t) and the force until it stops,\n"
    "draws DIR/zt.png and prints delta and t_s beside eq. (2.1), the kappa law and eq. (4.2).\n"
    "The run uses the bed's own material, contact law, masses, gravity and [bed] values;\n"
    "--config and --set may not contradict them.\n"
    "  --bed FILE            prepared bed (impactdem prepare), or\n"
    "  --bed auto            a bed sized for this run by the sweep's rules (`impactdem plan` shows it),\n"
    "                        prepared once into the bed cache and reused by later runs that need it\n"
    "  --bed-cache DIR       the bed cache (default $IMPACTDEM_BED_CACHE, else\n"
    "                        $XDG_CACHE_HOME/impactdem/beds, else ~/.cache/impactdem/beds)\n"
    "  --d, --rho-ratio/--density, --vi/--drop-height: required (or impact.diameter,\n"
    "                        impact.density_ratio, impact.impact_speed in --config/--set):\n"
    CLI_EXPERIMENT_HELP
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

/* The run's parameters: the bed's own (when it is known), then --config and
 * --set, then the command line's experiment, x0 and snapshot interval, each
 * through the key table; the three quantities of an experiment required. */
static int run_params(const cli_common *c, const cli_experiment *e, const idm_bed *bed, double x0, double snap,
                      bool movie, idm_params *p)
{
    idm_params base;
    idm_params_default(&base);
    if (bed)
        idm_bed_inherit_params(bed, &base);
    /* NAN marks the three values the run needs to be given */
    base.impact.diameter = base.impact.density_ratio = base.impact.impact_speed = NAN;
    int rc = cli_load_params_from(c, &base, p);
    if (rc)
        return rc;
    if ((rc = cli_experiment_apply(e, "impact", true, p)) != 0)
        return rc;
    if (movie && isnan(snap) && !(p->impact.snapshot_interval > 0))
        snap = 1e-3;
    if ((!isnan(x0) && !cli_set_number("impact", p, "impact", "x0", x0)) ||
        (!isnan(snap) && !cli_set_number("impact", p, "impact", "snapshot_interval", snap)))
        return 2;
    const char *missing[3];
    int n_missing = 0;
    if (isnan(p->impact.diameter)) missing[n_missing++] = "--d (impact.diameter)";
    if (isnan(p->impact.density_ratio)) missing[n_missing++] = "--rho-ratio or --density (impact.density_ratio)";
    if (isnan(p->impact.impact_speed)) missing[n_missing++] = "--vi or --drop-height (impact.impact_speed)";
    if (n_missing)
        return cli_error("impact", "%s%s%s%s%s %s required (on the command line, or in --config or --set)",
                         missing[0], n_missing > 1 ? (n_missing > 2 ? ", " : " and ") : "",
                         n_missing > 1 ? missing[1] : "", n_missing > 2 ? " and " : "",
                         n_missing > 2 ? missing[2] : "", n_missing > 1 ? "are" : "is");
    return 0;
}

int cmd_impact(int argc, char **argv)
{
    static const struct option opts[] = {
        {"bed", required_argument, 0, 'b'},       {"bed-cache", required_argument, 0, 'C'},
        CLI_EXPERIMENT_OPTIONS,
        {"x0", required_argument, 0, 'x'},        {"out", required_argument, 0, 'o'},
        {"snapshot-every", required_argument, 0, 's'}, {"dump", no_argument, 0, 'u'},
        {"no-png", no_argument, 0, 'n'},          {"resume", no_argument, 0, 'R'},
        {"png", no_argument, 0, 'P'},             {"movie", no_argument, 0, 'M'},
        {"overwrite", no_argument, 0, 'O'},       {"bed-differs", no_argument, 0, 'D'},
        CLI_VIEW_OPTIONS,                         CLI_COMMON_OPTIONS,
        {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    const char *bed_path = NULL, *out = NULL, *bed_cache = NULL;
    double x0 = NAN, snap = NAN;
    cli_experiment e;
    cli_experiment_init(&e);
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
        if ((h = cli_experiment_option(&e, "impact", opt, optarg)) < 0) return 2;
        if (h == 1) continue;
        switch (opt) {
        case 'b': bed_path = optarg; break;
        case 'o': out = optarg; break;
        case 'C': bed_cache = optarg; break;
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
    /* A folder that holds a run is judged by idm_impact_run (its arguments
     * first, then the folder): it is not probed for writability, since the
     * probe's file would change it, even when the run is refused. */
    char why[600];
    const idm__folder_state fs = idm__run_folder_state(out, why, sizeof why);
    if (fs == IDM__RUN_NONE && !cli_output_ok("impact", "--out", out, true, NULL))
        return 2;
    const bool bed_auto = strcmp(bed_path, "auto") == 0;
    idm_params p;
    idm_run_estimate est;
    char auto_path[4600];
    int rc;
    if (bed_auto) {
        /* everything is checked before a bed of minutes is prepared */
        char cache[4096];
        if (!cli_bed_cache_folder(bed_cache, cache, sizeof cache))
            return cli_error("impact", "--bed auto: no bed cache folder (give --bed-cache DIR or set HOME)");
        if (fs != IDM__RUN_NONE && !overwrite && !(resume && fs == IDM__RUN_INTERRUPTED))
            return cli_error("impact", "--out %s: it is kept; give %s--overwrite to replace it, or another --out",
                             why, fs == IDM__RUN_INTERRUPTED ? "--resume to continue it, " : "");
        if ((rc = run_params(&c, &e, NULL, x0, snap, movie, &p)) != 0)
            return rc;
        if ((rc = cli_bed_auto("impact", &p, cache, p.integration.threads, c.quiet, &est, auto_path,
                               sizeof auto_path)) != 0)
            return rc;
        bed_path = auto_path;
    } else if (bed_cache) {
        return cli_error("impact", "--bed-cache goes with --bed auto");
    }
    idm_bed bed;
    rc = cli_load_bed("impact", bed_path, &bed); /* exit 2 also for a missing bed file */
    if (rc)
        return rc;
    if ((rc = run_params(&c, &e, &bed, x0, snap, movie, &p)) != 0) {
        idm_bed_free(&bed);
        return rc;
    }
    if (!bed_auto) {
        idm_sweep_rules rules;
        idm_sweep_rules_default(&rules);
        if (idm_sweep_estimate_run(&p, &rules, p.impact.diameter, p.impact.density_ratio, p.impact.impact_speed, 1,
                                   &est) != IDM_OK)
            est.delta_eq21 = est.delta_kappa = est.t_s_model = NAN;
    }
    idm_status st;
    if (p.impact.diameter >= bed.width) {
        cli_error("impact", "projectile diameter %g m is not smaller than the bed width %g m", p.impact.diameter,
                  bed.width);
        idm_bed_free(&bed);
        return 2;
    }
    if (view.color == IDM_COLOR_SPIN && (png || movie) && !idm_params_friction_on(&p)) {
        cli_error("impact", "--color spin: without friction (friction.mu = 0) the grains do not turn; give "
                            "--set friction.mu=M, or another --color");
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
    o.stop_requested = cli_stop_requested; /* SIGINT, SIGTERM: a checkpoint, then exit 1 (--resume goes on) */
    cli_signals_catch();
    st = idm_impact_run(&p, &bed, &o, &r);
    cli_signals_release();
    idm_bed_free(&bed);
    if ((png || movie) && p.impact.snapshot_interval > 0)
        idm_render_release_caches(); /* after the last picture: clean under valgrind */
    if (st != IDM_OK)
        return cli_report("impact", st);
    /* the picture is a view of the result, which is already on disk: a
     * missing gnuplot is a warning, never a failed run */
    char title[200], plot_why[600] = "";
    snprintf(title, sizeof title, "impactdem: d = %g mm, rho/rho_g = %.4g, v_i = %.4g m/s, %d grains",
             1e3 * p.impact.diameter, p.impact.density_ratio, r.v_i, r.grains);
    const bool plotted = cli_plot_zt(out, "series.csv", title, r.delta, r.t_s, plot_why, sizeof plot_why);
    if (!plotted)
        fprintf(stderr, "impactdem impact: warning: no zt.png: %s\n", plot_why);
    if (c.json) {
        cJSON *j = cJSON_CreateObject();
        cJSON_AddStringToObject(j, "out", out);
        cJSON_AddStringToObject(j, "bed", bed_path);
        if (plotted)
            cJSON_AddStringToObject(j, "zt_png", "zt.png");
        cJSON *m = cJSON_AddObjectToObject(j, "model");
        cJSON_AddNumberToObject(m, "delta_eq21", est.delta_eq21);
        cJSON_AddNumberToObject(m, "delta_kappa", est.delta_kappa);
        cJSON_AddNumberToObject(m, "t_s_eq42", est.t_s_model);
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
        printf("  expected: delta = %.4g m by eq. (2.1), %.4g m by the kappa law; t_s = %.4g s by eq. (4.2)\n"
               "            (the paper's coefficients; docs/analysis.md)\n",
               est.delta_eq21, est.delta_kappa, est.t_s_model);
        if (plotted)
            printf("  z(t): %s/zt.png (gnuplot script %s/zt.gp)\n", out, out);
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
