/* impactdem: one impact run: the projectile thrown onto a prepared bed.
 *
 * Conventions (the paper's): z is the depth of the sphere's bottom below the
 * initial free surface (the bed's measured surface_y), positive downward;
 * v = -dy/dt is the downward speed; t = 0 at the first contact with a grain.
 * The projectile starts `impact.gap` d_g above the first grain it would hit
 * falling vertically at x0, with the speed that gravity turns into v_i at
 * contact; the realised v_i is measured at the first contact step.
 *
 * Stop rule: the run ends when the maximum depth has not changed for
 * impact.stop_hold seconds and the speed is below impact.stop_speed, or at
 * impact.max_time after first contact (then stop_reason says so).
 *
 * Output folder: series.csv (written while the run goes), series.h5,
 * summary.json (only on success) or failed.json (with the reason),
 * checkpoint.h5 (atomic, every impact.checkpoint_minutes of wall time),
 * frames/ (every impact.snapshot_interval: frames.idmf, the grains' states
 * (movie.h), and optionally PNG pictures and a LAMMPS dump), movie.mp4.
 * summary.json and failed.json are sealed (a checksum member).
 *
 * Everything is checked before anything in out_dir is touched: the run's
 * parameters against its bed (idm_bed_check_params), the folder (a folder
 * that holds a run, finished, failed, interrupted or only started, is used
 * only with `resume` for an interrupted one, or `overwrite`), and on a
 * resume the checkpoint (every parameter that changes the result and the
 * bed's content must be the ones it was written with; each difference is
 * named) and series.csv (its rows up to the checkpoint). A refusal is
 * IDM_ERR_ARGUMENT (the folder) or IDM_ERR_CONFIG (the parameters) and
 * leaves out_dir as it was. The checkpoint is removed only once the
 * summary is durably written.
 */
#ifndef IMPACTDEM_IMPACT_H
#define IMPACTDEM_IMPACT_H

#include <stdbool.h>
#include <stdint.h>

#include "impactdem/bed.h"
#include "impactdem/movie.h"
#include "impactdem/params.h"
#include "impactdem/status.h"

#define IDM_RUN_COMMITS_SIZE 512

typedef struct idm_impact_options {
    const char *out_dir;
    const char *bed_path;      /* recorded in the summary                    */
    bool quiet;
    bool resume;               /* continue from out_dir/checkpoint.h5        */
    bool overwrite;            /* replace the run out_dir holds (not with resume) */
    bool bed_may_differ;       /* explicit: parameters may contradict the bed's
                                * (idm_bed_check_params); the summary lists each */
    bool png;                  /* PNG snapshots (when snapshot_interval > 0) */
    bool dump;                 /* LAMMPS dump snapshots                      */
    bool movie;                /* out_dir/movie.mp4, encoded as the run goes */
    const idm_movie_options *view; /* colour, range, width of PNG frames and
                                  the movie; NULL: the defaults (movie.h)  */
    uint64_t stop_at_step;     /* tests: checkpoint and stop (as if killed) at this step, 0 = never */
    /* called at every series row with the time since the first contact (s),
     * between blocks of steps; NULL: none. A sweep's progress line. */
    void (*on_row)(void *ctx, double t);
    void *on_row_ctx;
} idm_impact_options;

typedef struct idm_impact_result {
    double delta;              /* max depth (m)                              */
    double t_s;                /* time of the maximum (s)                    */
    double v_i;                /* realised impact speed (m/s)                */
    double h, H;               /* v_i^2/2g and h + delta (m)                 */
    double rise;               /* delta - final depth (m)                    */
    double z_final, t_end;
    /* the first stop: the first row after contact with v <= 0, the time
     * interpolated linearly to v = 0 from the row before (NaN if v never
     * falls to 0), and the depth there; without friction a heavy projectile
     * can creep on after it, so that t_s, the time of the maximum depth, lies
     * later (docs/analysis.md) */
    double t_first_stop, z_first_stop;
    double z_contact;          /* depth at first contact, t = 0 (m): the sphere's bottom against the mean surface */
    double projectile_mass;    /* kg                                         */
    double x0;                 /* m                                          */
    double wall_seconds, ns_per_particle_step;
    uint64_t steps;            /* steps of this run (from the start)         */
    uint64_t rebuilds;
    int64_t rebuilds_in_place; /* of rebuilds; -1: unknown (resumed from a checkpoint that lacked the count) */
    int grains;
    int rows;
    int threads;               /* OpenMP threads the run (its last segment) ran on */
    /* the binaries (source commits) that made the run, oldest first, each
     * with the step it took over at: "COMMIT@STEP,..."; "unknown@0" first
     * when resumed from a checkpoint that did not keep them */
    char program_commits[IDM_RUN_COMMITS_SIZE];
    bool touched_floor;        /* the projectile reached the bottom wall     */
    char stop_reason[160];
    int64_t frames;            /* snapshots stored in frames/frames.idmf     */
    idm_movie_stats movie;     /* of movie.mp4 (frames 0: none)              */
} idm_impact_result;

/* Run (or resume) an impact. On failure, out_dir/failed.json gives the
 * reason and series.csv keeps every row written so far. */
idm_status idm_impact_run(const idm_params *p, const idm_bed *bed, const idm_impact_options *o,
                          idm_impact_result *r);

/* The first-contact height: the projectile centre y at which a sphere of
 * radius R falling vertically at x0 first touches a grain of the bed. */
double idm_impact_touch_height(const idm_bed *bed, double x0, double R);

/* Locate the maximum of a depth series (t_i, z_i): delta, t_s and the index. */
int idm_series_maximum(const double *t, const double *z, int n, double *delta, double *t_s);

/* The first stop of a depth series (t_i, z_i, v_i), v the downward speed:
 * the first row i >= 1 with v_i <= 0; t_stop interpolated linearly in v
 * between rows i - 1 and i, z_stop likewise. Returns i, or -1 (t_stop,
 * z_stop NaN) if v never falls to 0. */
int idm_series_first_stop(const double *t, const double *z, const double *v, int n, double *t_stop,
                          double *z_stop);

#endif
