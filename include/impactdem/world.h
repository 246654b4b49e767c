/* impactdem: the simulation world: grains, one projectile, walls, and the
 * velocity-Verlet integrator with a cell-list + Verlet-list neighbour search.
 *
 * Geometry: 2D, x horizontal, y vertical (gravity along -y). Hard walls at
 * x = 0, x = width and y = 0, open top. Grains are disks with a mass from the
 * mass model; the projectile is one large disk handled on its own path (its
 * own neighbour list built from the cells it covers), so that a body 100
 * times larger than a grain neither inflates the cells nor costs O(N).
 *
 * Hot grain state is structure-of-arrays. Grains are re-sorted by cell at
 * every neighbour rebuild, so array order changes: `id` keeps each grain's
 * identity. The world is caller-owned; there is no global state.
 */
#ifndef IMPACTDEM_WORLD_H
#define IMPACTDEM_WORLD_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "impactdem/params.h"
#include "impactdem/status.h"
#include "impactdem/types.h"

/* Opaque: read through idm_world_get_state and idm_world_get_stats. */
typedef struct idm_world idm_world;

/* Create an empty world of the given box width; `capacity` grains. It
 * keeps the engine's part of `params` (idm_params_engine). */
idm_status idm_world_create(idm_world **out, const idm_params *params, double width,
                            double box_height, int capacity);
void idm_world_destroy(idm_world *w);

/* Append a grain (diameter from r; mass from the mass model). */
idm_status idm_world_add_grain(idm_world *w, double x, double y, double vx, double vy,
                               double r, uint32_t id);

/* The angle (rad) and angular velocity (rad/s, counter-clockwise) of the
 * grain at array index i (new grains have 0); ignored without friction,
 * where nothing turns a grain. */
idm_status idm_world_set_grain_spin(idm_world *w, int i, double theta, double omega);

/* Place the projectile (diameter d, density rho). */
void idm_world_set_projectile(idm_world *w, double x, double y, double vx, double vy,
                              double d, double density);
void idm_world_remove_projectile(idm_world *w);

/* Advance `steps` time steps. Stops early with IDM_ERR_UNSTABLE (NaN or an
 * overlap beyond params.integration.max_overlap * d_g) or IDM_ERR_ESCAPED
 * (a grain outside the box); the message says which grain and what to
 * change. Velocities are left half a kick behind (kick_pending) until
 * idm_world_sync(); this never changes the trajectory, only when the last
 * half kick is applied. */
idm_status idm_world_advance(idm_world *w, uint64_t steps);

/* Apply the deferred half kick so velocities are at the same time as positions. */
void idm_world_sync(idm_world *w);

/* The state (a view of the world's arrays, types.h) and the counters. */
idm_world_state idm_world_get_state(const idm_world *w);
idm_world_stats idm_world_get_stats(const idm_world *w);
/* The engine's parameters the world runs with (its time step as last
 * set): a world keeps these alone, not the bed's or the impact's. */
const idm_engine_params *idm_world_get_params(const idm_world *w);

/* Modifiers of bed preparation (1, 0 and params.integration.dt in normal
 * runs): a multiplier of every stiffness (forces a neighbour rebuild), a
 * viscous drag rate on the grains (1/s), and the time step (s). */
void idm_world_set_stiffness_scale(idm_world *w, double k_scale);
void idm_world_set_drag(idm_world *w, double drag);
void idm_world_set_time_step(idm_world *w, double dt);

/* Recompute forces at the current state (e.g. after loading). */
idm_status idm_world_compute_forces(idm_world *w);

/* Diagnostics at the synchronised state. */
double idm_world_kinetic_energy(const idm_world *w); /* grains only, J */
double idm_world_max_speed(const idm_world *w);
/* Number of grain-grain contacts and largest / mean overlap (brute force over the lists). */
void idm_world_contact_stats(idm_world *w, long *contacts, double *mean_overlap, double *max_overlap);

/* The grain-grain contacts found by the neighbour list: fills pairs of ids
 * (the smaller first, 2 entries each) into `pairs`, at most cap of them;
 * returns the count (-1 if the lists could not be built). */
long idm_world_list_contacts(idm_world *w, uint32_t *pairs, long cap);

/* Per grain (array order), the sum of the magnitudes of its elastic contact
 * forces k xi^1.5 over its perimeter 2 pi r (N/m): a 2D pressure proxy for
 * pictures and diagnostics. */
idm_status idm_world_contact_pressure(idm_world *w, double *pressure);

#endif
