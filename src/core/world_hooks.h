/* Internal: what checkpoints, benchmarks and tests need of a world beyond
 * its public API (world.h). Implemented in world.c. */
#ifndef IMPACTDEM_SRC_CORE_WORLD_HOOKS_H
#define IMPACTDEM_SRC_CORE_WORLD_HOOKS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "impactdem/status.h"
#include "impactdem/world.h"

/* Checkpoint support. The positions of the last neighbour build (grains in
 * array order, into x and y of n each; and the projectile's) ... */
void idm__world_reference_positions(const idm_world *w, double *x, double *y);
void idm__world_projectile_reference(const idm_world *w, double *px, double *py);
/* The grains from which the last build gathered its lone groups (grains
 * and clusters in flight), in the order it took them: up to max into
 * leads; returns how many there are. */
int idm__world_lone_leads(const idm_world *w, uint32_t *leads, int max);
/* Rebuilds in place since the grains were last sorted (the next sort
 * comes after a fixed count of them). */
uint64_t idm__world_rebuilds_since_sort(const idm_world *w);
/* ... and the inverse: with the grains already in the saved array order and
 * state, rebuild the neighbour lists exactly as they were built at the
 * reference positions, with the lone groups gathered from the saved leads
 * (NULL: chosen afresh, by the grains' speeds now, as checkpoints before
 * leads were saved) and the count of rebuilds in place since the last
 * sort, then recompute forces. A run resumed this way
 * continues bit for bit as if never stopped. */
idm_status idm__world_restore_neighbours(idm_world *w, const double *x_ref, const double *y_ref, double px_ref,
                                         double py_ref, const uint32_t *leads, int nleads, uint64_t since_sort);

/* The clock and counters of a saved world, set back as they were. */
typedef struct idm__world_clock {
    double time;
    uint64_t step;
    bool kick_pending;
    uint64_t rebuilds;
    uint64_t rebuilds_in_place;
} idm__world_clock;
void idm__world_restore_clock(idm_world *w, const idm__world_clock *c);
/* The projectile's saved mass, bit for bit (not made again from a density),
 * and the moment of inertia that follows from it. */
void idm__world_restore_projectile_mass(idm_world *w, double m);

/* The contacts' history (friction on), to carry a run across files: one
 * record of IDM_CONTACT_RECORD (bed.h) doubles per touching contact,
 * {kind, a, b, xi, roll} by grain ids, sorted by (kind, a, b)
 * (src/core/history.h; out NULL: the count only), and back: kept and taken
 * on by the next build of the lists (at once if they are built). Without
 * friction: 0 records, and setting is a no-op. The lists must be built
 * (a force pass or a step made them: idm__world_neighbours_built). */
size_t idm__world_contact_history(const idm_world *w, double *out);
idm_status idm__world_set_contact_history(idm_world *w, const double *records, size_t count);
bool idm__world_neighbours_built(const idm_world *w);

/* Friction: the contacts' torques (n of them) and the projectile's
 * {theta, omega, torque} as saved. */
void idm__world_restore_torques(idm_world *w, const double *torque, const double proj_spin[3]);

/* Friction: the state the next step goes on from when a sync closed the
 * kick for the caller (the half-step velocities and spins of the grains
 * and the projectile's {vx, vy, omega}), so that a checkpoint resumes the
 * run bit for bit; false (nothing written) when there is none. And back,
 * the kick then pending. */
bool idm__world_pending_state(const idm_world *w, double *vx, double *vy, double *omega, double proj[3]);
void idm__world_set_pending_state(idm_world *w, const double *vx, const double *vy, const double *omega,
                                  const double proj[3]);
/* The forces as the saved step computed them (from half-step velocities:
 * they cannot be recomputed from synchronised ones): n of each, then the
 * projectile's force and contact count. */
void idm__world_restore_forces(idm_world *w, const double *fx, const double *fy, double proj_fx, double proj_fy,
                               int proj_contacts);

/* Grains in contact with the projectile (ids), at most cap; returns the count. */
int idm__world_list_projectile_contacts(idm_world *w, uint32_t *ids, int cap);
/* The fraction of the force pass's work each thread holds now (the
 * partition follows the threads' measured speeds); writes up to max of
 * them and returns the thread count. */
int idm__world_thread_shares(const idm_world *w, double *share, int max);
/* Force a neighbour rebuild at the next step. */
void idm__world_invalidate_neighbours(idm_world *w);

#endif
