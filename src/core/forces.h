/* Internal: the force kernel's instances and how the pass picks one
 * (force_kernel.h is their one source; forces.c dispatches). */
#ifndef IMPACTDEM_SRC_FORCES_H
#define IMPACTDEM_SRC_FORCES_H

#include <stdbool.h>

#include "impactdem/world.h"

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

/* Friction's constants for a pass (idm__friction_of), in SI units:
 * Coulomb coefficients, the tangential dashpot eta (kg/s), the Mindlin
 * spring's ratio ct (k_t a = ct k_ij sqrt(xi): k_ij the pair's normal
 * stiffness, which holds sqrt(R_eff)), the linear spring kt (N/m), the
 * rolling resistance's coefficient, spring (0: the sliding spring's) and
 * dashpot, and the time step of the history. Stiffnesses carry the
 * world's k_scale, as the normal ones do. */
typedef struct idm__friction {
    int model;    /* IDM__TANGENTIAL_NONE when friction is off */
    bool rolling; /* mu_roll > 0 */
    double mu, mu_wall, mu_proj;
    double eta, ct, kt, dt;
    double mu_roll, k_roll, eta_roll;
} idm__friction;

idm__friction idm__friction_of(const idm_world *w);

const char *idm__kernel_name(idm__kernel k);
/* built into this binary and supported by this CPU */
bool idm__kernel_available(idm__kernel k);
/* At world creation: the widest available instance; without the FMA
 * roots (AVX-512), the hardware's roots. */
void idm__kernel_select(idm_world *w);
/* Run this instance from now on (tests); false if it is not available. */
bool idm__kernel_use(idm_world *w, idm__kernel k);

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

#endif
