/* impactdem: a two-grain head-on collision with the configured contact law,
 * used to calibrate and check the law (restitution e_n, contact time t_c). */
#ifndef IMPACTDEM_COLLIDE_H
#define IMPACTDEM_COLLIDE_H

#include "impactdem/params.h"
#include "impactdem/status.h"

typedef struct idm_collision {
    double e_n;            /* restitution: -(relative normal speed after / before)  */
    double t_c;            /* contact duration (s), overlap > 0, crossings interpolated */
    double max_overlap;    /* m                                                      */
    double energy_ratio;   /* kinetic energy after / before                          */
    double momentum_drift; /* largest |sum m v - initial| / |m v_i| over the run      */
    long steps;
} idm_collision;

/* Two grains of diameters d1, d2 (m) approach head-on at relative speed
 * v_rel (m/s), gravity off, far from the walls. */
idm_status idm_collide(const idm_params *p, double v_rel, double d1, double d2, idm_collision *out);

#endif
