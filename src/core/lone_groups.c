/* Lone grains and lone clusters (neighbour.h): the fastest grains, and
 * small groups of grains flying together, far from everything else at a
 * build, which may then move their clearance instead of half a skin
 * before the lists must be rebuilt (bench/NOTES.md, rounds 12 and 13). */
#include "lone_groups.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/fail.h"
#include "impactdem/contact.h"

/* The clearance of member m of group e (see idm__lone) against everything
 * outside the group: the walls, the projectile, the grains of the 5 x 5
 * cells about it, and a bound for every grain beyond them, which lies past
 * the block's edge on a side where the grid has cells beyond it (a cell's
 * grains lie inside it, except that the edge rows and columns also take
 * those beyond the grid, which lie further out still): at least 2 cells -
 * r_i - r_max, 10 skins. (The 3 x 3 block's bound, 1 cell - r_i - r_max,
 * is under 2 skins for most grains.) A grain of the block closer than
 * `need` joins the group instead (its gaps to the members scanned before
 * it were at least `need`, so counting them keeps the clearance a lower
 * bound); false if the group would outgrow IDM__CLUSTER_MAX or the
 * clearance falls short of `need`. */
static bool member_clearance(const idm_world *w, const idm__neighbour *nb, idm__lone *e, int m, double need)
{
    enum { B = 2 }; /* the block's half-width, cells */
    const uint32_t i = e->member[m];
    const double *x = nb->x_ref, *y = nb->y_ref; /* the build positions */
    const double xi = x[i], yi = y[i], ri = w->r[i];
    const double cw = nb->cell_w, ch = nb->cell_h;
    const int cx = idm__cell_x(nb, xi), cy = idm__cell_y(nb, yi);
    /* the cell edges in floating point: a hair of slack for the division of cell_x, cell_y */
    const double beyond = ri + nb->r_max + 1e-9 * (cw + ch);
    double c = fmin(fmin(xi - ri, w->width - xi - ri), yi - ri);
    if (w->proj.active)
        c = fmin(c, hypot(w->proj.x - xi, w->proj.y - yi) - w->proj.r - ri);
    if (cx - B - 1 >= 0)
        c = fmin(c, xi - (cx - B) * cw - beyond);
    if (cx + B + 1 < nb->ncx)
        c = fmin(c, (cx + B + 1) * cw - xi - beyond);
    if (cy - B - 1 >= 0)
        c = fmin(c, yi - (cy - B) * ch - beyond);
    if (cy + B + 1 < nb->ncy)
        c = fmin(c, (cy + B + 1) * ch - yi - beyond);
    for (int uy = cy - B; uy <= cy + B && c >= need; uy++) {
        if (uy < 0 || uy >= nb->ncy)
            continue;
        for (int ux = cx - B; ux <= cx + B; ux++) {
            if (ux < 0 || ux >= nb->ncx)
                continue;
            const int cell = uy * nb->ncx + ux;
            for (uint32_t q = nb->cell_start[cell]; q < nb->cell_start[cell + 1]; q++) {
                const uint32_t j = idm__cell_grain(nb, q);
                /* beyond ri + rj + c a grain neither joins nor lowers c (>= need) */
                const double dx = xi - x[j], dy = yi - y[j], far = ri + w->r[j] + c;
                if (dx * dx + dy * dy >= far * far)
                    continue;
                bool member = false;
                for (int k = 0; k < e->count; k++)
                    member |= e->member[k] == j;
                if (member)
                    continue;
                const double gap = sqrt(dx * dx + dy * dy) - ri - w->r[j];
                if (gap >= need) {
                    c = fmin(c, gap);
                } else if (e->count == IDM__CLUSTER_MAX) {
                    return false;
                } else {
                    e->member[e->count++] = j;
                }
            }
        }
    }
    e->clearance = fmin(e->clearance, c);
    return c >= need;
}

/* Whether the component of grain c in the full list (deg from
 * build_full_list) has at most IDM__CLUSTER_MAX grains: a cheap first
 * test, the list's pairs being a part of a group's (a grain of the bed is
 * refused after a few of its neighbours' rows are read). */
static bool small_in_list(const idm__neighbour *nb, const uint32_t *deg, uint32_t c)
{
    uint32_t member[IDM__CLUSTER_MAX] = {c};
    int count = 1;
    for (int q = 0; q < count; q++) {
        const uint32_t i = member[q], s = i / IDM__LANES, lane = i % IDM__LANES;
        for (uint32_t row = nb->slice_row[s]; row < nb->slice_row[s] + deg[i]; row++) {
            const uint32_t j = idm__rec_grain(nb->ell_rec[(size_t)row * IDM__LANES + lane]);
            bool known = false;
            for (int k = 0; k < count; k++)
                known |= member[k] == j;
            if (known)
                continue;
            if (count == IDM__CLUSTER_MAX)
                return false;
            member[count++] = j;
        }
    }
    return true;
}

/* Grain i of squared speed v2 into fast[0 .. *nf), the nmax fastest kept
 * sorted, slowest last. */
static void keep_fastest(int i, double v2, int nmax, int *fast, double *speed2, int *nf)
{
    if (*nf == nmax && !(v2 > speed2[*nf - 1]))
        return;
    int k = *nf < nmax ? (*nf)++ : *nf - 1;
    for (; k > 0 && speed2[k - 1] < v2; k--) {
        speed2[k] = speed2[k - 1];
        fast[k] = fast[k - 1];
    }
    speed2[k] = v2;
    fast[k] = i;
}

/* The lone grains and clusters of a build. From each of the IDM__LONE_MAX
 * fastest grains without a neighbour in the full list (deg, from
 * build_full_list) and the IDM__LONE_CLUSTER_TRIES fastest with one, the
 * group of grains closer than IDM__LONE_MIN_CLEARANCE skins to it or to
 * each other: lone if it has at most IDM__CLUSTER_MAX grains and that
 * clearance from everything else (a lone grain: a group of one). In a bed
 * there are none; in an impact, the grains thrown out of it, alone, in
 * pairs and in small clusters. Only the fastest can be what forces a
 * rebuild, and a few keep the test of each step cheap: a rain of grains
 * in a preparation has thousands without a neighbour, all falling alike. */
idm_status idm__find_lone_grains(idm_world *w, const uint32_t *deg)
{
    idm__neighbour *nb = w->nb;
    const double need = IDM__LONE_MIN_CLEARANCE * nb->skin;
    enum { CAP = IDM__LONE_MAX + IDM__LONE_CLUSTER_TRIES };
    nb->lone_n = 0;
    if (nb->lone_cap < CAP) {
        idm__lone *l = realloc(nb->lone, CAP * sizeof *l);
        if (l)
            nb->lone = l;
        double *apart = realloc(nb->lone_apart, CAP * CAP * sizeof *apart);
        if (apart)
            nb->lone_apart = apart;
        if (!l || !apart)
            return idm_fail(IDM_ERR_MEMORY, "out of memory for %d lone grains", CAP);
        nb->lone_cap = CAP;
    }
    int fast[CAP], tries;
    if (nb->restore_leads) { /* a checkpoint's: the speeds now are not those of its build */
        tries = nb->restore_nleads < CAP ? nb->restore_nleads : CAP;
        for (int k = 0; k < tries; k++) {
            if (nb->restore_leads[k] >= (uint32_t)w->n)
                return idm_fail(IDM_ERR_FORMAT, "checkpoint: lone group lead %u of %d grains", nb->restore_leads[k],
                                w->n);
            fast[k] = (int)nb->restore_leads[k];
        }
    } else { /* in one pass: the fastest alone, and the fastest with a neighbour */
        int with[IDM__LONE_CLUSTER_TRIES], nf = 0, nw = 0;
        double s_alone[IDM__LONE_MAX], s_with[IDM__LONE_CLUSTER_TRIES];
        for (int i = 0; i < w->n; i++) {
            if (deg[i] >= IDM__CLUSTER_MAX)
                continue;
            const double v2 = w->vx[i] * w->vx[i] + w->vy[i] * w->vy[i];
            if (deg[i] == 0)
                keep_fastest(i, v2, IDM__LONE_MAX, fast, s_alone, &nf);
            else
                keep_fastest(i, v2, IDM__LONE_CLUSTER_TRIES, with, s_with, &nw);
        }
        memcpy(fast + nf, with, (size_t)nw * sizeof *with);
        tries = nf + nw;
    }
    for (int k = 0; k < tries; k++) {
        idm__lone e = {.i = (uint32_t)fast[k], .count = 1, .member = {(uint32_t)fast[k]}, .clearance = INFINITY};
        bool taken = false; /* in a group found from a faster grain */
        for (int q = 0; q < nb->lone_n; q++)
            for (int m = 0; m < nb->lone[q].count; m++)
                taken |= nb->lone[q].member[m] == e.i;
        bool lone = !taken && small_in_list(nb, deg, e.i);
        for (int m = 0; m < e.count && lone; m++) /* e.count grows as the scan meets close grains */
            lone = member_clearance(w, nb, &e, m, need);
        if (!lone)
            continue;
        for (int m = 0; m < e.count; m++) {
            const uint32_t i = e.member[m];
            e.x0[m] = nb->x_ref[i];
            e.y0[m] = nb->y_ref[i];
            e.radius = fmax(e.radius, hypot(e.x0[m] - e.x0[0], e.y0[m] - e.y0[0]) + w->r[i]);
        }
        nb->lone[nb->lone_n++] = e;
    }
    /* the distance of their discs: the groups' own clearances see only the
     * 5 x 5 cells about them, and two groups of the splash are often far
     * apart (a bound for the step's test: bench/NOTES.md round 13) */
    for (int a = 0; a < nb->lone_n; a++)
        for (int b = a + 1; b < nb->lone_n; b++) {
            const idm__lone *e = &nb->lone[a], *f = &nb->lone[b];
            const double dx = e->x0[0] - f->x0[0], dy = e->y0[0] - f->y0[0];
            const double apart = sqrt(dx * dx + dy * dy) - e->radius - f->radius;
            nb->lone_apart[a * nb->lone_cap + b] = nb->lone_apart[b * nb->lone_cap + a] =
                fmax(fmax(e->clearance, f->clearance), apart);
        }
    return IDM_OK;
}

/* Group l's first member is at (x, y): its x_ref there, the other members'
 * at their build positions moved as it has, and that displacement kept. */
static void follow_first_member(idm__neighbour *nb, idm__lone *l, double x, double y)
{
    const double dx = x - l->x0[0], dy = y - l->y0[0];
    nb->x_ref[l->i] = x;
    nb->y_ref[l->i] = y;
    for (int m = 1; m < l->count; m++) {
        nb->x_ref[l->member[m]] = l->x0[m] + dx;
        nb->y_ref[l->member[m]] = l->y0[m] + dy;
    }
    l->ax = dx;
    l->ay = dy;
}

bool idm__lone_grains_hold(idm__neighbour *nb, double gd, double pd)
{
    if (nb->lone_n == 0)
        return true;
    const double *rec = nb->packed;
    double first = 0.0, second = 0.0;
    int top = -1;
    for (int k = 0; k < nb->lone_n; k++) {
        idm__lone *l = &nb->lone[k];
        const double x = rec[4 * (size_t)l->i], y = rec[4 * (size_t)l->i + 1];
        const double dx = x - l->x0[0], dy = y - l->y0[0];
        const double moved = sqrt(dx * dx + dy * dy);
        /* a member's x_ref was its build position plus (ax, ay), and gd
         * bounds its distance from that */
        l->moved = l->count == 1 ? moved : fmax(moved, sqrt(l->ax * l->ax + l->ay * l->ay) + gd);
        follow_first_member(nb, l, x, y);
        if (l->moved > first) {
            second = first;
            first = l->moved;
            top = k;
        } else if (l->moved > second) {
            second = l->moved;
        }
    }
    /* a pair closes by at most the sum of its two grains' displacements;
     * with the projectile, by this grain's and the projectile's. Two lone
     * grains (or clusters) e, f were at least max(c_e, c_f) apart, and at
     * least the distance of their discs (lone_apart): where the quick test
     * against the largest other fails, each other is tried. */
    const double others = fmax(gd, pd);
    bool hold = true;
    for (int k = 0; k < nb->lone_n && hold; k++) {
        const idm__lone *e = &nb->lone[k];
        if (e->moved + fmax(others, k == top ? second : first) < e->clearance)
            continue;
        hold = e->moved + others < e->clearance; /* false for NaN */
        const double *apart = nb->lone_apart + (size_t)k * nb->lone_cap;
        for (int q = 0; q < nb->lone_n && hold; q++)
            hold = q == k || e->moved + nb->lone[q].moved < apart[q];
    }
    return hold;
}

/* The lone groups' members' build positions into x, y (x_ref holds where
 * they follow the first member to). */
void idm__put_lone_build_positions(const idm__neighbour *nb, double *x, double *y)
{
    for (int k = 0; k < nb->lone_n; k++)
        for (int m = 0; m < nb->lone[k].count; m++) {
            x[nb->lone[k].member[m]] = nb->lone[k].x0[m];
            y[nb->lone[k].member[m]] = nb->lone[k].y0[m];
        }
}

void idm__reference_positions(const idm_world *w, double *x, double *y)
{
    const idm__neighbour *nb = w->nb;
    memcpy(x, nb->x_ref, (size_t)w->n * sizeof *x);
    memcpy(y, nb->y_ref, (size_t)w->n * sizeof *y);
    idm__put_lone_build_positions(nb, x, y);
}

int idm__lone_leads(const idm__neighbour *nb, uint32_t *leads, int max)
{
    for (int k = 0; k < nb->lone_n && k < max; k++)
        leads[k] = nb->lone[k].i;
    return nb->lone_n;
}

void idm__lone_grains_follow(idm_world *w)
{
    idm__neighbour *nb = w->nb;
    for (int k = 0; k < nb->lone_n; k++) {
        idm__lone *l = &nb->lone[k];
        follow_first_member(nb, l, w->x[l->i], w->y[l->i]);
    }
}
