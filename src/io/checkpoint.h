/* Internal: checkpoints of impact runs and bed preparations (HDF5),
 * written atomically.
 *
 * A checkpoint holds everything the trajectory depends on: the grains in
 * their current array order (the force summation order follows it), the
 * neighbour reference positions, the projectile, the clock and the deferred
 * half kick, so that a resumed run is bitwise the one never stopped. */
#ifndef IMPACTDEM_SRC_CHECKPOINT_H
#define IMPACTDEM_SRC_CHECKPOINT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "impactdem/impact.h"
#include "impactdem/world.h"

#define IDM_CHECKPOINT_FORMAT_VERSION 2
#define IDM__RUN_IDENTITY_SIZE 8192

typedef struct idm__run_state {
    int contact_started;
    double t_contact;        /* world time of the first contact           */
    double v_i;              /* realised impact speed                     */
    double z_max, t_s;
    double surface_y, x0;
    int64_t series_bytes;    /* size of series.csv at the checkpoint      */
    int64_t rows;
    double next_snapshot;
    int64_t snapshot_index;
    uint64_t step_contact;
    double wall_before;      /* wall seconds spent before this checkpoint */
    int touched_floor;
    int rebuilds_in_place_unknown; /* loaded from a checkpoint without the count */
    /* the binaries that made the run, oldest first: "COMMIT@STEP,..." with
     * the step each took over at (idm__run_commits_add); "unknown@0" first
     * when resumed from a checkpoint written before they were kept */
    char commits[IDM_RUN_COMMITS_SIZE];
    /* what the run is (its bed's content and every parameter that changes
     * its result, as "section.key = value" lines: src/run/impact.c); empty
     * when loaded from a checkpoint written before it was kept */
    char identity[IDM__RUN_IDENTITY_SIZE];
} idm__run_state;

/* Add `commit`, taking over at `step`, to a run's list (above) unless it
 * is already the last; false (the list unchanged) if it would not fit. */
bool idm__run_commits_add(char *commits, size_t size, const char *commit, uint64_t step);

/* A bed preparation's place in its protocol (src/run/prepare.c); the
 * stiffness scale, drag and time step of its stage are the world's. */
typedef struct idm__prep_state {
    int stage;               /* 0 sediment, 1 harden, 2 relax             */
    double stage_t0;         /* world time at the start of the stage      */
    double sim_time;         /* simulated time of the preparation so far  */
    uint64_t steps;
    double t_sediment;       /* duration of the sedimentation, once done  */
    uint64_t steps_sediment;
    double t_harden;         /* duration of the hardening, once done      */
    double t_fall;           /* the sedimentation's minimum duration      */
    double wall_before;      /* wall seconds spent before this checkpoint */
} idm__prep_state;

/* Every difference between two key texts ("section.key = value" lines):
 * "k = v1 in the file, v2 here; ..." (the checkpoint's side first). */
void idm__key_differences(const char *saved, const char *now, char *out, size_t size);

idm_status idm__checkpoint_save(const char *path, const idm_world *w, const idm__run_state *s);
/* Creates the world from the checkpoint with parameters p (which must
 * match the saved ones in everything the trajectory depends on). */
idm_status idm__checkpoint_load(const char *path, const idm_params *p, idm_world **out, idm__run_state *s);

/* The same for a bed preparation. `key` names the preparation (its
 * parameters, box and grain count as text): a checkpoint saved under
 * another key is refused, naming the first difference. The world gets the
 * saved time step, stiffness scale and drag of its stage. */
idm_status idm__checkpoint_save_prep(const char *path, const idm_world *w, const idm__prep_state *s,
                                     const char *key);
idm_status idm__checkpoint_load_prep(const char *path, const idm_params *p, const char *key, idm_world **out,
                                     idm__prep_state *s);

#endif
