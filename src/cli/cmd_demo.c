/* `impactdem demo`: the README's main job: a small bed (prepared once,
 * reused), one impact, its series, summary, z(t) plot, a snapshot and a
 * movie. */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "cli_output.h"
#include "cli_plot.h"
#include "core/fail.h"
#include "impactdem/impact.h"
#include "impactdem/movie.h"
#include "impactdem/prepare.h"
#include "impactdem/render.h"

static const char *HELP =
    "usage: impactdem demo [--out DIR] [options]\n"
    "Prepares (or reuses DIR/bed.h5) a bed of 2000 grains 60 mm wide, throws a 10 mm disk of the\n"
    "grains' density at 1 m/s onto it, and writes DIR/impact/{series.csv,series.h5,summary.json},\n"
    "DIR/zt.png (z(t), drawn with gnuplot), DIR/snapshot.png (the bed during penetration) and\n"
    "DIR/impact/movie.mp4 (a frame every simulated ms, 25 frames per second).\n"
    "  --out DIR    output folder (default impactdem-demo)\n" CLI_COMMON_HELP;

/* Frame k of the run's frames as a PNG, coloured as the movie is. */
static idm_status snapshot_png(const char *frames, int64_t k, const char *png)
{
    idm_frames_reader *fr;
    idm_status st = idm_frames_open(frames, &fr);
    if (st != IDM_OK)
        return st;
    idm_frame f;
    idm_frame_stamp stamp;
    int got = 1;
    for (int64_t i = 0; got == 1 && i <= k; i++)
        got = idm_frames_next(fr, &f, &stamp);
    if (got == 1) {
        const idm_movie_options view = {0};
        idm_movie_color_range(&view, idm_frames_reader_info(fr), &f.color_lo, &f.color_hi);
        st = idm_render_png(&f, IDM_COLOR_SPEED, 960, png);
    } else {
        st = got == 0 ? idm_fail(IDM_ERR_FORMAT, "'%s' has no frame %lld", frames, (long long)k) : IDM_ERR_FORMAT;
    }
    idm_frames_close_reader(fr);
    return st;
}

int cmd_demo(int argc, char **argv)
{
    static const struct option opts[] = {{"out", required_argument, 0, 'o'}, CLI_COMMON_OPTIONS, {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    const char *dir = "impactdem-demo";
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 1) continue;
        if (opt == 'o') dir = optarg;
        else return cli_usage_error("demo", argv, HELP);
    }
    if (!cli_output_ok("demo", "--out", dir, true, NULL))
        return 2;
    idm_params p;
    int rc = cli_load_params(&c, &p);
    if (rc)
        return rc;
    if (mkdir(dir, 0777) != 0 && access(dir, W_OK) != 0) {
        cli_error("demo", "cannot create or write the folder '%s'", dir);
        return 1;
    }
    char bed_path[4096], run_dir[4096];
    snprintf(bed_path, sizeof bed_path, "%s/bed.h5", dir);
    snprintf(run_dir, sizeof run_dir, "%s/impact", dir);
    idm_bed bed;
    idm_status st = idm_bed_load(&bed, bed_path);
    if (st != IDM_OK) {
        if (!c.quiet)
            printf("demo: preparing a 2000-grain bed (60 mm wide) by sedimentation ...\n");
        st = idm_bed_prepare(&p, 0.06, 2000, &bed, NULL, NULL);
        if (st == IDM_OK)
            st = idm_bed_save(&bed, bed_path);
        if (st != IDM_OK)
            return cli_report("demo", st);
        if (!c.quiet)
            printf("demo: bed ready: %d grains, packing fraction %.3f, surface at %.2f mm, %.1f s wall\n", bed.n,
                   bed.props.packing_fraction, 1e3 * bed.props.surface_y, bed.prov.wall_seconds);
    } else if (!c.quiet) {
        printf("demo: reusing the bed in %s (%d grains)\n", bed_path, bed.n);
    }
    p.impact.diameter = 0.01;
    p.impact.density_ratio = 1.0;
    p.impact.impact_speed = 1.0;
    p.impact.snapshot_interval = 0.001;
    /* the demo's own folder: running the demo again replaces its run */
    idm_impact_options o = {.out_dir = run_dir, .bed_path = bed_path, .quiet = c.quiet, .movie = true, .overwrite = true};
    idm_movie_codec_messages(false);
    idm_impact_result r;
    if (!c.quiet)
        printf("demo: throwing a 10 mm disk at 1 m/s ...\n");
    o.stop_requested = cli_stop_requested;
    cli_signals_catch();
    st = idm_impact_run(&p, &bed, &o, &r);
    cli_signals_release();
    idm_bed_free(&bed);
    if (st != IDM_OK)
        return cli_report("demo", st);
    char series[4300], frames[4400], snap[4200];
    snprintf(series, sizeof series, "%s/series.csv", run_dir);
    char gp_why[600];
    const bool gp = cli_plot_zt(dir, "impact/series.csv", "impactdem demo: d = 10 mm, rho = rho_g, v_i = 1 m/s", r.delta,
                                r.t_s, gp_why, sizeof gp_why);
    /* the frame half-way to the stop: the sphere still penetrating */
    int64_t k = (int64_t)lround(0.5 * r.t_s / p.impact.snapshot_interval);
    snprintf(frames, sizeof frames, "%s/frames/%s", run_dir, IDM_FRAMES_FILE);
    snprintf(snap, sizeof snap, "%s/snapshot.png", dir);
    idm_status snap_st = snapshot_png(frames, k, snap);
    idm_render_release_caches();
    printf("impactdem demo: d = 10 mm, rho/rho_g = 1, v_i = %.4g m/s on %d grains\n", r.v_i, r.grains);
    printf("  delta = %.3f mm (%.3f d), t_s = %.2f ms (%.2f tau_z), rise = %.3f mm\n", 1e3 * r.delta, r.delta / 0.01,
           1e3 * r.t_s, r.t_s / sqrt(0.01 / p.integration.gravity), 1e3 * r.rise);
    printf("  %llu steps in %.1f s: %.2f ns per particle-step\n", (unsigned long long)r.steps, r.wall_seconds,
           r.ns_per_particle_step);
    printf("  series:   %s (and series.h5)\n  summary:  %s/summary.json\n", series, run_dir);
    if (gp)
        printf("  z(t):     %s/zt.png\n", dir);
    else
        printf("  z(t):     none: %s\n", gp_why);
    printf("  snapshot: %s", snap);
    if (snap_st != IDM_OK)
        printf("  (not written: %s)", idm_last_error());
    printf("\n  movie:    %s/%s: %lld frames, %d x %d px, %.2f MB, %.1f s to draw and encode\n", run_dir,
           IDM_MOVIE_FILE, (long long)r.movie.frames, r.movie.width, r.movie.height, r.movie.bytes / 1e6,
           r.movie.seconds);
    return 0;
}
