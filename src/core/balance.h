/* Internal: the force pass's partition between threads (balance.c). */
#ifndef IMPACTDEM_SRC_CORE_BALANCE_H
#define IMPACTDEM_SRC_CORE_BALANCE_H

#include <stdbool.h>

#include "core/neighbour_state.h"

/* New shares from one window: thread t did work[t] in busy[t] seconds with
 * share[t] (2 to IDM__BALANCE_MAX_THREADS threads; more are not balanced).
 * Moves each share halfway to the one that would have made the threads
 * finish together (a damped step: one noisy window cannot swing the
 * partition) and returns true if any moved by more than
 * IDM__BALANCE_TOLERANCE; otherwise leaves share[] as it is. */
bool idm__balance_shares(int T, const double *work, const double *busy, double *share);
/* Sets the shares (normalised) and re-partitions: a test's handle on the
 * partition, which the bits must not depend on. */
void idm__balance_set_shares(idm_world *w, const double *share);
/* Ends a pass of the balance window: every IDM__BALANCE_PASSES passes,
 * new shares from the threads' busy times and a new partition. */
void idm__balance_window(idm_world *w);

/* the slices of the n grains shared out by the threads' shares */
void idm__balance_partition(idm__neighbour *nb, uint32_t n);

#endif
