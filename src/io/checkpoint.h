/* Internal: impact-run checkpoints (HDF5), written atomically.
 *
 * A checkpoint holds everything the trajectory depends on: the grains in
 * their current array order (the force summation order follows it), the
 * neighbour reference positions, the projectile, the clock and the deferred
 * half kick, so that a resumed run is bitwise the one never stopped. */
#ifndef IMPACTDEM_SRC_CHECKPOINT_H
#define IMPACTDEM_SRC_CHECKPOINT_H

#include <stdint.h>

#include "impactdem/world.h"

#define IDM_CHECKPOINT_FORMAT_VERSION 2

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
} idm__run_state;

idm_status idm__checkpoint_save(const char *path, const idm_world *w, const idm__run_state *s);
/* Creates the world from the checkpoint with parameters p (which must
 * match the saved ones in everything the trajectory depends on). */
idm_status idm__checkpoint_load(const char *path, const idm_params *p, idm_world **out, idm__run_state *s);

#endif
