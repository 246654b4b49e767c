/* impactdem: the plain data types of the world's API: what a caller reads
 * of a world (idm_world_get_state, idm_world_get_stats). The world itself is
 * opaque (world.h); these are copies or read-only views of it.
 */
#ifndef IMPACTDEM_TYPES_H
#define IMPACTDEM_TYPES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Doubles in one record of the contacts' history (friction on), as a
 * frictional bed holds it (bed.h): {kind, a, b, xi, roll} by grain ids. */
#define IDM_CONTACT_RECORD 5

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

/* A read-only view of a world's state. The arrays are the world's own, in
 * its array order (grains are re-sorted by cell at neighbour rebuilds, so
 * `id` is what names a grain): valid until the next call that changes the
 * world (advance, sync, add_grain, ...), after which the view is taken
 * again. Velocities are half a kick behind the positions while
 * `kick_pending` (idm_world_sync brings them level). */
typedef struct idm_world_state {
    int n;                          /* grains                                */
    const double *x, *y, *vx, *vy;  /* m, m/s                                */
    const double *fx, *fy;          /* contact forces of the last force pass, N */
    const double *r, *inv_m;        /* m, 1/kg                               */
    const uint32_t *id;             /* stable identity of each grain         */
    const double *theta, *omega;    /* angle (rad), spin (rad/s, CCW); NULL
                                     * without friction (nothing turns)      */
    const double *torque;           /* of the contacts, N m (NULL as omega)  */
    idm_projectile proj;            /* a copy of the projectile              */
    double time;                    /* simulated time, s                     */
    uint64_t step;                  /* steps taken                           */
    bool kick_pending;              /* the last step's closing half kick is deferred */
    double width, box_height;       /* box width and nominal height, m       */
    double k_scale;                 /* stiffness multiplier (1 in normal runs) */
    double drag;                    /* viscous drag rate on grains, 1/s (0)  */
} idm_world_state;

/* What the world counted and measured since it was made. */
typedef struct idm_world_stats {
    uint64_t rebuilds;              /* neighbour rebuilds                    */
    uint64_t rebuilds_in_place;     /* of those, made in place               */
    double max_overlap;             /* largest overlap of the last force pass, m */
    idm_timers timers;
    int threads;                    /* OpenMP threads the world runs on      */
    size_t neighbour_pairs;         /* pairs held in the Verlet list         */
    size_t memory_bytes;            /* grain arrays and neighbour structures */
    /* the roots the AVX-512 force pass takes: "hardware" (vsqrtpd,
     * vdivpd), "fma" (the same bits by estimates and FMAs), or "auto"
     * while the first steps time both (docs/model.md) */
    const char *root_kernel;
} idm_world_stats;

#endif
