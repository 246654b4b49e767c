/* Neighbour search: cell grid by counting sort, grains re-sorted by cell,
 * half Verlet list with a skin (CSR, 32-bit indices), and the projectile's
 * own candidate list.
 *
 * Cells are sized for grains only (2 r_max + skin); the projectile never
 * enters the grid. Its candidates are found by scanning the cells under its
 * bounding box at each rebuild, so its cost is O(cells it covers), not O(N),
 * and a projectile 100 times larger than a grain changes nothing else.
 *
 * Grains are sorted row by row (x fastest), so a grain's neighbours are a
 * few hundred entries away in memory at most, and the half stencil (own cell,
 * right, and the three cells of the row above) only ever yields j > i.
 * Rows above the tallest expected grain are clamped into the top row: a
 * grain thrown very high then costs a few extra candidate checks, never a
 * wrong answer.
 */
#include "neighbour.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/fail.h"
#include "impactdem/contact.h"

/* C11 aligned_alloc wants the size to be a multiple of the alignment */
static void *alloc_64(size_t bytes)
{
    return aligned_alloc(64, (bytes + 63) / 64 * 64);
}

static void *grow(void *p, size_t *cap, size_t need, size_t elem, bool *fail)
{
    if (need <= *cap)
        return p;
    size_t n = *cap ? *cap : 64;
    while (n < need)
        n *= 2;
    void *q = realloc(p, n * elem);
    if (!q) {
        *fail = true;
        return p;
    }
    *cap = n;
    return q;
}

const char *idm__roots_name(const idm__neighbour *nb)
{
    return nb->roots == IDM__ROOTS_SOFT ? "fma" : nb->roots == IDM__ROOTS_HARDWARE ? "hardware" : "auto";
}

idm_status idm__neighbour_init(idm_world *w)
{
    idm__neighbour *nb = calloc(1, sizeof *nb);
    if (!nb)
        return idm_fail(IDM_ERR_MEMORY, "out of memory allocating the neighbour search");
    w->nb = nb;
    const idm_roots roots = w->params.integration.roots;
    if (roots != IDM_ROOTS_AUTO && roots != IDM_ROOTS_HARDWARE && roots != IDM_ROOTS_FMA)
        return idm_fail(IDM_ERR_CONFIG, "integration.roots = %d: expected auto (0), hardware (1) or fma (2)", (int)roots);
    nb->roots = roots == IDM_ROOTS_FMA ? IDM__ROOTS_SOFT : roots == IDM_ROOTS_HARDWARE ? IDM__ROOTS_HARDWARE
                                                                                       : IDM__ROOTS_AUTO;
    nb->skin = w->params.integration.skin * w->params.material.grain_diameter;
    size_t cap = (size_t)w->capacity > 0 ? (size_t)w->capacity : 1;
    nb->x_ref = malloc(cap * sizeof *nb->x_ref);
    nb->deg = calloc(cap, sizeof *nb->deg);
    nb->whole = true;
    nb->y_ref = malloc(cap * sizeof *nb->y_ref);
    nb->nthreads = w->threads;
    nb->packed = alloc_64(cap * 4 * sizeof(double));
    nb->packed_next = alloc_64(cap * 4 * sizeof(double));
    nb->proj_slice = calloc(cap / IDM__LANES + 2, 1);
    nb->wall_slice = calloc(cap / IDM__LANES + 2, 1);
    nb->thread_max_disp2 = calloc((size_t)nb->nthreads, sizeof *nb->thread_max_disp2);
    nb->thread_nonfinite = calloc((size_t)nb->nthreads, sizeof *nb->thread_nonfinite);
    nb->slice_row = malloc((cap / IDM__LANES + 2) * sizeof *nb->slice_row);
    nb->tslice = calloc((size_t)nb->nthreads + 1, sizeof *nb->tslice);
    nb->share = malloc((size_t)nb->nthreads * sizeof *nb->share);
    nb->busy = calloc((size_t)nb->nthreads, sizeof *nb->busy);
    for (int t = 0; nb->share && t < nb->nthreads; t++)
        nb->share[t] = 1.0 / nb->nthreads;
    nb->thread_max_overlap = calloc((size_t)nb->nthreads, sizeof *nb->thread_max_overlap);
    if (!nb->x_ref || !nb->y_ref || !nb->deg ||
        !nb->packed || !nb->packed_next || !nb->proj_slice || !nb->wall_slice || !nb->slice_row || !nb->tslice ||
        !nb->share || !nb->busy ||
        !nb->thread_max_overlap || !nb->thread_max_disp2 || !nb->thread_nonfinite)
        return idm_fail(IDM_ERR_MEMORY, "out of memory allocating the neighbour search for %d grains", w->capacity);
    nb->fric = idm__friction_of(w);
    if (nb->fric.model != IDM__TANGENTIAL_NONE) {
        nb->hist.on = true;
        nb->hist.rolling = nb->fric.rolling;
        nb->spin = alloc_64(cap * 2 * sizeof(double));
        nb->spin_next = alloc_64(cap * 2 * sizeof(double));
        if (!nb->spin || !nb->spin_next)
            return idm_fail(IDM_ERR_MEMORY, "out of memory for the spin records of %d grains", w->capacity);
        idm_status st = idm__history_init(w);
        if (st != IDM_OK)
            return st;
    }
    return IDM_OK;
}

void idm__neighbour_forget_projectile(idm_world *w)
{
    idm__neighbour *nb = w->nb;
    nb->proj_n = 0; /* a new body: its contacts start afresh */
    for (int c = 0; c < 3; c++)
        nb->hist.proj_wall[c] = nb->hist.proj_wall_roll[c] = 0.0;
}

void idm__neighbour_free(idm_world *w)
{
    idm__neighbour *nb = w->nb;
    if (!nb)
        return;
    free(nb->cell_start);
    free(nb->cell_fill);
    free(nb->nbr_heap);
    free(nb->x_ref);
    free(nb->y_ref);
    free(nb->deg);
    free(nb->stage_heap);
    free(nb->proj_j);
    free(nb->proj_k);
    free(nb->packed);
    free(nb->packed_next);
    free(nb->proj_slice);
    free(nb->wall_slice);
    free(nb->thread_max_disp2);
    free(nb->thread_nonfinite);
    free(nb->slice_row);
    free(nb->tslice);
    free(nb->share);
    free(nb->busy);
    free(nb->ell_rec);
    free(nb->ell_k);
    free(nb->ell_rs);
    free(nb->thread_max_overlap);
    free(nb->lone);
    free(nb->lone_apart);
    free(nb->spin);
    free(nb->spin_next);
    idm__history_free(&nb->hist);
    free(nb);
    w->nb = NULL;
}

size_t idm__neighbour_bytes(const idm_world *w)
{
    const idm__neighbour *nb = w->nb;
    size_t cap = (size_t)w->capacity;
    size_t b = cap * (sizeof(double) * 2 + sizeof(uint32_t)); /* x_ref, y_ref, deg */
    b += nb->stage_cap * sizeof(uint32_t);
    b += nb->cell_cap * 2 * sizeof(uint32_t);
    b += nb->pair_cap * sizeof(uint32_t);
    b += (size_t)nb->proj_cap * (sizeof(uint32_t) + sizeof(double));
    b += (size_t)nb->lone_cap * (sizeof *nb->lone + (size_t)nb->lone_cap * sizeof *nb->lone_apart);
    b += (cap / IDM__LANES + 2) * sizeof(uint32_t);
    b += nb->ell_cap * IDM__LANES * (sizeof(uint32_t) + 2 * sizeof(double));
    b += cap * 2 * 4 * sizeof(double) + 2 * (cap / IDM__LANES + 2); /* records, old and new; projectile and wall slices */
    if (nb->spin)
        b += cap * 2 * 2 * sizeof(double); /* spin records, old and new */
    return b + idm__history_bytes(w);
}

static void permute_double(double *restrict a, const uint32_t *restrict order, double *restrict tmp, int n)
{
    for (int k = 0; k < n; k++)
        tmp[k] = a[order[k]];
    memcpy(a, tmp, (size_t)n * sizeof *a);
}

/* The half-list candidates of grain i: returns their count and writes the
 * first fill_cap of them to fill (none if fill is NULL). An AVX-512 test of
 * 8 candidates at once with a compress of the hits measured no faster (the
 * scan waits on memory, not on arithmetic: bench/NOTES.md, round 11). */
static inline uint32_t scan_grain(const idm_world *w, const idm__neighbour *nb, int i, uint32_t *fill,
                                  uint32_t fill_cap)
{
    const double *x = w->x, *y = w->y, *r = w->r;
    const double xi = x[i], yi = y[i], ri = r[i], skin = nb->skin;
    const int cx = idm__cell_x(nb, xi), cy = idm__cell_y(nb, yi);
    uint32_t count = 0, found[257]; /* found[256]: where candidates past the limit go */
    /* half stencil: own cell (j > i), right, then the row above */
    static const int DX[5] = {0, 1, -1, 0, 1};
    static const int DY[5] = {0, 0, 1, 1, 1};
    for (int s = 0; s < 5; s++) {
        int ux = cx + DX[s], uy = cy + DY[s];
        if (ux < 0 || ux >= nb->ncx || uy >= nb->ncy)
            continue;
        int c = uy * nb->ncx + ux;
        uint32_t j0 = nb->cell_start[c], j1 = nb->cell_start[c + 1];
        if (s == 0)
            j0 = (uint32_t)i + 1;
        /* branch-free: about a third of the candidates are kept, at random */
        for (uint32_t j = j0; j < j1; j++) {
            double dx = xi - x[j], dy = yi - y[j], cut = ri + r[j] + skin;
            found[count < 256 ? count : 256] = j;
            count += dx * dx + dy * dy < cut * cut;
        }
    }
    /* more than 256 is refused by build_full_list before the list is used */
    if (fill) {
        uint32_t keep = count < 256 ? count : 256;
        memcpy(fill, found, (keep < fill_cap ? keep : fill_cap) * sizeof *fill);
    }
    return count;
}

static idm_status build_projectile_list(idm_world *w, double k_ref, double r_ref)
{
    idm__neighbour *nb = w->nb;
    nb->proj_n = 0;
    if (!w->proj.active)
        return IDM_OK;
    const idm_projectile *p = &w->proj;
    double reach = p->r + 0.5 * (nb->cell_w < nb->cell_h ? nb->cell_w : nb->cell_h) + nb->skin;
    int x0 = idm__cell_x(nb, p->x - reach), x1 = idm__cell_x(nb, p->x + reach);
    int y0 = idm__cell_y(nb, p->y - reach), y1 = idm__cell_y(nb, p->y + reach);
    for (int cy = y0; cy <= y1; cy++) {
        for (int cx = x0; cx <= x1; cx++) {
            int c = cy * nb->ncx + cx;
            for (uint32_t q = nb->cell_start[c]; q < nb->cell_start[c + 1]; q++) {
                const uint32_t j = idm__cell_grain(nb, q);
                double dx = p->x - nb->x_ref[j], dy = p->y - nb->y_ref[j], cut = p->r + w->r[j] + nb->skin;
                if (dx * dx + dy * dy >= cut * cut)
                    continue;
                if (nb->proj_n == nb->proj_cap) {
                    int cap = nb->proj_cap ? 2 * nb->proj_cap : 256;
                    uint32_t *pj = realloc(nb->proj_j, (size_t)cap * sizeof *pj);
                    if (!pj)
                        return idm_fail(IDM_ERR_MEMORY, "out of memory in the projectile neighbour list");
                    nb->proj_j = pj;
                    double *pk = realloc(nb->proj_k, (size_t)cap * sizeof *pk);
                    if (!pk)
                        return idm_fail(IDM_ERR_MEMORY, "out of memory in the projectile neighbour list");
                    nb->proj_k = pk;
                    if (nb->hist.on) {
                        double *ph = realloc(nb->hist.proj, (size_t)cap * sizeof *ph);
                        if (ph)
                            nb->hist.proj = ph;
                        double *pr = realloc(nb->hist.proj_roll, (size_t)cap * sizeof *pr);
                        if (pr)
                            nb->hist.proj_roll = pr;
                        if (!ph || !pr)
                            return idm_fail(IDM_ERR_MEMORY, "out of memory in the projectile neighbour list");
                    }
                    nb->proj_cap = cap;
                }
                nb->proj_j[nb->proj_n] = j;
                nb->proj_k[nb->proj_n] = idm_pair_stiffness(k_ref, r_ref, w->params.contact.stiffness, p->r, w->r[j]);
                nb->proj_n++;
            }
        }
    }
    nb->px_ref = p->x;
    nb->py_ref = p->y;
    return IDM_OK;
}

/* The slices that may meet a wall before the next build: a grain within a
 * skin of one at its build position. */
static void mark_wall_slices(idm_world *w)
{
    idm__neighbour *nb = w->nb;
    const uint32_t n = (uint32_t)w->n;
    const double *r = w->r, margin = nb->skin, right = w->width - nb->skin;
    for (uint32_t s = 0; s < nb->nslices; s++) {
        uint8_t near = 0;
        for (uint32_t i = s * IDM__LANES; i < n && i < (s + 1) * IDM__LANES; i++)
            near |= nb->x_ref[i] - r[i] < margin || nb->x_ref[i] + r[i] > right || nb->y_ref[i] - r[i] < margin;
        nb->wall_slice[s] = near;
    }
}

/* Room for `rows` ELL rows, the first `keep` rows kept. */
static idm_status ell_reserve(idm__neighbour *nb, size_t rows, size_t keep)
{
    if (rows <= nb->ell_cap)
        return IDM_OK;
    size_t cap = rows + rows / 16 + 16; /* the list grows by a few % in an impact */
    /* rows are one vector each: 64-byte aligned */
    uint32_t *erec = alloc_64(cap * IDM__LANES * sizeof *erec);
    double *ek = alloc_64(cap * IDM__LANES * sizeof *ek), *ers = alloc_64(cap * IDM__LANES * sizeof *ers);
    if (!erec || !ek || !ers) {
        free(erec);
        free(ek);
        free(ers);
        return idm_fail(IDM_ERR_MEMORY, "out of memory for the neighbour list (%zu rows)", rows);
    }
    idm__history *h = &nb->hist;
    double *hs = NULL, *hr = NULL;
    if (h->on) { /* the contacts' history, slot for slot */
        hs = alloc_64(cap * IDM__LANES * sizeof *hs);
        hr = h->rolling ? alloc_64(cap * IDM__LANES * sizeof *hr) : NULL;
        if (!hs || (h->rolling && !hr)) {
            free(erec);
            free(ek);
            free(ers);
            free(hs);
            free(hr);
            return idm_fail(IDM_ERR_MEMORY, "out of memory for the contacts' history (%zu rows)", rows);
        }
    }
    if (keep) {
        memcpy(erec, nb->ell_rec, keep * IDM__LANES * sizeof *erec);
        memcpy(ek, nb->ell_k, keep * IDM__LANES * sizeof *ek);
        memcpy(ers, nb->ell_rs, keep * IDM__LANES * sizeof *ers);
        if (hs)
            memcpy(hs, h->slot, keep * IDM__LANES * sizeof *hs);
        if (hr)
            memcpy(hr, h->slot_roll, keep * IDM__LANES * sizeof *hr);
    }
    free(nb->ell_rec);
    free(nb->ell_k);
    free(nb->ell_rs);
    nb->ell_rec = erec;
    nb->ell_k = ek;
    nb->ell_rs = ers;
    if (h->on) {
        free(h->slot);
        free(h->slot_roll);
        h->slot = hs;
        h->slot_roll = hr;
    }
    nb->ell_cap = cap;
    return IDM_OK;
}

/* Slot c of the ELL: padding for grain i (or, for a dead lane, the slice's
 * first) */
static inline void ell_pad(idm__neighbour *nb, size_t c, uint32_t i)
{
    nb->ell_rec[c] = idm__rec(i);
    nb->ell_k[c] = 0.0;
    nb->ell_rs[c] = 0.0;
    if (nb->hist.on) {
        nb->hist.slot[c] = 0.0;
        if (nb->hist.rolling)
            nb->hist.slot_roll[c] = 0.0;
    }
}

/* The full list in sliced ELL layout, from the half list. A grain's
 * neighbours are listed in a fixed order (earlier grains ascending, then its
 * own half list; contacts_first then puts the touching ones first), so the
 * force sum on each grain is the same for any thread count. */
static idm_status build_full_list(idm_world *w, double k_ref, double r_ref, idm_stiffness_model model)
{
    idm__neighbour *nb = w->nb;
    const uint32_t n = (uint32_t)w->n;
    const uint32_t *start = nb->start, *nbr = nb->nbr;
    uint32_t *deg = nb->degree;
    for (uint32_t i = 0; i < n; i++)
        deg[i] = start[i + 1] - start[i];
    for (uint32_t p = 0; p < start[n]; p++)
        deg[nbr[p]]++;
    /* disks of 0.8-1.2 d_g have ~15 candidates at most */
    for (uint32_t i = 0; i < n; i++)
        if (deg[i] > 256)
            return idm_fail(IDM_ERR_UNSTABLE, "grain %u has %u neighbours: grains are piled onto each other "
                            "(corrupt state or a time step far too large)", w->id[i], deg[i]);
    const uint32_t ns = (n + IDM__LANES - 1) / IDM__LANES;
    nb->nslices = ns;
    nb->slice_row[0] = 0;
    for (uint32_t s = 0; s < ns; s++) {
        uint32_t len = 0;
        for (uint32_t i = s * IDM__LANES; i < n && i < (s + 1) * IDM__LANES; i++)
            len = deg[i] > len ? deg[i] : len;
        nb->slice_row[s + 1] = nb->slice_row[s] + len;
    }
    idm_status st = ell_reserve(nb, nb->slice_row[ns], 0);
    if (st != IDM_OK)
        return st;
    const double *r = w->r;
    memset(deg, 0, n * sizeof *deg); /* now the fill cursor */
    for (uint32_t i = 0; i < n; i++) {
        for (uint32_t p = start[i]; p < start[i + 1]; p++) {
            const uint32_t j = nbr[p];
            const double rs = r[i] + r[j], k = idm_pair_stiffness(k_ref, r_ref, model, r[i], r[j]);
            size_t ci = (size_t)(nb->slice_row[i / IDM__LANES] + deg[i]++) * IDM__LANES + i % IDM__LANES;
            size_t cj = (size_t)(nb->slice_row[j / IDM__LANES] + deg[j]++) * IDM__LANES + j % IDM__LANES;
            nb->ell_rec[ci] = idm__rec(j);
            nb->ell_k[ci] = k;
            nb->ell_rs[ci] = rs;
            nb->ell_rec[cj] = idm__rec(i);
            nb->ell_k[cj] = k;
            nb->ell_rs[cj] = rs;
        }
    }
    /* the histories: rebuild_sorted puts the kept ones back (history.c) */
    /* then the padding, below each lane's last neighbour (about a seventh of
     * the slots): the lane points at its own grain (the last slice's empty
     * lanes at the slice's first), contact distance 0, which never touches */
    for (uint32_t s = 0; s < ns; s++)
        for (uint32_t l = 0; l < IDM__LANES; l++) {
            const uint32_t i = s * IDM__LANES + l, used = i < n ? deg[i] : 0;
            for (uint32_t row = nb->slice_row[s] + used; row < nb->slice_row[s + 1]; row++)
                ell_pad(nb, (size_t)row * IDM__LANES + l, i < n ? i : s * IDM__LANES);
        }
    memcpy(nb->deg, deg, n * sizeof *deg);
    mark_wall_slices(w);
    idm__balance_partition(nb, n);
    return IDM_OK;
}

/* Each grain's neighbours that touch it at the build positions moved to the
 * front of its rows, the others after them, each group in its order: the
 * rows past a slice's last contact then miss in every lane, and the pass
 * skips their law (force_kernel.h), most of a frictional row's work. With
 * mark, the marked grains' rows only (the others' neighbours did not move
 * since theirs were ordered). Their histories move with them. */
static void contacts_first(idm_world *w, const uint8_t *mark)
{
    idm__neighbour *nb = w->nb;
    idm__history *h = &nb->hist;
    const uint32_t n = (uint32_t)w->n;
    const double *x = nb->x_ref, *y = nb->y_ref;
    for (uint32_t i = 0; i < n; i++) {
        if (mark && !mark[i])
            continue;
        const uint32_t s = i / IDM__LANES, l = i % IDM__LANES, deg = nb->deg[i];
        const size_t base = (size_t)nb->slice_row[s] * IDM__LANES + l;
        uint32_t rec[256];
        double k[256], rs[256], xi[256], xr[256];
        uint32_t put = 0;
        for (int pass = 0; pass < 2; pass++)
            for (uint32_t q = 0; q < deg; q++) {
                const size_t c = base + (size_t)q * IDM__LANES;
                const uint32_t j = idm__rec_grain(nb->ell_rec[c]);
                const double dx = x[i] - x[j], dy = y[i] - y[j], r = nb->ell_rs[c];
                if ((dx * dx + dy * dy < r * r) != (pass == 0))
                    continue;
                rec[put] = nb->ell_rec[c];
                k[put] = nb->ell_k[c];
                rs[put] = r;
                xi[put] = h->on ? h->slot[c] : 0.0;
                xr[put++] = h->on && h->rolling ? h->slot_roll[c] : 0.0;
            }
        for (uint32_t q = 0; q < deg; q++) {
            const size_t c = base + (size_t)q * IDM__LANES;
            nb->ell_rec[c] = rec[q];
            nb->ell_k[c] = k[q];
            nb->ell_rs[c] = rs[q];
            if (h->on)
                h->slot[c] = xi[q];
            if (h->on && h->rolling)
                h->slot_roll[c] = xr[q];
        }
    }
}

/* The rebuild's scratch lives in the two record buffers, which hold
 * nothing the rebuild needs (the records are remade after it from x, y,
 * vx, vy), so it costs no memory of its own: in packed_next the
 * permutation scratch and the half list's offsets (28 of its 32 bytes per
 * grain), in packed the half list itself (8 pairs per grain fit; the
 * heap if ever more). Set at each rebuild: the buffers swap. */
static void point_scratch(idm__neighbour *nb, size_t cap)
{
    nb->tmp = nb->packed_next;
    uint32_t *u = (uint32_t *)(nb->packed_next + cap);
    nb->order = u;
    nb->cell_of = u + cap;
    nb->tmp_u = u + 2 * cap;
    nb->degree = u + 3 * cap;
    nb->start = u + 4 * cap; /* cap + 1 of the 2 cap left */
}

/* The cell grid for grains at heights y: cells of 2 r_max + skin (at
 * least a cutoff, so a pair within one lies in neighbouring cells), rows
 * up to the highest grain, capped so the grid stays O(N). */
static idm_status set_grid(idm_world *w, const double *y)
{
    idm__neighbour *nb = w->nb;
    const int n = w->n;
    double rmax = 0.5 * w->params.material.grain_diameter, ymax = 0.0;
    for (int i = 0; i < n; i++) {
        if (w->r[i] > rmax) rmax = w->r[i];
        if (y[i] > ymax) ymax = y[i];
    }
    nb->r_max = rmax;
    double cell = 2.0 * rmax + nb->skin;
    nb->ncx = (int)(w->width / cell);
    if (nb->ncx < 1) nb->ncx = 1;
    nb->cell_w = w->width / nb->ncx;
    nb->cell_h = cell;
    /* rows up to the highest grain, capped so the grid stays O(N) */
    long max_rows = 4L * n / nb->ncx + (long)(w->box_height / cell) + 16;
    long rows = (long)(ymax / cell) + 2;
    nb->ncy = (int)(rows < max_rows ? rows : max_rows);
    size_t ncells = (size_t)nb->ncx * (size_t)nb->ncy;
    if (ncells + 1 > nb->cell_cap) {
        uint32_t *cs = realloc(nb->cell_start, (ncells + 1) * sizeof *cs);
        if (!cs)
            return idm_fail(IDM_ERR_MEMORY, "out of memory for %zu cells", ncells);
        nb->cell_start = cs;
        uint32_t *cf = realloc(nb->cell_fill, (ncells + 1) * sizeof *cf);
        if (!cf)
            return idm_fail(IDM_ERR_MEMORY, "out of memory for %zu cells", ncells);
        nb->cell_fill = cf;
        nb->cell_cap = ncells + 1;
    }

    return IDM_OK;
}

/* Grains by cell of their (x, y), a stable counting sort: cell_start, and
 * list[k] the k-th grain in cell order. */
static void bin_grains(idm__neighbour *nb, int n, const double *x, const double *y, uint32_t *list)
{
    const size_t ncells = (size_t)nb->ncx * (size_t)nb->ncy;
    memset(nb->cell_start, 0, (ncells + 1) * sizeof *nb->cell_start);
    for (int i = 0; i < n; i++) {
        uint32_t c = (uint32_t)(idm__cell_y(nb, y[i]) * nb->ncx + idm__cell_x(nb, x[i]));
        nb->cell_of[i] = c;
        nb->cell_start[c + 1]++;
    }
    for (size_t c = 0; c < ncells; c++)
        nb->cell_start[c + 1] += nb->cell_start[c];
    /* stable placement keeps the order within a cell deterministic */
    memcpy(nb->cell_fill, nb->cell_start, ncells * sizeof(uint32_t));
    for (int i = 0; i < n; i++)
        list[nb->cell_fill[nb->cell_of[i]]++] = (uint32_t)i;
}

/* Re-sort the grains by cell and build every list afresh at the present
 * positions, which become the build positions. */
static idm_status rebuild_sorted(idm_world *w)
{
    idm__neighbour *nb = w->nb;
    const int n = w->n;
    idm_status kept = idm__history_keep_rows(w); /* under the present indices, before the sort */
    if (kept != IDM_OK)
        return kept;
    point_scratch(nb, (size_t)(w->capacity > 0 ? w->capacity : 1));
    nb->lone_n = 0; /* their indices are those of the old order */
    nb->cell_list = NULL;
    const double k_ref = idm_engine_k_ref(&w->params) * w->k_scale;
    const double r_ref = w->params.material.grain_diameter / 4.0;
    const idm_stiffness_model model = w->params.contact.stiffness;
    idm_status st = set_grid(w, w->y);
    if (st != IDM_OK)
        return st;
    bin_grains(nb, n, w->x, w->y, nb->order);
    nb->packed_fresh = false;
    permute_double(w->x, nb->order, nb->tmp, n);
    permute_double(w->y, nb->order, nb->tmp, n);
    permute_double(w->vx, nb->order, nb->tmp, n);
    permute_double(w->vy, nb->order, nb->tmp, n);
    permute_double(w->fx, nb->order, nb->tmp, n);
    permute_double(w->fy, nb->order, nb->tmp, n);
    permute_double(w->r, nb->order, nb->tmp, n);
    permute_double(w->inv_m, nb->order, nb->tmp, n);
    if (w->omega) {
        permute_double(w->theta, nb->order, nb->tmp, n);
        permute_double(w->omega, nb->order, nb->tmp, n);
        permute_double(w->torque, nb->order, nb->tmp, n);
        permute_double(w->inv_inertia, nb->order, nb->tmp, n);
        for (int c = 0; c < 3; c++) {
            permute_double(nb->hist.wall[c], nb->order, nb->tmp, n);
            if (nb->hist.rolling)
                permute_double(nb->hist.wall_roll[c], nb->order, nb->tmp, n);
        }
    }
    for (int k = 0; k < n; k++)
        nb->tmp_u[k] = w->id[nb->order[k]];
    memcpy(w->id, nb->tmp_u, (size_t)n * sizeof *w->id);

    /* half list in one scan (parallel over grains): each grain's first
     * STAGE candidates at a stride of STAGE in the records buffer (32 bytes
     * a grain: 8 indices; in a bed a grain has ~2.5, at most ~6), packed
     * into CSR in place after the prefix sum. Only if some grain has more
     * are all scanned again, straight into the list (the old way). */
    enum { STAGE = 8 };
    uint32_t *start = nb->start, *stage = (uint32_t *)nb->packed;
    start[0] = 0;
#pragma omp parallel for schedule(static) num_threads(w->threads)
    for (int i = 0; i < n; i++)
        start[i + 1] = scan_grain(w, nb, i, stage + (size_t)STAGE * (size_t)i, STAGE);
    bool staged = true;
    for (int i = 0; i < n; i++) {
        staged &= start[i + 1] <= STAGE;
        start[i + 1] += start[i];
    }
    if (staged) { /* start[i] <= STAGE i: each move goes down, over what is already read */
        nb->nbr = stage;
        for (int i = 1; i < n; i++) {
            const uint32_t *from = stage + (size_t)STAGE * (size_t)i;
            uint32_t *to = stage + start[i];
            for (uint32_t k = 0; k < start[i + 1] - start[i]; k++) /* to[k] <= from[k]: ascending is safe */
                to[k] = from[k];
        }
    } else {
        const size_t gcap = (size_t)(w->capacity > 0 ? w->capacity : 1);
        if (start[n] <= (size_t)STAGE * gcap) { /* the records buffer holds STAGE indices a grain */
            nb->nbr = stage;
        } else {
            bool fail = false;
            size_t cap = nb->pair_cap;
            nb->nbr_heap = grow(nb->nbr_heap, &cap, start[n], sizeof *nb->nbr_heap, &fail);
            if (fail)
                return idm_fail(IDM_ERR_MEMORY, "out of memory for %u neighbour pairs", start[n]);
            nb->pair_cap = cap;
            nb->nbr = nb->nbr_heap;
        }
#pragma omp parallel for schedule(static) num_threads(w->threads)
        for (int i = 0; i < n; i++)
            scan_grain(w, nb, i, nb->nbr + start[i], 256);
    }
    nb->half_pairs = start[n];

    memcpy(nb->x_ref, w->x, (size_t)n * sizeof *w->x);
    memcpy(nb->y_ref, w->y, (size_t)n * sizeof *w->y);
    st = build_projectile_list(w, k_ref, r_ref);
    if (st != IDM_OK)
        return st;
    st = build_full_list(w, k_ref, r_ref, model);
    if (st == IDM_OK) {
        contacts_first(w, NULL);
        idm__history_restore_rows(w, nb->order);
        st = idm__find_lone_grains(w, nb->deg);
    }
    if (st != IDM_OK)
        return st;
    nb->since_sort = 0;
    return IDM_OK;
}

/* The neighbours of grain i at the build positions, from all sides, in
 * ascending index order: what the sorted build gives each grain (its
 * earlier neighbours, then its half list, which the row-major cells order
 * ascending too), with the same test. Writes at most 256 to out; returns
 * the count. */
static uint32_t scan_around(const idm_world *w, const idm__neighbour *nb, uint32_t i, uint32_t out[256])
{
    const double *x = nb->x_ref, *y = nb->y_ref, *r = w->r;
    const double xi = x[i], yi = y[i], ri = r[i], skin = nb->skin;
    const int cx = idm__cell_x(nb, xi), cy = idm__cell_y(nb, yi);
    uint32_t count = 0;
    for (int uy = cy - 1; uy <= cy + 1; uy++) {
        if (uy < 0 || uy >= nb->ncy)
            continue;
        for (int ux = cx - 1; ux <= cx + 1; ux++) {
            if (ux < 0 || ux >= nb->ncx)
                continue;
            const int c = uy * nb->ncx + ux;
            for (uint32_t q = nb->cell_start[c]; q < nb->cell_start[c + 1]; q++) {
                const uint32_t j = idm__cell_grain(nb, q);
                const double dx = xi - x[j], dy = yi - y[j], cut = ri + r[j] + skin;
                if (j == i || !(dx * dx + dy * dy < cut * cut))
                    continue;
                if (count < 256) { /* insertion: ascending */
                    uint32_t k = count;
                    for (; k > 0 && out[k - 1] > j; k--)
                        out[k] = out[k - 1];
                    out[k] = j;
                }
                count++;
            }
        }
    }
    return count;
}

/* The rows of the marked grains (mark[i] != 0) made again at the build
 * positions, the others' kept. With `all`, every grain and a fresh layout;
 * otherwise a slice keeps its rows and grows where a marked grain needs
 * more (the slices after it move down; padding rows do not change a force). */
static idm_status rewrite_rows(idm_world *w, const uint8_t *mark, bool all)
{
    idm__neighbour *nb = w->nb;
    const uint32_t n = (uint32_t)w->n, ns = (n + IDM__LANES - 1) / IDM__LANES;
    const double k_ref = idm_engine_k_ref(&w->params) * w->k_scale;
    const double r_ref = w->params.material.grain_diameter / 4.0;
    const idm_stiffness_model model = w->params.contact.stiffness;
    uint32_t *newdeg = nb->degree, *at = nb->start, *len = nb->cell_of;
    /* the new rows, in CSR in the stage */
    size_t total = 0;
    for (uint32_t i = 0; i < n; i++) {
        if (!mark[i])
            continue;
        if (total + 256 > nb->stage_cap) {
            size_t cap = 2 * (total + 256) + (all ? 8 * (size_t)n : 0);
            uint32_t *st = realloc(nb->stage_heap, cap * sizeof *st);
            if (!st)
                return idm_fail(IDM_ERR_MEMORY, "out of memory for %zu neighbour pairs", cap);
            nb->stage_heap = st;
            nb->stage_cap = cap;
        }
        newdeg[i] = scan_around(w, nb, i, nb->stage_heap + total);
        if (newdeg[i] > 256)
            return idm_fail(IDM_ERR_UNSTABLE, "grain %u has %u neighbours: grains are piled onto each other "
                            "(corrupt state or a time step far too large)", w->id[i], newdeg[i]);
        at[i] = (uint32_t)total;
        total += newdeg[i];
    }
    /* the layout: each slice as long as its longest lane */
    bool moved = all;
    size_t rows = 0;
    for (uint32_t s = 0; s < ns; s++) {
        uint32_t l = all ? 0 : nb->slice_row[s + 1] - nb->slice_row[s];
        const uint32_t old = l;
        for (uint32_t i = s * IDM__LANES; i < n && i < (s + 1) * IDM__LANES; i++) {
            const uint32_t d = mark[i] ? newdeg[i] : nb->deg[i];
            l = d > l ? d : l;
        }
        len[s] = l;
        moved |= l != old;
        rows += l;
    }
    if (all) {
        idm_status st = ell_reserve(nb, rows, 0);
        if (st != IDM_OK)
            return st;
        nb->nslices = ns;
        nb->slice_row[0] = 0;
        for (uint32_t s = 0; s < ns; s++)
            nb->slice_row[s + 1] = nb->slice_row[s] + len[s];
        for (uint32_t s = 0; s < ns; s++) /* the last slice's dead lanes */
            for (uint32_t l = n - s * IDM__LANES < IDM__LANES ? n - s * IDM__LANES : IDM__LANES; l < IDM__LANES; l++)
                for (uint32_t row = nb->slice_row[s]; row < nb->slice_row[s + 1]; row++)
                    ell_pad(nb, (size_t)row * IDM__LANES + l, s * IDM__LANES);
    } else if (moved) {
        idm_status st = ell_reserve(nb, rows, nb->slice_row[ns]);
        if (st != IDM_OK)
            return st;
        /* from the last slice back: each moves down (or stays), over rows already moved */
        size_t end = rows;
        for (uint32_t s = ns; s-- > 0;) {
            const size_t from = nb->slice_row[s], old = nb->slice_row[s + 1] - from, to = end - len[s];
            if (to != from) {
                const size_t c = from * IDM__LANES, d = to * IDM__LANES, m = old * IDM__LANES;
                memmove(nb->ell_rec + d, nb->ell_rec + c, m * sizeof *nb->ell_rec);
                memmove(nb->ell_k + d, nb->ell_k + c, m * sizeof *nb->ell_k);
                memmove(nb->ell_rs + d, nb->ell_rs + c, m * sizeof *nb->ell_rs);
                if (nb->hist.on) {
                    memmove(nb->hist.slot + d, nb->hist.slot + c, m * sizeof *nb->hist.slot);
                    if (nb->hist.rolling)
                        memmove(nb->hist.slot_roll + d, nb->hist.slot_roll + c, m * sizeof *nb->hist.slot_roll);
                }
            }
            for (size_t row = to + old; row < end; row++) /* new rows: padding until written */
                for (uint32_t l = 0; l < IDM__LANES; l++)
                    ell_pad(nb, row * IDM__LANES + l, s * IDM__LANES + l < n ? s * IDM__LANES + l : s * IDM__LANES);
            nb->slice_row[s + 1] = (uint32_t)end;
            end = to;
        }
        nb->slice_row[0] = 0;
    }
    /* the marked grains' rows, then padding to their slice's length; with
     * friction, each new slot takes the history of the old slot of the
     * same pair (a fresh layout, a restore's, has none) */
    const double *r = w->r;
    idm__history *h = &nb->hist;
    for (uint32_t i = 0; i < n; i++) {
        if (!mark[i])
            continue;
        const uint32_t s = i / IDM__LANES, l = i % IDM__LANES;
        const uint32_t *js = nb->stage_heap + at[i];
        uint32_t old_j[256];
        double old_xi[256], old_roll[256];
        uint32_t touching = 0;
        for (uint32_t row = nb->slice_row[s]; h->on && !all && row < nb->slice_row[s] + nb->deg[i]; row++) {
            const size_t c = (size_t)row * IDM__LANES + l;
            const double xr = h->rolling ? h->slot_roll[c] : 0.0;
            if (h->slot[c] == 0.0 && xr == 0.0)
                continue;
            old_j[touching] = idm__rec_grain(nb->ell_rec[c]);
            old_xi[touching] = h->slot[c];
            old_roll[touching++] = xr;
        }
        for (uint32_t q = 0; q < newdeg[i]; q++) {
            const size_t c = (size_t)(nb->slice_row[s] + q) * IDM__LANES + l;
            const uint32_t j = js[q];
            nb->ell_rec[c] = idm__rec(j);
            nb->ell_k[c] = idm_pair_stiffness(k_ref, r_ref, model, r[i], r[j]);
            nb->ell_rs[c] = r[i] + r[j];
            if (h->on) {
                double xi = 0.0, xr = 0.0;
                for (uint32_t k = 0; k < touching; k++)
                    if (old_j[k] == j) {
                        xi = old_xi[k];
                        xr = old_roll[k];
                        break;
                    }
                h->slot[c] = xi;
                if (h->rolling)
                    h->slot_roll[c] = xr;
            }
        }
        for (uint32_t row = nb->slice_row[s] + newdeg[i]; row < nb->slice_row[s + 1]; row++)
            ell_pad(nb, (size_t)row * IDM__LANES + l, i);
        nb->deg[i] = newdeg[i];
    }
    contacts_first(w, all ? NULL : mark);
    size_t pairs = 0;
    for (uint32_t i = 0; i < n; i++)
        pairs += nb->deg[i];
    nb->half_pairs = pairs / 2;
    if (all && nb->stage_cap > 1u << 16) { /* a restore's: not kept */
        free(nb->stage_heap);
        nb->stage_heap = NULL;
        nb->stage_cap = 0;
    }
    return IDM_OK;
}

/* A rebuild in place (see `whole` in neighbour.h). With `all` (a restore),
 * every grain's rows are made at x_ref, y_ref as they are. Otherwise the
 * movers' build positions become their present ones and the rows of the
 * movers and of the grains about them (their old and new neighbours) are
 * made again; sets *instead and changes nothing if too many moved for that
 * to pay. */
static idm_status rebuild_in_place(idm_world *w, bool all, bool *instead)
{
    idm__neighbour *nb = w->nb;
    const int n = w->n;
    *instead = false;
    point_scratch(nb, (size_t)(w->capacity > 0 ? w->capacity : 1));
    uint8_t *mark = (uint8_t *)nb->tmp_u;
    if (all) {
        memset(mark, 1, (size_t)n);
    } else {
        const double th = IDM__MOVER_FRACTION * nb->skin, th2 = th * th;
        int movers = 0;
        idm__put_lone_build_positions(nb, nb->x_ref, nb->y_ref);
        for (int i = 0; i < n; i++) {
            const double dx = w->x[i] - nb->x_ref[i], dy = w->y[i] - nb->y_ref[i];
            mark[i] = dx * dx + dy * dy > th2;
            movers += mark[i];
        }
        if (movers > n / IDM__MOVERS_WHOLE) {
            *instead = true;
            return IDM_OK;
        }
        for (int i = 0; i < n; i++)
            if (mark[i]) {
                nb->x_ref[i] = w->x[i];
                nb->y_ref[i] = w->y[i];
            }
    }
    nb->lone_n = 0;
    idm_status st = set_grid(w, nb->y_ref);
    if (st != IDM_OK)
        return st;
    bin_grains(nb, n, nb->x_ref, nb->y_ref, nb->order);
    nb->cell_list = nb->order;
    if (!all) { /* the grains about each mover: its neighbours before and after */
        uint32_t around[256];
        for (int i = 0; i < n; i++) {
            if (mark[i] != 1)
                continue;
            const uint32_t s = (uint32_t)i / IDM__LANES, l = (uint32_t)i % IDM__LANES;
            for (uint32_t row = nb->slice_row[s]; row < nb->slice_row[s] + nb->deg[i]; row++) {
                const uint32_t j = idm__rec_grain(nb->ell_rec[(size_t)row * IDM__LANES + l]);
                mark[j] = mark[j] ? mark[j] : 2;
            }
            const uint32_t c = scan_around(w, nb, (uint32_t)i, around);
            for (uint32_t q = 0; q < c && q < 256; q++)
                mark[around[q]] = mark[around[q]] ? mark[around[q]] : 2;
        }
    }
    st = rewrite_rows(w, mark, all);
    if (st == IDM_OK) {
        const double k_ref = idm_engine_k_ref(&w->params) * w->k_scale;
        st = build_projectile_list(w, k_ref, w->params.material.grain_diameter / 4.0);
    }
    if (st != IDM_OK) {
        nb->cell_list = NULL;
        return st;
    }
    mark_wall_slices(w);
    idm__balance_partition(nb, (uint32_t)n);
    st = idm__find_lone_grains(w, nb->deg);
    nb->cell_list = NULL; /* the list is in the scratch */
    if (st != IDM_OK)
        return st;
    idm__lone_grains_follow(w);
    return IDM_OK;
}

/* After a rebuild: the lists hold for these grains, the records are to be remade. */
static void lists_made(idm_world *w)
{
    idm__history_apply(w);
    w->nb->packed_fresh = false;
    w->nb->valid = true;
    w->nb->whole = false;
    w->nb->built_n = w->n;
}

idm_status idm__neighbour_rebuild(idm_world *w)
{
    idm__neighbour *nb = w->nb;
    idm_status st = idm__history_keep_projectile(w);
    if (st != IDM_OK)
        return st;
    bool sort = true;
    if (!nb->whole && nb->built_n == w->n && nb->since_sort < IDM__SORT_EVERY) {
        st = rebuild_in_place(w, false, &sort);
        if (st != IDM_OK)
            return st;
    }
    if (sort) {
        st = rebuild_sorted(w);
        if (st != IDM_OK)
            return st;
    } else {
        w->rebuilds_in_place++;
        nb->since_sort++;
    }
    idm__history_restore_projectile(w, sort ? nb->order : NULL); /* the sort's order: in the scratch still */
    lists_made(w);
    w->rebuilds++;
    return IDM_OK;
}

idm_status idm__neighbour_rebuild_at_references(idm_world *w)
{
    bool unused;
    idm_status st = rebuild_in_place(w, true, &unused);
    if (st == IDM_OK && w->nb->hist.proj) /* a fresh layout: no history but what is imported */
        memset(w->nb->hist.proj, 0, (size_t)w->nb->proj_n * sizeof *w->nb->hist.proj);
    if (st == IDM_OK && w->nb->hist.proj_roll)
        memset(w->nb->hist.proj_roll, 0, (size_t)w->nb->proj_n * sizeof *w->nb->hist.proj_roll);
    if (st == IDM_OK)
        lists_made(w);
    return st;
}

void idm__neighbour_invalidate(idm_world *w)
{
    w->nb->presync = false;
    w->nb->valid = false;
    w->nb->whole = true;
}
