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

typedef struct idm_projectile {
    bool active;
    double x, y, vx, vy;   /* centre position (m) and velocity (m/s)         */
    double r;              /* radius (m)                                     */
    double m, inv_m;       /* mass (kg) from the mass model                  */
    double fx, fy;         /* contact force of grains and walls on it (N)    */
    int contacts;          /* grains touching it after the last force pass   */
    /* rotation (turns only with friction on) */
    double theta, omega;   /* angle (rad) and angular velocity (rad/s), CCW  */
    double torque;         /* of the contacts on it (N m)                    */
    double inv_inertia;    /* 1 / (kappa m R^2)                              */
} idm_projectile;

typedef struct idm_timers {
    double force, neighbour, integrate; /* wall seconds spent in each phase */
} idm_timers;

typedef struct idm__neighbour idm__neighbour;

typedef struct idm_world {
    idm_params params;     /* the parameters the world was created with      */
    double width;          /* box width (m)                                  */
    double box_height;     /* nominal height of the box (m), for reference   */
    int n;                 /* number of grains                               */
    int capacity;
    /* hot per-grain state (SoA) */
    double *restrict x, *restrict y, *restrict vx, *restrict vy;
    double *restrict fx, *restrict fy; /* contact forces (N)                  */
    double *restrict r, *restrict inv_m;
    uint32_t *restrict id; /* stable identity of each grain                  */
    /* rotation, with friction on (NULL without: the grains never turn):
     * angle (rad), angular velocity (rad/s), counter-clockwise, the
     * contacts' torque (N m) and 1 / I, I = kappa m R^2 */
    double *restrict theta, *restrict omega, *restrict torque, *restrict inv_inertia;

    idm_projectile proj;
    double time;           /* simulated time (s)                             */
    uint64_t step;         /* steps taken                                    */
    bool kick_pending;     /* the last step's closing half kick is deferred  */

    /* modifiers used by bed preparation (1 and 0 in normal runs) */
    double k_scale;        /* multiplies every stiffness                     */
    double drag;           /* viscous drag rate on grains (1/s)              */
    /* gravity's pull along -x (m/s^2, 0): a tilted gravity, (-gravity_x,
     * -integration.gravity), for an incline of angle atan(gravity_x / g_y)
     * made by the floor (tests/test_friction.c) */
    double gravity_x;

    /* run statistics */
    uint64_t rebuilds;
    uint64_t rebuilds_in_place; /* of rebuilds, those made in place (neighbour.c) */
    double max_overlap;    /* largest overlap seen in the last force pass (m) */
    idm_timers timers;
    int threads;

    idm__neighbour *nb;    /* neighbour-search state (src/core/neighbour.c)  */
} idm_world;

/* Create an empty world of the given box width; `capacity` grains. */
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

/* The contacts' history (friction on), to carry a run across files: one
 * record of 5 doubles per touching contact, {kind, a, b, xi, roll} by
 * grain ids (src/core/history.h; out NULL: the count only), and back:
 * kept and taken on by the next build of the lists (at once if they are
 * built). Without friction: 0 records, and setting is a no-op. */
size_t idm_world_contact_history(const idm_world *w, double *out);
idm_status idm_world_set_contact_history(idm_world *w, const double *records, size_t count);

/* Friction: the state the next step goes on from when a sync closed the
 * kick for the caller (the half-step velocities and spins of the grains
 * and the projectile's {vx, vy, omega}), so that a checkpoint resumes the
 * run bit for bit; false (nothing written) when there is none. And back,
 * the kick then pending. */
bool idm_world_pending_state(const idm_world *w, double *vx, double *vy, double *omega, double proj[3]);
void idm_world_set_pending_state(idm_world *w, const double *vx, const double *vy, const double *omega,
                                 const double proj[3]);

/* Place the projectile (diameter d, density rho). */
void idm_world_set_projectile(idm_world *w, double x, double y, double vx, double vy,
                              double d, double density);
void idm_world_remove_projectile(idm_world *w);
/* Give the projectile this mass (kg), bit for bit, and the moment of
 * inertia that follows from it (a checkpoint's saved mass). */
void idm_world_set_projectile_mass(idm_world *w, double m);

/* Advance `steps` time steps. Stops early with IDM_ERR_UNSTABLE (NaN or an
 * overlap beyond params.integration.max_overlap * d_g) or IDM_ERR_ESCAPED
 * (a grain outside the box); the message says which grain and what to
 * change. Velocities are left half a kick behind (kick_pending) until
 * idm_world_sync(); this never changes the trajectory, only when the last
 * half kick is applied. */
idm_status idm_world_advance(idm_world *w, uint64_t steps);

/* Apply the deferred half kick so velocities are at the same time as positions. */
void idm_world_sync(idm_world *w);

/* Change the stiffness multiplier (forces a neighbour rebuild). */
void idm_world_set_stiffness_scale(idm_world *w, double k_scale);

/* Recompute forces at the current state (e.g. after loading). */
idm_status idm_world_compute_forces(idm_world *w);

/* Diagnostics at the synchronised state. */
double idm_world_kinetic_energy(const idm_world *w); /* grains only, J */
double idm_world_max_speed(const idm_world *w);
/* Number of grain-grain contacts and largest / mean overlap (brute force over the lists). */
void idm_world_contact_stats(idm_world *w, long *contacts, double *mean_overlap, double *max_overlap);

/* Contacts per grain found by the neighbour list (for tests): fills pairs
 * (i<j by id) into `pairs` (2 entries each), returns the count; at most cap. */
long idm_world_list_contacts(idm_world *w, uint32_t *pairs, long cap);
/* Grains in contact with the projectile (ids), returns count. */
int idm_world_list_projectile_contacts(idm_world *w, uint32_t *ids, int cap);

/* Per grain (array order), the sum of the magnitudes of its elastic contact
 * forces k xi^1.5 over its perimeter 2 pi r (N/m): a 2D pressure proxy for
 * pictures and diagnostics. */
idm_status idm_world_contact_pressure(idm_world *w, double *pressure);

/* Number of neighbour pairs held in the Verlet list. */
size_t idm_world_neighbour_pairs(const idm_world *w);
/* Bytes allocated by the world (grain arrays + neighbour structures). */
size_t idm_world_memory_bytes(const idm_world *w);
/* The roots the force pass takes: "hardware" (vsqrtpd, vdivpd), "fma" (the
 * same bits by estimates and FMAs, AVX-512 builds), or "auto" while the first
 * steps time both (environment variable IDM_ROOTS = auto|hardware|fma). */
const char *idm_world_root_kernel(const idm_world *w);
/* The fraction of the force pass's work each thread holds now (the
 * partition follows the threads' measured speeds); writes up to max of
 * them and returns the thread count. */
int idm_world_thread_shares(const idm_world *w, double *share, int max);

/* Checkpoint support. The positions of the last neighbour build (grains in
 * array order, into x and y of n each; and the projectile's) ... */
void idm_world_reference_positions(const idm_world *w, double *x, double *y);
void idm_world_projectile_reference(const idm_world *w, double *px, double *py);
/* The grains from which the last build gathered its lone groups (grains
 * and clusters in flight), in the order it took them: up to max into
 * leads; returns how many there are. */
int idm_world_lone_leads(const idm_world *w, uint32_t *leads, int max);
/* Rebuilds in place since the grains were last sorted (the next sort
 * comes after a fixed count of them). */
uint64_t idm_world_rebuilds_since_sort(const idm_world *w);
/* ... and the inverse: with the grains already in the saved array order and
 * state, rebuild the neighbour lists exactly as they were built at the
 * reference positions, with the lone groups gathered from the saved leads
 * (NULL: chosen afresh, by the grains' speeds now, as checkpoints before
 * leads were saved) and the count of rebuilds in place since the last
 * sort, then recompute forces. A run resumed this way
 * continues bit for bit as if never stopped. */
idm_status idm_world_restore_neighbours(idm_world *w, const double *x_ref, const double *y_ref, double px_ref,
                                        double py_ref, const uint32_t *leads, int nleads, uint64_t since_sort);

/* Force a neighbour rebuild at the next step. */
void idm_world_invalidate_neighbours(idm_world *w);

#endif
