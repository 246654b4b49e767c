/* Internal: the force kernel's instances and how the pass picks one
 * (force_kernel.h is their one source; forces.c dispatches). */
#ifndef IMPACTDEM_SRC_FORCES_H
#define IMPACTDEM_SRC_FORCES_H

#include <stdbool.h>

#include "core/neighbour_state.h"
#include "core/world_internal.h"

/* The instances, by lane width; each is built when the compiler can target
 * its instruction set, and runs where the CPU has it. The scalar one is
 * always built. */
typedef enum idm__kernel {
    IDM__KERNEL_SCALAR = 0,
    IDM__KERNEL_AVX2 = 1,   /* AVX2 and FMA, 4 lanes  */
    IDM__KERNEL_AVX512 = 2, /* AVX-512 F and DQ, 8 lanes */
    IDM__KERNEL_COUNT
} idm__kernel;

/* One thread's part of a grain pass: its slice range (tslice[t] ..
 * tslice[t + 1]), with the attraction clamp, fused with the step, with the
 * FMA roots (an instance without them ignores soft). Writes the thread's
 * largest overlap and, fused, its largest squared displacement and count
 * of non-finite positions (nb->thread_*). */
typedef void idm__slices_fn(idm_world *w, int t, bool clamp, bool fused, bool soft);
idm__slices_fn idm__slices_scalar, idm__slices_avx2, idm__slices_avx512;

/* The tangential springs of the frictional kernel: the compile-time
 * option of force_kernel.h (NONE: the frictionless kernel) */
enum { IDM__TANGENTIAL_NONE = 0, IDM__TANGENTIAL_MINDLIN = 1, IDM__TANGENTIAL_LINEAR = 2 };

/* The same pass with friction: tangential forces, torques, contact
 * history (history.h) and, fused, the rotation; model is
 * IDM__TANGENTIAL_MINDLIN or IDM__TANGENTIAL_LINEAR. */
typedef void idm__friction_slices_fn(idm_world *w, int t, bool clamp, bool fused, bool soft, int model);
idm__friction_slices_fn idm__friction_slices_scalar, idm__friction_slices_avx2, idm__friction_slices_avx512;

idm__friction idm__friction_of(const idm_world *w);

const char *idm__kernel_name(idm__kernel k);
/* built into this binary and supported by this CPU */
bool idm__kernel_available(idm__kernel k);
/* At world creation: the widest available instance; without the FMA
 * roots (AVX-512), the hardware's roots. */
void idm__kernel_select(idm_world *w);
/* Run this instance from now on (tests); false if it is not available. */
bool idm__kernel_use(idm_world *w, idm__kernel k);

/* forces.c: the contact force pass (grain-grain, walls, projectile). */
void idm__forces_compute(idm_world *w);

/* forces.c: one whole velocity-Verlet step fused into the force pass, for
 * a world whose kick is pending: the forces at the current positions are
 * summed per grain and used at once to close the pending half kick, open
 * the next, and drift (the same arithmetic, in the same order, as the
 * separate sweep in world.c, so trajectories are bit for bit those of
 * force pass + sweep). fx, fy are left stale; the projectile's force is
 * set but it is not moved. Returns the largest squared displacement since
 * the last rebuild; counts non-finite new positions. The new state is in
 * the records only (state_in_records): x, y, vx, vy are neither read nor
 * written, 64 bytes per grain and step less to move. */
double idm__forces_step(idm_world *w, long *nonfinite);

/* Make the records match x, y, vx, vy if they do not. */
void idm__records_refresh(idm_world *w);

/* After fused steps: copy the records back into x, y, vx, vy. */
void idm__records_unpack(idm_world *w);

#endif
