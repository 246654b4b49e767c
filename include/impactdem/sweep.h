/* impactdem: sweeps: a plan of many impact runs, the beds they share, and
 * their execution with restart, local worker processes or MPI ranks.
 *
 * A plan is an INI file (docs/sweeps.md):
 *
 *     [sweep]                      ; or [sweep.NAME]: several series, each a grid
 *     d = 0.02:0.04:0.01           ; m: list "a, b, c" or range start:stop:step
 *     rho_ratio = 1, 2
 *     vi = 0.5, 1, 2               ; m/s (or vi_over_V = 0.3, 1, 3: v_i / V)
 *     x0 = 0.5                     ; fraction of the bed width (default 0.5)
 *     seeds = 1                    ; bed seeds (default 1)
 *     bed = FILE.h5                ; or: the runs go on this bed (no seeds then)
 *     [bed]
 *     width_factor = 8             ; bed width = max(width_factor d, min_width)
 *     margin_factor = 1.5          ; bed height = max(delta_est + margin d, min_height_factor d)
 *     height_tiers = 1             ; up to this many bed heights per (width, seed)
 *     [contact] ... [integration] ... [impact] ... [mass] ... [material] ... [bed] ...
 *
 * Every series is the grid d x rho_ratio x vi x x0 x seeds; runs are listed
 * in file order, series by series, the grid in the order the values are
 * written (d outermost, seed innermost); a run named twice is kept once.
 * Sections other than [sweep*] are the engine configuration (params.h),
 * applied with idm_params_set_value, so unknown keys are refused with
 * file:line. The keys the sweep sets itself (impact.diameter, density_ratio,
 * impact_speed, x0; bed.width, height, grains, seed) are refused too.
 *
 * Beds: one bed per (width, seed) and height tier: with width =
 * width_factor d each d has its own beds; diameters whose width is raised
 * to min_width share them. A run needs the height
 *     max(delta_est + margin_factor d, min_height_factor d);
 * with height_tiers = T, tier k < T takes the runs whose need is at most
 * H / 2^k (H the deepest need of the width and seed) and above H / 2^(k+1),
 * the last tier all below, and each bed's height is the largest need of its
 * runs, rounded up to 0.5 mm. A run so costs in proportion to its own depth
 * rather than the deepest run's, for one more bed per tier. delta_est is
 * the larger of eq. (2.1) of the paper and of the kappa law above, each
 * solved for delta (idm_sweep_depth_estimate, idm_sweep_depth_estimate_kappa),
 * capped by the depth reachable within impact.max_time. Grains: the count that fills width x height at phi = 0.83.
 *
 * Layout of a sweep folder DIR:
 *     DIR/beds/bed-<tag>.h5        prepared once, reused when present
 *     DIR/beds/bed-<tag>.failed    why a preparation failed (runs on it fail)
 *     DIR/runs/<name>/             one idm_impact_run folder per run
 *     DIR/claims/                  work claims of local workers (transient)
 *     DIR/sweep.json               every run with its status (written last)
 *     DIR/sweep.lock               one sweep at a time per folder
 * with <name> = d<mm>_rho<r>_v<m/s>_x<x0>_s<seed>.
 *
 * Restart: a run folder with summary.json is done and skipped; one with
 * failed.json is failed and skipped (rerun with retry_failed); one with
 * checkpoint.h5 is resumed. A failed run never stops the others.
 */
#ifndef IMPACTDEM_SWEEP_H
#define IMPACTDEM_SWEEP_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "impactdem/params.h"
#include "impactdem/status.h"

#define IDM_SWEEP_MAX_VALUES 1000   /* values of one key                  */
#define IDM_SWEEP_MAX_RUNS 100000
#define IDM_SWEEP_NAME_SIZE 128

/* Paper's eq. (2.1) and the packing fraction of its beds. */
#define IDM_SWEEP_EQ21_A 0.92
#define IDM_SWEEP_EQ21_ALPHA 0.31
#define IDM_SWEEP_EQ21_BETA 0.74
/* The law with the grain scale this reproduction measured over the paper's
 * grid (docs/reproduction/paper/REPORT.md, 85 runs): delta/d =
 * A' R^beta' (H/d)^alpha' (d/d_g)^kappa. Eq. (2.1) has no kappa and so
 * underestimates delta at large d (by 10-16 % at d = 70-100 d_g), which left
 * 1.2 d of bed under the deepest d = 70 mm runs instead of the margin. */
#define IDM_SWEEP_KAPPA_A 0.489
#define IDM_SWEEP_KAPPA_ALPHA 0.346
#define IDM_SWEEP_KAPPA_BETA 0.702
#define IDM_SWEEP_KAPPA_KAPPA 0.146
#define IDM_SWEEP_PACKING 0.83
/* Default cost of a particle-step on this project's 2-core machine (2 threads). */
#define IDM_SWEEP_NS_PER_STEP 12.0

typedef struct idm_sweep_rules {
    double width_factor;      /* bed width / d (8)                           */
    double min_width;         /* m (0)                                       */
    double margin_factor;     /* extra depth below delta_est, units of d (1.5) */
    double min_height_factor; /* smallest bed height, units of d (2)         */
    int height_tiers;         /* beds per (width, seed), each at most half as
                               * deep as the one above (1: a single bed)     */
    bool frictionless_beds;   /* prepare every bed without friction, whatever
                               * the runs' (a frictionless packing impacted
                               * with friction; false: the runs' friction)  */
} idm_sweep_rules;

typedef struct idm_sweep_bed {
    char tag[64];             /* file DIR/beds/bed-<tag>.h5                  */
    double width, height;     /* m                                           */
    uint64_t seed;
    double mu;                /* friction.mu it is prepared with: NaN, the
                               * plan's (a series without mu, or
                               * frictionless_beds)                         */
    int tier;                 /* height tier, 0 the deepest (height_tiers)   */
    int grains;
    int n_runs;
    double deepest;           /* largest delta_est of its runs, m            */
    double cost;              /* estimated particle-steps of the preparation */
    const char *file;         /* a bed the plan names (bed = FILE): its path
                               * (in plan->series_beds); NULL: made by the sweep */
} idm_sweep_bed;

typedef struct idm_sweep_run {
    char name[IDM_SWEEP_NAME_SIZE];
    int series;               /* index of its [sweep*] section               */
    double d, rho_ratio, vi, x0; /* m, 1, m/s, fraction of the width         */
    double mu;                /* friction.mu of the run (NaN: the plan's)    */
    uint64_t seed;
    int bed;                  /* index into plan->beds                       */
    double delta_estimate;    /* eq. (2.1), m                                */
    double sim_time;          /* estimated simulated time of the run, s      */
    double cost;              /* estimated particle-steps                    */
} idm_sweep_run;

typedef struct idm_sweep_plan {
    char path[1024];
    idm_params params;        /* engine configuration of every run           */
    idm_sweep_rules rules;
    char (*series_names)[64];
    char (*series_beds)[1024]; /* per series: the bed file it names, "" if none */
    int n_series;
    idm_sweep_run *runs;
    int n_runs;
    int n_duplicates;         /* runs listed more than once (kept once)      */
    idm_sweep_bed *beds;
    int n_beds;
} idm_sweep_plan;

void idm_sweep_rules_default(idm_sweep_rules *r);

/* Parse a value list: comma-separated items, each a number or a range
 * start:stop:step (stop included if reached within 1e-9 step; values
 * start + i step rounded to 12 significant digits). Refuses empty items,
 * non-numbers, step <= 0, stop < start, more than `max` values; messages
 * start with `where` (e.g. "plan.ini:4: d"). */
idm_status idm_sweep_parse_values(const char *text, const char *where, double *values, int max, int *n);

/* Eq. (2.1) solved for delta: delta = d A R^beta ((h + delta)/d)^alpha with
 * h = v_i^2 / 2g, by fixed-point iteration from delta = d (a contraction for
 * alpha < 1), to a relative 1e-13. Returns NaN for bad arguments. */
double idm_sweep_depth_estimate(double d, double rho_ratio, double vi, double gravity);

/* The kappa law (IDM_SWEEP_KAPPA_*) solved for delta the same way, for a
 * projectile of d_over_dg grain diameters. NaN for bad arguments. */
double idm_sweep_depth_estimate_kappa(double d, double d_over_dg, double rho_ratio, double vi, double gravity);

/* The density ratio eq. (2.1) sees under a mass model: the ratio of 2D areal
 * densities m / (pi d^2/4) of the projectile and of a d_g grain; equal to
 * rho/rho_g for the slab model, (rho/rho_g) d/d_g for the sphere model. */
double idm_sweep_effective_ratio(const idm_params *p, double d, double rho_ratio);

/* The bed rules for one run at (d, rho/rho_g, v_i): the bed's width (m,
 * rounded to 0.1 mm) and the depth of bed the run needs (m): its delta
 * estimate (the larger of eq. 2.1 and the kappa law, capped by a free fall of impact.max_time; into
 * *delta_estimate, may be NULL) plus margin_factor d, at least
 * min_height_factor d. A bed's height is the largest need of its runs,
 * rounded up by idm_sweep_bed_height. */
void idm_sweep_run_bed(const idm_params *p, const idm_sweep_rules *rules, double d, double rho_ratio, double vi,
                       double *width, double *need, double *delta_estimate);
/* A bed height (m) for a need (m): rounded up to 0.5 mm. */
double idm_sweep_bed_height(double need);

/* What one run will need, by the rules a sweep applies (`impactdem plan`,
 * `impact --bed auto`). */
typedef struct idm_run_estimate {
    double vi, h;                    /* m/s, fall height v_i^2/2g (m)          */
    double delta_eq21, delta_kappa;  /* eq. (2.1) and the kappa law, m          */
    double delta_estimate;           /* the larger, capped by a free fall (m)   */
    double t_s_model;                /* eq. (4.2) with the paper's a_z, a_v (s) */
    double width, height;            /* the bed, m                              */
    int grains;
    double sim_time;                 /* simulated time of the run, s            */
    double run_particle_steps, bed_particle_steps;
    double ns_per_particle_step;     /* idm_sweep_ns_per_particle_step(threads),
                                        times idm_sweep_friction_cost(threads)
                                        where p has friction              */
    double run_seconds, bed_seconds; /* the costs at that speed                 */
} idm_run_estimate;

/* The cost of a particle-step of an impact (ns) on `threads` threads of this
 * project's 2-core machine (AMD EPYC Zen 5, AVX-512; bench/NOTES.md): 6.5 on
 * one thread, 3.9 on two (the fig. 1 run: 3.85); more threads are taken at
 * the two-thread figure's efficiency. A reference, not a measurement of
 * the machine it runs on. */
double idm_sweep_ns_per_particle_step(int threads);

/* What friction multiplies that cost by on the same machine (bench/NOTES.md
 * round 23, mu = 0.3 on a settled 30,000-grain bed): 1.87 on one thread,
 * 1.65 on two; more threads at the two-thread figure. */
double idm_sweep_friction_cost(int threads);

/* The estimate of one run (d, rho/rho_g, v_i) under params p and rules. */
idm_status idm_sweep_estimate_run(const idm_params *p, const idm_sweep_rules *rules, double d, double rho_ratio,
                                  double vi, int threads, idm_run_estimate *out);

/* Load a plan: parse, expand the runs, apply the bed rules, estimate costs. */
idm_status idm_sweep_plan_load(const char *path, idm_sweep_plan *out);
void idm_sweep_plan_free(idm_sweep_plan *plan);

/* Total estimated particle-steps of the runs and of the bed preparations. */
void idm_sweep_plan_cost(const idm_sweep_plan *plan, double *run_steps, double *bed_steps);

/* What a particle-step of run k (of bed k) costs against a frictionless one
 * on the whole 2-core machine: idm_sweep_friction_cost(2) where it has
 * friction, 1 otherwise; and the totals of idm_sweep_plan_cost so weighted,
 * the particle-steps that IDM_SWEEP_NS_PER_STEP turns into time. */
double idm_sweep_run_weight(const idm_sweep_plan *plan, int k);
double idm_sweep_bed_weight(const idm_sweep_plan *plan, int k);
void idm_sweep_plan_cost_weighted(const idm_sweep_plan *plan, double *run_steps, double *bed_steps);

/* The dry run: runs, beds, the state of each in out_dir (may be NULL),
 * estimated particle-steps and hours at ns_per_step. Every bed file that
 * exists (in out_dir/beds, or named by the plan) is loaded and shown "ok"
 * or "REFUSED: <reason>" by the check the sweep applies. Returns the
 * number of named beds refused (the sweep would refuse the plan). */
int idm_sweep_plan_print(const idm_sweep_plan *plan, const char *out_dir, double ns_per_step, FILE *out);

/* What the runs of the plan already done in out_dir say of the machine:
 * the median ns per particle-step of a run (each measured while the other
 * workers ran) and the median ratio of a run's particle-steps (grains x
 * steps) to its estimate; *cost_left (may be NULL) the estimated
 * particle-steps of the runs without a readable summary. With threads > 0,
 * the speed of a run of that many threads: from the runs that had as many
 * when at least 3 did, else from all, each scaled by its own thread count
 * over `threads` (as if threads scaled perfectly: an upper bound when they
 * do not). Returns how many done runs had a readable summary.json (0: *ns
 * and *ratio are NaN). */
int idm_sweep_measured_speed(const idm_sweep_plan *plan, const char *out_dir, int threads, double *ns, double *ratio,
                             double *cost_left);

/* Parallel context: ranks of an MPI job (or one process). Supplied by the
 * program, so the library itself has no MPI. */
typedef struct idm_sweep_comm {
    int rank, size;
    void *user;
    idm_status (*barrier)(void *user);
    /* element-wise maximum of values[0..n-1] over the ranks, in place on every rank */
    idm_status (*allreduce_max)(void *user, int *values, int n);
} idm_sweep_comm;

/* A sweep going on, as the program's local workers see it (below). */
typedef struct idm_sweep_exec idm_sweep_exec;

/* Local worker processes, started by the program (the library does not
 * fork). `run` starts n workers at once, each a process of its own (a
 * fork of this one) that calls idm_sweep_work(exec) and exits with what it
 * returns (each takes its runs by claims in the sweep's folder); while
 * they run it calls idm_sweep_watch(exec) every fraction of a second (the
 * progress lines), and when a worker ends other than by exiting with 0 or
 * 3 it calls idm_sweep_worker_lost(exec, its process id, how). When the
 * sweep's stop_requested answers true it asks the workers to stop and
 * waits for them. Returns IDM_OK, IDM_ERR_INTERRUPTED if a worker was
 * interrupted, or another status if no worker could be started. */
typedef struct idm_sweep_workers {
    idm_status (*run)(void *ctx, idm_sweep_exec *exec, int n);
    void *ctx;
} idm_sweep_workers;

/* A worker's work: runs until none is left to take; returns the exit code
 * 0, or 3 if stopped by stop_requested. */
int idm_sweep_work(idm_sweep_exec *exec);
/* In the process that waits for the workers: a progress line when the
 * counts changed (or a while passed). */
void idm_sweep_watch(idm_sweep_exec *exec);
/* Worker process `pid` ended abnormally (`how`: "signal 9", "exit code
 * 1"): the run it held is recorded as failed. */
void idm_sweep_worker_lost(idm_sweep_exec *exec, long pid, const char *how);
/* A line of the sweep's log (stderr, sweep.log), as the sweep writes them. */
void idm_sweep_log(const idm_sweep_exec *exec, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

typedef struct idm_sweep_options {
    const char *out_dir;
    int workers;              /* local worker processes (>= 1; 1 = in this process) */
    int threads;              /* OpenMP threads per run; 0 = integration.threads of the plan */
    bool quiet;
    bool retry_failed;
    const idm_sweep_comm *comm; /* NULL: a single process                    */
    double ns_per_step;       /* for the ETA before the first run ends (0: default) */
    double progress_seconds;  /* a progress line at least this often during runs (0: 300) */
    const idm_sweep_workers *spawn; /* starts the workers when workers > 1 (NULL:
                               * the runs are made in this process)          */
    /* asked between runs (and by every impact and bed preparation, between
     * blocks of steps): true stops the sweep, runs and beds in progress
     * checkpointed, with IDM_ERR_INTERRUPTED. NULL: never. The program's
     * SIGINT/SIGTERM handler is behind it (the library installs none). */
    bool (*stop_requested)(void *ctx);
    void *stop_ctx;
} idm_sweep_options;

typedef struct idm_sweep_report {
    int runs, done, failed, pending;       /* state of the folder at the end   */
    int ran, resumed, skipped_done, skipped_failed; /* what this invocation did */
    int rerun_damaged;                     /* ... and of `ran`, how many over a damaged summary */
    int beds_prepared, beds_reused, beds_failed;
    double wall_seconds;
    bool interrupted;
} idm_sweep_report;

/* Execute a plan into o->out_dir (beds, then runs), write sweep.json. A run
 * that fails is recorded and the sweep goes on: IDM_OK then means the sweep
 * completed (report->failed may be > 0). IDM_ERR_INTERRUPTED when
 * o->stop_requested said so (runs in progress checkpointed; rerun to
 * continue). Other errors:
 * the folder cannot be used, or another sweep holds it. */
idm_status idm_sweep_execute(const idm_sweep_plan *plan, const idm_sweep_options *o, idm_sweep_report *report);

#endif
