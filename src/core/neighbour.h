/* Internal: the neighbour lists (neighbour.c): their build, rebuilds and
 * size. The state is neighbour_state.h's; this header also gives the
 * functions of the pass, the lone groups, the partition and the history
 * that the lists' users call. */
#ifndef IMPACTDEM_SRC_NEIGHBOUR_H
#define IMPACTDEM_SRC_NEIGHBOUR_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/balance.h"
#include "core/forces.h"
#include "core/history.h"
#include "core/lone_groups.h"
#include "core/neighbour_state.h"

/* The kernel in use once chosen: "hardware", "fma", or "auto" while timing. */
const char *idm__roots_name(const idm__neighbour *nb);

idm_status idm__neighbour_init(idm_world *w);
void idm__neighbour_free(idm_world *w);
/* Rebuild the lists: in place where only motion made them stale (see
 * `whole`), else re-sort grains by cell and rebuild all. */
idm_status idm__neighbour_rebuild(idm_world *w);
/* The lists of x_ref, y_ref (the build positions) in the grains' present
 * order, unsorted: a restore's. */
idm_status idm__neighbour_rebuild_at_references(idm_world *w);
/* The world changed (grains, projectile, stiffness): the next rebuild is whole. */
void idm__neighbour_invalidate(idm_world *w);
/* A new projectile (or none): its contacts' history is forgotten. */
void idm__neighbour_forget_projectile(idm_world *w);
size_t idm__neighbour_bytes(const idm_world *w);

#endif
