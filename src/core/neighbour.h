/* Internal: neighbour search state shared by neighbour.c and forces.c. */
#ifndef IMPACTDEM_SRC_NEIGHBOUR_H
#define IMPACTDEM_SRC_NEIGHBOUR_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "forces.h"
#include "history.h"
#include "impactdem/world.h"

/* Grains of a slice of the force kernel: 8, one AVX-512 vector (two AVX2
 * ones, 8 scalar lanes: force_kernel.h). */
#define IDM__LANES 8

/* Doubles in a grain's {x, y, vx, vy} record. The ELL holds each
 * neighbour's record offset (IDM__REC j) rather than its index j: the pass
 * then loads a record with no shift per lane (8 integer operations a row,
 * ~2 % of the pass; bench/NOTES.md row 53). A uint32_t offset bounds a
 * world at IDM__MAX_GRAINS grains (world.c refuses more). */
#define IDM__REC 4u
#define IDM__MAX_GRAINS (UINT32_MAX / IDM__REC)
static inline uint32_t idm__rec(uint32_t j) { return IDM__REC * j; }
static inline uint32_t idm__rec_grain(uint32_t offset) { return offset / IDM__REC; }

/* A lone grain: one of the fastest with no neighbour in the lists and, at
 * the build, every other grain, wall and the projectile at least
 * IDM__LONE_MIN_CLEARANCE skins from its surface (its clearance). A pair
 * can close only by the sum of its two grains' displacements, so a lone
 * grain may move its clearance less the largest displacement of any other
 * before the lists must be rebuilt, instead of half a skin: the grains a
 * fast impact throws out of the bed would otherwise rebuild the whole bed
 * every half skin of their flight (bench/NOTES.md, round 12). Its entry in
 * x_ref, y_ref follows it (set to its position after each step), so the
 * bed's half-skin test sees only its last step; where it was built is here.
 *
 * A lone cluster is the same for a few grains that fly together (the
 * splash throws grains out in pairs and small clusters, round 13): at most
 * IDM__CLUSTER_MAX grains each closer than IDM__LONE_MIN_CLEARANCE skins
 * to another of them, the clearance that of its members to everything
 * outside it. Its members'
 * x_ref follow the first member's displacement, so the bed's half-skin
 * test sees their motion relative to each other (which is what closes a
 * pair inside the cluster), and each member has moved at most the first
 * member's displacement given to x_ref plus the bed's largest
 * displacement. */
#define IDM__CLUSTER_MAX 8
typedef struct idm__lone {
    uint32_t i;       /* the first member (of a lone grain, the grain)   */
    int count;        /* members: 1 for a lone grain                     */
    uint32_t member[IDM__CLUSTER_MAX];          /* member[0] = i          */
    double x0[IDM__CLUSTER_MAX], y0[IDM__CLUSTER_MAX]; /* at the build      */
    double clearance; /* m                                               */
    double radius;    /* of the disc about member 0 that holds the members
                       * at the build, m                                  */
    double moved;     /* a bound on any member's distance from its build
                       * position after the last step, m (of a lone
                       * grain, that distance)                            */
    double ax, ay;    /* the first member's displacement last added to
                       * the other members' x_ref, y_ref                  */
} idm__lone;

#define IDM__LONE_MIN_CLEARANCE 2.0
/* rebuilds in place: a mover has moved more than this many skins since its
 * build; the bed is sorted and rebuilt whole every IDM__SORT_EVERY
 * rebuilds, or when more than 1/IDM__MOVERS_WHOLE of the grains moved */
#define IDM__MOVER_FRACTION 0.125
#define IDM__SORT_EVERY 32
#define IDM__MOVERS_WHOLE 8
/* At most this many lone grains, the fastest, and as many lone clusters
 * tried from the fastest grains with a neighbour (find_lone_grains in
 * neighbour.c) */
#define IDM__LONE_MAX 32
#define IDM__LONE_CLUSTER_TRIES 32

struct idm__neighbour {
    double skin;           /* m                                               */
    double cell_w, cell_h; /* cell sides (m), >= 2 r_max + skin               */
    int ncx, ncy;
    size_t cell_cap;
    uint32_t *cell_start;  /* CSR over cells, ncx*ncy + 1                     */
    uint32_t *cell_fill;   /* scratch: insertion cursor per cell              */
    /* per-grain scratch of a rebuild, inside packed_next (point_scratch) */
    uint32_t *cell_of;     /* scratch: cell of each grain                     */
    uint32_t *order;       /* scratch: new index -> old index                 */
    double *tmp;           /* scratch for permutations                        */
    uint32_t *tmp_u;

    /* Half Verlet list in CSR form, pairs (i, nbr[p]) with nbr[p] > i: only
     * during a rebuild (in the scratch, point_scratch), as the input of the
     * full list; afterwards the pairs are those of the ELL rows. */
    uint32_t *start;       /* n + 1                                           */
    uint32_t *nbr;
    uint32_t *nbr_heap;    /* when the pairs outgrow the scratch              */
    size_t pair_cap;
    size_t half_pairs;     /* pairs in the lists                              */
    double *x_ref, *y_ref; /* positions at the last build (of a lone grain:
                            * after the last step)                         */
    double px_ref, py_ref;
    bool valid;
    /* Rebuilds in place (bench/NOTES.md, round 14): when the lists went
     * stale by motion alone, only the grains that moved more than
     * IDM__MOVER_FRACTION skins from their build positions (the movers) get
     * new build positions, and only they and the grains about them new
     * rows; the others keep theirs, the memory order is kept, and every
     * IDM__SORT_EVERY rebuilds (or when too many moved) the whole bed is
     * sorted and rebuilt. The lists are a function of the build positions
     * and the memory order alone (rows in ascending index order, the
     * projectile's cell by cell): a restore makes them again from those. */
    bool whole;            /* the next rebuild must be whole (the world changed,
                            * not only its grains' positions)               */
    int built_n;           /* grains at the last build                        */
    bool in_place_ok;      /* IDM_REBUILD=in_place (the default) or sorted    */
    int since_sort;        /* rebuilds in place since the last sort           */
    uint32_t *deg;         /* each grain's neighbours in the full list (cap)  */
    const uint32_t *cell_list; /* during a rebuild in place: cell_start indexes
                            * this list of grains (NULL: the grains
                            * themselves, sorted by cell)                   */
    uint32_t *stage_heap;  /* rebuild in place: the new rows, in CSR          */
    size_t stage_cap;
    double r_max;          /* largest grain radius at the last build          */
    idm__lone *lone;       /* the lone grains and clusters of the last build */
    int lone_n, lone_cap;
    const uint32_t *restore_leads; /* while a checkpoint is restored: the
                            * grains the saved build took its groups from
                            * (find_lone_grains takes these, in order,
                            * instead of the fastest), restore_nleads    */
    int restore_nleads;
    double *lone_apart;    /* lone_cap^2: [e * lone_cap + f], a lower bound
                            * on the gap between groups e and f at the build */

    /* The same pairs as a full list (each pair under both grains) in sliced
     * ELL layout for the force pass: slices of IDM__LANES consecutive grains,
     * row r of a slice holds the r-th neighbour of each of its grains, so a
     * row is one vector of lanes. Short lanes are padded with the grain
     * itself and a contact distance of 0, which never touches. Each grain
     * sums its own forces (owner computes): no scatter, no atomics, and the
     * result does not depend on the thread count. */
    uint32_t nslices;
    uint32_t *slice_row;   /* nslices + 1: first row of each slice            */
    uint32_t *ell_rec;     /* rows * IDM__LANES neighbour record offsets,
                            * idm__rec(j): packed + ell_rec[q] is j's record */
    double *ell_k;         /* pair stiffness                                  */
    double *ell_rs;        /* contact distance r_i + r_j (0 for padding)      */
    size_t ell_cap;        /* rows allocated                                  */
    uint32_t *degree;      /* scratch: full-list degree / fill cursor, n      */
    double *packed;        /* {x, y, vx, vy} of each grain, 32-byte aligned:
                            * what the force pass reads of the neighbours   */
    double *packed_next;   /* the fused step writes the new records here (the
                            * neighbours still read the old), then swaps    */
    bool packed_fresh;     /* packed matches x, y, vx, vy (and, with
                            * friction, spin matches omega, r)             */
    /* friction (forces.h, history.h): the constants of the pass, the
     * {omega, r} spin records the neighbours read (16 bytes a grain, grain
     * j's at spin + 2 j; double-buffered as the records are) and the
     * contacts' history */
    idm__friction fric;
    double *spin, *spin_next;
    idm__history hist;
    /* friction: a sync closed the kick in x, v, omega for the caller while
     * the records keep the step's state (half-step velocities, the kick
     * pending), which the next call goes on from, so that a sync changes no
     * bit (world.c); the projectile's half-step vx, vy, omega beside them.
     * Cleared by anything that changes the world. */
    bool presync;
    double presync_proj[3];
    bool state_in_records; /* after fused steps: the records are the state and
                            * x, y, vx, vy stale (idm__records_unpack)      */
    uint8_t *proj_slice;   /* fused step: slices holding a projectile contact,
                            * whose fx, fy then carry that force             */
    uint8_t *wall_slice;   /* slices with a grain within a skin of a wall at
                            * the last build: the only ones that can touch
                            * one before the next (a grain moves less than
                            * half a skin), so the only ones tested         */
    uint32_t *tslice;      /* nthreads + 1: slice range of each thread        */
    /* Load balance: thread t's range holds the fraction share[t] of the
     * work (rows x lanes + grains). The shares follow the threads' measured
     * speeds over windows of IDM__BALANCE_PASSES passes, so that a core
     * running slower (a busy hyperthread sibling, a VM's noisy neighbour,
     * an efficiency core) gets less; the bits do not depend on them. */
    double *share;         /* nthreads, summing to 1                          */
    double *busy;          /* nthreads: seconds spent in the window           */
    int balance_passes;    /* passes in the window so far                     */

    /* Projectile's own list: grains within R + r_j + skin of its centre. */
    uint32_t *proj_j;
    double *proj_k;
    int proj_n, proj_cap;

    int kernel;            /* the instance of the grain pass (forces.h)     */
    /* Which roots the AVX-512 pass takes (same bits either way):
     * IDM_ROOTS=hardware|fma|auto; auto times both over the first
     * 2 IDM__ROOT_TRIALS fused passes and keeps the faster. */
    int roots;
    int root_trials;
    double root_best[2]; /* best pass time: [0] hardware, [1] fma */

    int nthreads;
    double *thread_max_overlap;
    double *thread_max_disp2; /* fused step: largest squared displacement   */
    long *thread_nonfinite;   /* fused step: non-finite new positions       */
};

enum { IDM__BALANCE_PASSES = 64, IDM__BALANCE_MAX_THREADS = 256 };
/* A window moves the shares only by more than this (timing noise) */
#define IDM__BALANCE_TOLERANCE 0.01
/* No thread's share falls below this fraction of 1/T, so each keeps work
 * whose speed can be measured */
#define IDM__BALANCE_FLOOR 0.1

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

enum { IDM__ROOTS_AUTO = 0, IDM__ROOTS_HARDWARE = 1, IDM__ROOTS_SOFT = 2, IDM__ROOT_TRIALS = 16 };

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
