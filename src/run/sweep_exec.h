/* Internal to src/run: the sweep going on, shared by the files of the
 * sweep's execution: sweep_run.c (the order of the work, the workers, MPI),
 * sweep_folder.c (the folder: paths, run states, claims, the lock, the
 * log), sweep_items.c (one bed, one run), sweep_progress.c (progress lines
 * and ETAs) and sweep_report.c (sweep.json). */
#ifndef IMPACTDEM_SRC_RUN_SWEEP_EXEC_H
#define IMPACTDEM_SRC_RUN_SWEEP_EXEC_H

#include <stdbool.h>
#include <stddef.h>

#include "impactdem/bed.h"
#include "impactdem/sweep.h"
#include "run/run_folder.h"

enum { ACT_NONE = 0, ACT_SKIP_DONE = 1, ACT_SKIP_FAILED = 2, ACT_RUN = 3, ACT_RESUME = 4, ACT_RETRY = 5, ACT_RERUN = 6 };
enum { OUT_UNKNOWN = 0, OUT_DONE = 1, OUT_FAILED = 2, OUT_PENDING = 3 };
/* The sweep going on (sweep.h's idm_sweep_exec). */
typedef struct idm_sweep_exec {
    const idm_sweep_plan *plan;
    const idm_sweep_options *o;
    int rank, size;
    int threads;
    char dir[2048];
    int *action;  /* per run */
    int *outcome; /* per run */
    int *bed_state; /* per bed: 0 unknown, 1 reused, 2 prepared, 3 failed */
    bool *bed_known; /* per bed: checked or prepared (by this or another worker) */
    int *order;     /* execution order of the runs (local sweeps: bed by bed) */
    int *run_rank;  /* MPI: the rank each run is dealt to (idm__sweep_deal) */
    const bool *bed_at_start; /* per bed: its file existed when the sweep began */
    double t_start, t_runs;
    double cost_done;   /* estimated particle-steps of the runs finished here */
    int finished_here;
    int parallel;       /* runs going on at once in this process's view (the ETA) */
    double live_ns;     /* one process: the run going on's ns per particle-step
                         * over the last progress interval (0: not yet known) */
    /* the bed a worker has in memory */
    int loaded_bed;
    idm_bed bed;
    /* the waiting process's last progress line (idm_sweep_watch) */
    double watch_printed;
    int watch_counts[4];
} exec_ctx;

/* a run going on counts as at most this part done (its ETA then bounds what is left from below) */
#define IDM__SWEEP_RUNNING_PART_MAX 0.9
#define IDM__SWEEP_ETA_TEXT_SIZE 256

/* sweep_folder.c */
bool idm__sweep_stop_now(const exec_ctx *c);
void idm__sweep_path(char *out, size_t size, const exec_ctx *c, const char *sub, const char *name, const char *file);
bool idm__sweep_exists(const char *path);
bool idm__sweep_run_has(const exec_ctx *c, int k, const char *file);
idm__folder_state idm__sweep_run_state_why(const exec_ctx *c, int k, char *why, size_t size);
idm__folder_state idm__sweep_run_state(const exec_ctx *c, int k);
void idm__sweep_logf(const exec_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void idm__sweep_iso_now(char *out, size_t size);
bool idm__sweep_claim(const exec_ctx *c, const char *item);
void idm__sweep_clear_claims(const exec_ctx *c);
long idm__sweep_claim_owner(const exec_ctx *c, const char *item);
idm_status idm__sweep_take_lock(const exec_ctx *c);
void idm__sweep_drop_lock(const exec_ctx *c);

/* sweep_items.c */
bool idm__sweep_do_bed(exec_ctx *c, int i);
void idm__sweep_write_run_failure(const exec_ctx *c, int k, const char *bed_path, idm_status st, const char *reason);
bool idm__sweep_bed_file_exists(const exec_ctx *c, int b);
int idm__sweep_do_run(exec_ctx *c, int k, bool *stop);

/* sweep_progress.c */
/* A sweep in one process prints its progress line during a run too (no
 * parent does it for it), the run counted by the part of its simulated
 * time done, as the parent of local workers counts it. */
typedef struct row_progress {
    exec_ctx *c;
    int k;
    double last_print;
    double t0, wall0; /* the row the run's present speed is measured from */
    double grains, dt;
} row_progress;
/* impact options' on_row (ctx: a row_progress): a progress line now and then */
void idm__sweep_progress_during_run(void *ctx, double t);
double idm__sweep_remaining_cost(const exec_ctx *c);
void idm__sweep_eta_text(const exec_ctx *c, double remaining, const char *past, char *out, size_t size);
double idm__sweep_progress_interval(const exec_ctx *c);
void idm__sweep_progress_line(exec_ctx *c, int done, int failed, int running, int remaining);
void idm__sweep_count_progress(exec_ctx *c, bool from_disk, int *done, int *failed, int *running, int *remaining);

/* sweep_report.c; *written is false when the invocation did nothing and the
 * record was left as it was */
idm_status idm__sweep_write_json(const exec_ctx *c, const idm_sweep_report *rep, int workers, bool *written);

#endif
