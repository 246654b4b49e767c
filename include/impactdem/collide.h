/* impactdem: two-body collisions through the engine, used to calibrate and
 * check the contact laws: a head-on collision of two grains (restitution
 * e_n, contact time t_c), and an oblique one of two grains or of a grain
 * and the floor, with spin and friction (the tangential restitution e_t,
 * the spins after, the ratio of the impulses). */
#ifndef IMPACTDEM_COLLIDE_H
#define IMPACTDEM_COLLIDE_H

#include <stdbool.h>

#include "impactdem/params.h"
#include "impactdem/status.h"

typedef struct idm_collision {
    double e_n;            /* restitution: -(relative normal speed after / before)  */
    double t_c;            /* contact duration (s), overlap > 0, crossings interpolated */
    double max_overlap;    /* m                                                      */
    double energy_ratio;   /* kinetic energy (with rotation) after / before          */
    double momentum_drift; /* largest |sum m v - initial| / |m v_i| over the run      */
    long steps;
} idm_collision;

/* Two grains of diameters d1, d2 (m) approach head-on at relative speed
 * v_rel (m/s), gravity off, far from the walls. */
idm_status idm_collide(const idm_params *p, double v_rel, double d1, double d2, idm_collision *out);

/* An oblique collision: grain 1 meets grain 2 (or, with wall, the floor)
 * with the relative velocity of its centre v_n along the contact normal
 * (towards the other body, > 0) and v_t along the tangent, grain i
 * spinning at omega_i (rad/s, counter-clockwise). The normal n is the line
 * of centres when the contact starts (the floor's normal for a wall), the
 * tangent t = z x n (n from the other body to grain 1), and the contact
 * point's slip before and after is v . t - (R_1 omega_1 + R_2 omega_2). */
typedef struct idm_oblique {
    double v_n, v_t;        /* m/s                                            */
    double omega1, omega2;  /* rad/s (omega2 unused with wall)                */
    double d1, d2;          /* m (0: material.grain_diameter)                 */
    bool wall;              /* grain 1 against the floor                      */
} idm_oblique;

typedef struct idm_oblique_result {
    double e_n;             /* -(normal relative velocity after / before)     */
    double e_t;             /* -(contact point's slip after / before)         */
    double vt_ratio;        /* tangential relative velocity of the centres, after / before */
    double omega1, omega2;  /* spins after, rad/s                             */
    double impulse_ratio;   /* -J_t / J_n, the impulses on grain 1 along the
                             * tangent and normal of each step's contact */
    double t_c;             /* s, crossings interpolated                      */
    double max_overlap;     /* m                                              */
    double energy_ratio;    /* kinetic energy with rotation, after / before   */
    double momentum_drift;  /* largest |P - P_0| / (m_1 |v_1|) over the run   */
    double angular_drift;   /* largest |L - L_0| / (m_1 |v_1| R_1), L about the origin */
    long steps;
} idm_oblique_result;

idm_status idm_collide_oblique(const idm_params *p, const idm_oblique *o, idm_oblique_result *out);

#endif
