/* Internal: the world's own struct, opaque outside src/core (world.h).
 *
 * The force kernel, the neighbour search and the integrator read and write
 * these fields directly; everything above src/core goes through world.h's
 * functions, or, for checkpoints, benchmarks and tests, world_hooks.h. */
#ifndef IMPACTDEM_SRC_CORE_WORLD_INTERNAL_H
#define IMPACTDEM_SRC_CORE_WORLD_INTERNAL_H

#include <stdbool.h>
#include <stdint.h>

#include "impactdem/params.h"
#include "impactdem/types.h"

typedef struct idm__neighbour idm__neighbour;
typedef struct idm_world idm_world; /* as world.h declares it (C11 allows the repeat) */

struct idm_world {
    idm_engine_params params; /* the engine's parameters it was created with */
    double width;          /* box width (m)                                  */
    double box_height;     /* nominal height of the box (m), for reference   */
    int n;                 /* number of grains                               */
    int capacity;
    /* hot per-grain state (SoA) */
    double *restrict x, *restrict y, *restrict vx, *restrict vy;
    double *restrict fx, *restrict fy; /* contact forces (N)                  */
    double *restrict r, *restrict inv_m;
    uint32_t *restrict id; /* stable identity of each grain                  */

    idm_projectile proj;
    double time;           /* simulated time (s)                             */
    uint64_t step;         /* steps taken                                    */
    bool kick_pending;     /* the last step's closing half kick is deferred  */

    /* modifiers used by bed preparation (1 and 0 in normal runs) */
    double k_scale;        /* multiplies every stiffness                     */
    double drag;           /* viscous drag rate on grains (1/s)              */

    /* run statistics */
    uint64_t rebuilds;
    uint64_t rebuilds_in_place; /* of rebuilds, those made in place (neighbour.c) */
    double max_overlap;    /* largest overlap seen in the last force pass (m) */
    idm_timers timers;
    int threads;

    idm__neighbour *nb;    /* neighbour-search state (src/core/neighbour.c)  */
};

#endif
