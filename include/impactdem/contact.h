/* impactdem: the dissipative Hertz normal contact law, as pure functions.
 *
 *   F_n = k xi^{3/2} + gamma dxi/dt     (repulsive when positive)
 *
 * xi is the overlap (m), dxi/dt the approach rate (m/s, positive when the
 * bodies approach). The law is used as written by default, so near the end
 * of a contact the damping term can pull (F_n < 0); clamp_attraction keeps
 * F_n >= 0 instead. k for a pair follows Hertz geometry:
 * k_ij = k_ref sqrt(R_eff / R_ref), R_eff = R_i R_j / (R_i + R_j),
 * R_ref = d_g / 4 (two grains of diameter d_g); a flat wall has infinite
 * radius, so R_eff = R_i there.
 */
#ifndef IMPACTDEM_CONTACT_H
#define IMPACTDEM_CONTACT_H

#include <math.h>
#include <stdbool.h>

#include "impactdem/params.h"

static inline double idm_contact_force(double k, double gamma, double overlap,
                                       double approach_rate, bool clamp_attraction)
{
    double f = k * overlap * sqrt(overlap) + gamma * approach_rate;
    if (clamp_attraction && f < 0.0)
        f = 0.0;
    return f;
}

/* Stiffness of a pair of radii ri, rj (rj = INFINITY for a wall). */
static inline double idm_pair_stiffness(double k_ref, double r_ref, idm_stiffness_model model,
                                        double ri, double rj)
{
    if (model == IDM_STIFFNESS_CONSTANT)
        return k_ref;
    double r_eff = isinf(rj) ? ri : ri * rj / (ri + rj);
    return k_ref * sqrt(r_eff / r_ref);
}

#endif
