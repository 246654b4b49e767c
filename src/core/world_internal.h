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
};

/* The velocity-Verlet step's constants: dt, dt / 2, gravity along -y and
 * along -x (a tilt; +0.0 untilted, whose subtraction is exact for every
 * double, -0.0 included) and the drag's factor on the new velocities,
 * 1 / (1 + drag dt) (1 without drag). */
typedef struct idm__step_consts {
    double dt, hdt, g, keep, gx;
} idm__step_consts;

static inline idm__step_consts idm__step_constants(const idm_world *w)
{
    const double dt = w->params.integration.dt;
    return (idm__step_consts){dt, 0.5 * dt, w->params.integration.gravity,
                              w->drag > 0 ? 1.0 / (1.0 + w->drag * dt) : 1.0,
                              w->gravity_x != 0 ? w->gravity_x : 0.0};
}

/* 1 / I of a body of mass m and radius r, I = kappa m r^2 */
static inline double idm__inverse_inertia(const idm_world *w, double m, double r)
{
    return 1.0 / (idm_engine_inertia_factor(&w->params) * m * r * r);
}

#endif
