/* Internal: the lone grains and clusters of the lists (lone_groups.c). */
#ifndef IMPACTDEM_SRC_CORE_LONE_GROUPS_H
#define IMPACTDEM_SRC_CORE_LONE_GROUPS_H

#include <stdbool.h>
#include <stdint.h>

#include "core/neighbour_state.h"

/* At a build, the lone grains and clusters of these lists
 * (deg: each grain's neighbours); the build positions of every grain, the
 * lone groups' own (into x and y) */
idm_status idm__find_lone_grains(idm_world *w, const uint32_t *deg);
void idm__put_lone_build_positions(const idm__neighbour *nb, double *x, double *y);

/* After a step (the new positions in the records): moves each lone grain's
 * x_ref, y_ref to it and returns whether the lists still hold for them, given
 * the largest displacement gd of the other grains since the build and the
 * projectile's pd. */
bool idm__lone_grains_hold(idm__neighbour *nb, double gd, double pd);

/* The build positions of every grain (x_ref, y_ref with the lone grains'
 * own), into x and y. */
void idm__reference_positions(const idm_world *w, double *x, double *y);

/* The lead (first member) of each lone group, in order: up to max; returns
 * how many. */
int idm__lone_leads(const idm__neighbour *nb, uint32_t *leads, int max);

/* After the lists were rebuilt at the build positions: the lone grains'
 * x_ref, y_ref at their current positions, as the steps since left them. */
void idm__lone_grains_follow(idm_world *w);

#endif
