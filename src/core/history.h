/* Internal: the contact history of the frictional kernel (force_kernel.h):
 * each contact's tangential displacement xi_t (and, with rolling
 * resistance, its rolling displacement), kept over the contact's life and
 * zeroed when it opens.
 *
 * Where it lives. A grain pair has two copies, one in each grain's ELL
 * slot for the other (owner computes: each side updates its own with the
 * same arithmetic, so the copies stay equal, the rolling ones exact
 * negatives, and no slot is written by two threads). The walls' are per
 * grain and wall, the projectile's per entry of its candidate list, the
 * projectile's against the walls three numbers. Only the pass that moves
 * the grains (the fused step) writes them; a force pass alone computes the
 * step's history and forgets it, so it may be repeated at the same state
 * (world.c makes every step of a frictional call fused).
 *
 * Rebuilds. The ELL rows are made again and the grains re-sorted: a
 * rebuild in place keeps the rows of the grains it does not touch (their
 * slots move with their slice) and takes each rewritten grain's contacts
 * from its old rows by neighbour index; a sorted rebuild first keeps every
 * touching contact's history under the grains' old indices (CSR), then
 * finds each new slot's in its grain's old list through the permutation.
 * Both are deterministic and cost a pass over the rows. */
#ifndef IMPACTDEM_SRC_HISTORY_H
#define IMPACTDEM_SRC_HISTORY_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/neighbour_state.h"
#include "impactdem/types.h"

/* A contact's history by the grains' ids, 5 doubles a record: kind, a, b,
 * xi, roll. Kinds: a pair (a, b grain ids, a's copy), a wall (a the grain,
 * b the wall: 0 left, 1 right, 2 floor), the projectile (a the grain), the
 * projectile against a wall (b the wall). Only touching contacts. */
enum { IDM__HIST_PAIR = 0, IDM__HIST_WALL = 1, IDM__HIST_PROJECTILE = 2, IDM__HIST_PROJECTILE_WALL = 3 };
enum { IDM__HIST_RECORD = IDM_CONTACT_RECORD }; /* types.h */

/* The per-grain store for w->capacity grains (friction on), zeroed */
idm_status idm__history_init(idm_world *w);
void idm__history_free(idm__history *h);
size_t idm__history_bytes(const idm_world *w);

/* Before a sorted rebuild: the touching contacts of the present rows (the
 * grains of the last build) under their present indices. */
idm_status idm__history_keep_rows(idm_world *w);
/* After the new rows (build_full_list): each slot's history from the kept
 * contacts of its grain, order[new] being the old index of a grain. */
void idm__history_restore_rows(idm_world *w, const uint32_t *order);

/* The projectile's touching contacts, before a rebuild, and after it into
 * the new list (order as above, NULL: the grains kept their places). */
idm_status idm__history_keep_projectile(idm_world *w);
void idm__history_restore_projectile(idm_world *w, const uint32_t *order);

/* The records of the present lists (out NULL: their count only). The
 * world's lists must be built (the records in them current). */
size_t idm__history_export(const idm_world *w, double *out);
/* Keep records (count of them) to take on at the next build, and if the
 * lists are built now, take them on at once. Unknown ids are ignored (a
 * contact a bed no longer has). */
idm_status idm__history_import(idm_world *w, const double *rec, size_t count);
/* At the end of a build: the imported histories into the new lists. */
void idm__history_apply(idm_world *w);

#endif
