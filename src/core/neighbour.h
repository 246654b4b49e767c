/* Internal: neighbour search state shared by neighbour.c and forces.c. */
#ifndef IMPACTDEM_SRC_NEIGHBOUR_H
#define IMPACTDEM_SRC_NEIGHBOUR_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "impactdem/world.h"

struct idm__neighbour {
    double skin;           /* m                                               */
    double cell_w, cell_h; /* cell sides (m), >= 2 r_max + skin               */
    int ncx, ncy;
    size_t cell_cap;
    uint32_t *cell_start;  /* CSR over cells, ncx*ncy + 1                     */
    uint32_t *cell_fill;   /* scratch: insertion cursor per cell              */
    uint32_t *cell_of;     /* scratch: cell of each grain                     */
    uint32_t *order;       /* scratch: new index -> old index                 */
    double *tmp;           /* scratch for permutations                        */
    uint32_t *tmp_u;

    /* Half Verlet list in CSR form: pairs (i, nbr[p]) with nbr[p] > i. */
    uint32_t *start;       /* n + 1                                           */
    uint32_t *nbr;
    double *pair_k;        /* stiffness of each listed pair                   */
    size_t pair_cap;
    double *x_ref, *y_ref; /* positions at the last build                     */
    double px_ref, py_ref;
    bool valid;

    /* Projectile's own list: grains within R + r_j + skin of its centre. */
    uint32_t *proj_j;
    double *proj_k;
    int proj_n, proj_cap;

    /* Static thread partition of the grains, balanced on pairs; pairs whose
     * second grain belongs to a later thread go to that thread's spill
     * buffer, reduced serially in thread order: no atomics, and results
     * depend on the thread count only, never on scheduling. */
    int nthreads;
    uint32_t *tbegin;      /* nthreads + 1                                    */
    double **spill_fx, **spill_fy;
    uint32_t *spill_len, *spill_cap;
    double *thread_max_overlap;
};

idm_status idm__neighbour_init(idm_world *w);
void idm__neighbour_free(idm_world *w);
/* Re-sort grains by cell and rebuild all lists. */
idm_status idm__neighbour_rebuild(idm_world *w);
size_t idm__neighbour_bytes(const idm_world *w);

/* forces.c: the contact force pass (grain-grain, walls, projectile). */
void idm__forces_compute(idm_world *w);

#endif
