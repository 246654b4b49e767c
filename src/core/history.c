/* The contact history store (history.h): allocation, and how the
 * histories follow the contacts through a sorted rebuild and through the
 * rebuilds of the projectile's list. The rebuild in place carries them in
 * neighbour.c (rewrite_rows), where the rows are rewritten. */
#include "history.h"

#include <stdlib.h>
#include <string.h>

#include "core/fail.h"
#include "neighbour_state.h"

idm_status idm__history_init(idm_world *w)
{
    idm__history *h = &w->nb->hist;
    const size_t cap = (size_t)(w->capacity > 0 ? w->capacity : 1);
    for (int c = 0; c < 3; c++) {
        h->wall[c] = calloc(cap, sizeof(double));
        if (!h->wall[c])
            return idm_fail(IDM_ERR_MEMORY, "out of memory for the wall contacts' history of %zu grains", cap);
        if (h->rolling && !(h->wall_roll[c] = calloc(cap, sizeof(double))))
            return idm_fail(IDM_ERR_MEMORY, "out of memory for the wall contacts' history of %zu grains", cap);
    }
    return IDM_OK;
}

void idm__history_free(idm__history *h)
{
    free(h->import);
    free(h->slot);
    free(h->slot_roll);
    for (int c = 0; c < 3; c++) {
        free(h->wall[c]);
        free(h->wall_roll[c]);
    }
    free(h->proj);
    free(h->proj_roll);
    free(h->kept_start);
    free(h->kept_j);
    free(h->kept_xi);
    free(h->kept_roll);
    free(h->kept_pj);
    free(h->kept_pxi);
    free(h->kept_proll);
    memset(h, 0, sizeof *h);
}

size_t idm__history_bytes(const idm_world *w)
{
    const idm__neighbour *nb = w->nb;
    const idm__history *h = &nb->hist;
    if (!h->on)
        return 0;
    const size_t per = h->rolling ? 2 : 1;
    size_t b = nb->ell_cap * IDM__LANES * per * sizeof(double);           /* the slots */
    b += 3 * per * (size_t)w->capacity * sizeof(double);                  /* the walls */
    b += (size_t)nb->proj_cap * per * sizeof(double);                     /* the projectile */
    b += h->kept_start_cap * sizeof(uint32_t) + h->kept_cap * (sizeof(uint32_t) + per * sizeof(double));
    b += (size_t)h->kept_pcap * (sizeof(uint32_t) + per * sizeof(double));
    return b;
}

idm_status idm__history_keep_rows(idm_world *w)
{
    idm__neighbour *nb = w->nb;
    idm__history *h = &nb->hist;
    h->kept_n = 0;
    if (!h->on || nb->built_n == 0 || !h->slot) /* no rows yet */
        return IDM_OK;
    const uint32_t n = (uint32_t)nb->built_n;
    if ((size_t)n + 1 > h->kept_start_cap) {
        uint32_t *ks = realloc(h->kept_start, ((size_t)n + 1) * sizeof *ks);
        if (!ks)
            return idm_fail(IDM_ERR_MEMORY, "out of memory keeping the contacts' history of %u grains", n);
        h->kept_start = ks;
        h->kept_start_cap = (size_t)n + 1;
    }
    size_t kept = 0;
    for (uint32_t i = 0; i < n; i++) {
        h->kept_start[i] = (uint32_t)kept;
        const uint32_t s = i / IDM__LANES, l = i % IDM__LANES;
        for (uint32_t row = nb->slice_row[s]; row < nb->slice_row[s] + nb->deg[i]; row++) {
            const size_t c = (size_t)row * IDM__LANES + l;
            const double xi = h->slot[c], xr = h->rolling ? h->slot_roll[c] : 0.0;
            if (xi == 0.0 && xr == 0.0) /* apart at the last step */
                continue;
            if (kept == h->kept_cap) {
                const size_t cap = h->kept_cap ? 2 * h->kept_cap : 4 * (size_t)n + 64;
                uint32_t *kj = realloc(h->kept_j, cap * sizeof *kj);
                if (kj)
                    h->kept_j = kj;
                double *kx = realloc(h->kept_xi, cap * sizeof *kx);
                if (kx)
                    h->kept_xi = kx;
                double *kr = h->rolling ? realloc(h->kept_roll, cap * sizeof *kr) : h->kept_roll;
                if (kr)
                    h->kept_roll = kr;
                if (!kj || !kx || (h->rolling && !kr))
                    return idm_fail(IDM_ERR_MEMORY, "out of memory keeping %zu contacts' history", cap);
                h->kept_cap = cap;
            }
            h->kept_j[kept] = idm__rec_grain(nb->ell_rec[c]);
            h->kept_xi[kept] = xi;
            if (h->rolling)
                h->kept_roll[kept] = xr;
            kept++;
        }
    }
    h->kept_start[n] = (uint32_t)kept;
    h->kept_n = n;
    return IDM_OK;
}

void idm__history_restore_rows(idm_world *w, const uint32_t *order)
{
    idm__neighbour *nb = w->nb;
    idm__history *h = &nb->hist;
    if (!h->on)
        return;
    const uint32_t n = (uint32_t)w->n;
    for (uint32_t i = 0; i < n; i++) {
        const uint32_t s = i / IDM__LANES, l = i % IDM__LANES, oi = order[i];
        const bool known = oi < h->kept_n;
        const uint32_t k0 = known ? h->kept_start[oi] : 0, k1 = known ? h->kept_start[oi + 1] : 0;
        for (uint32_t row = nb->slice_row[s]; row < nb->slice_row[s] + nb->deg[i]; row++) {
            const size_t c = (size_t)row * IDM__LANES + l;
            const uint32_t oj = order[idm__rec_grain(nb->ell_rec[c])];
            double xi = 0.0, xr = 0.0;
            for (uint32_t k = k0; k < k1; k++)
                if (h->kept_j[k] == oj) {
                    xi = h->kept_xi[k];
                    xr = h->rolling ? h->kept_roll[k] : 0.0;
                    break;
                }
            h->slot[c] = xi;
            if (h->rolling)
                h->slot_roll[c] = xr;
        }
    }
    h->kept_n = 0;
}

idm_status idm__history_keep_projectile(idm_world *w)
{
    idm__neighbour *nb = w->nb;
    idm__history *h = &nb->hist;
    h->kept_pn = 0;
    if (!h->on || !h->proj)
        return IDM_OK;
    for (int q = 0; q < nb->proj_n; q++) {
        const double xi = h->proj[q], xr = h->rolling ? h->proj_roll[q] : 0.0;
        if (xi == 0.0 && xr == 0.0)
            continue;
        if (h->kept_pn == h->kept_pcap) {
            const int cap = h->kept_pcap ? 2 * h->kept_pcap : 64;
            uint32_t *pj = realloc(h->kept_pj, (size_t)cap * sizeof *pj);
            if (pj)
                h->kept_pj = pj;
            double *px = realloc(h->kept_pxi, (size_t)cap * sizeof *px);
            if (px)
                h->kept_pxi = px;
            double *pr = realloc(h->kept_proll, (size_t)cap * sizeof *pr);
            if (pr)
                h->kept_proll = pr;
            if (!pj || !px || !pr)
                return idm_fail(IDM_ERR_MEMORY, "out of memory keeping the projectile's contacts' history");
            h->kept_pcap = cap;
        }
        h->kept_pj[h->kept_pn] = nb->proj_j[q];
        h->kept_pxi[h->kept_pn] = xi;
        h->kept_proll[h->kept_pn] = xr;
        h->kept_pn++;
    }
    return IDM_OK;
}

void idm__history_restore_projectile(idm_world *w, const uint32_t *order)
{
    idm__neighbour *nb = w->nb;
    idm__history *h = &nb->hist;
    if (!h->on)
        return;
    for (int q = 0; q < nb->proj_n; q++) {
        const uint32_t j = order ? order[nb->proj_j[q]] : nb->proj_j[q];
        double xi = 0.0, xr = 0.0;
        for (int k = 0; k < h->kept_pn; k++)
            if (h->kept_pj[k] == j) {
                xi = h->kept_pxi[k];
                xr = h->kept_proll[k];
                break;
            }
        h->proj[q] = xi;
        if (h->rolling)
            h->proj_roll[q] = xr;
    }
    h->kept_pn = 0;
}

static int record_order(const void *pa, const void *pb)
{
    const double *a = pa, *b = pb;
    for (int k = 0; k < 3; k++)
        if (a[k] != b[k])
            return a[k] < b[k] ? -1 : 1;
    return 0;
}

static void put_record(double *out, size_t k, int kind, uint32_t a, uint32_t b, double xi, double roll)
{
    double *q = out + IDM__HIST_RECORD * k;
    q[0] = kind, q[1] = a, q[2] = b, q[3] = xi, q[4] = roll;
}

size_t idm__history_export(const idm_world *w, double *out)
{
    const idm__neighbour *nb = w->nb;
    const idm__history *h = &nb->hist;
    if (!h->on || !nb->valid)
        return 0;
    size_t k = 0;
    for (uint32_t i = 0; i < (uint32_t)w->n; i++) {
        const uint32_t s = i / IDM__LANES, l = i % IDM__LANES;
        for (uint32_t row = nb->slice_row[s]; row < nb->slice_row[s] + nb->deg[i]; row++) {
            const size_t c = (size_t)row * IDM__LANES + l;
            const double xr = h->rolling ? h->slot_roll[c] : 0.0;
            if (h->slot[c] == 0.0 && xr == 0.0)
                continue;
            if (out)
                put_record(out, k, IDM__HIST_PAIR, w->id[i], w->id[idm__rec_grain(nb->ell_rec[c])], h->slot[c], xr);
            k++;
        }
        for (int c = 0; c < 3; c++) {
            const double xr = h->rolling ? h->wall_roll[c][i] : 0.0;
            if (h->wall[c][i] == 0.0 && xr == 0.0)
                continue;
            if (out)
                put_record(out, k, IDM__HIST_WALL, w->id[i], (uint32_t)c, h->wall[c][i], xr);
            k++;
        }
    }
    for (int q = 0; q < nb->proj_n && h->proj; q++) {
        const double xr = h->rolling ? h->proj_roll[q] : 0.0;
        if (h->proj[q] == 0.0 && xr == 0.0)
            continue;
        if (out)
            put_record(out, k, IDM__HIST_PROJECTILE, w->id[nb->proj_j[q]], 0, h->proj[q], xr);
        k++;
    }
    for (int c = 0; c < 3; c++) {
        if (h->proj_wall[c] == 0.0 && h->proj_wall_roll[c] == 0.0)
            continue;
        if (out)
            put_record(out, k, IDM__HIST_PROJECTILE_WALL, 0, (uint32_t)c, h->proj_wall[c], h->proj_wall_roll[c]);
        k++;
    }
    if (out) /* by ids, whatever the array order */
        qsort(out, k, IDM__HIST_RECORD * sizeof(double), record_order);
    return k;
}

/* the record of (kind, a, b), or NULL */
static const double *find_record(const idm__history *h, int kind, uint32_t a, uint32_t b)
{
    const double key[3] = {kind, a, b};
    return bsearch(key, h->import, h->import_n, IDM__HIST_RECORD * sizeof(double), record_order);
}

idm_status idm__history_import(idm_world *w, const double *rec, size_t count)
{
    idm__history *h = &w->nb->hist;
    if (!h->on || count == 0)
        return IDM_OK;
    free(h->import);
    h->import = malloc(count * IDM__HIST_RECORD * sizeof(double));
    if (!h->import) {
        h->import_n = 0;
        return idm_fail(IDM_ERR_MEMORY, "out of memory for the history of %zu contacts", count);
    }
    memcpy(h->import, rec, count * IDM__HIST_RECORD * sizeof(double));
    h->import_n = count;
    qsort(h->import, count, IDM__HIST_RECORD * sizeof(double), record_order);
    if (w->nb->valid)
        idm__history_apply(w);
    return IDM_OK;
}

void idm__history_apply(idm_world *w)
{
    idm__neighbour *nb = w->nb;
    idm__history *h = &nb->hist;
    if (!h->on || !h->import)
        return;
    const double *r;
    for (uint32_t i = 0; i < (uint32_t)w->n; i++) {
        const uint32_t s = i / IDM__LANES, l = i % IDM__LANES;
        for (uint32_t row = nb->slice_row[s]; row < nb->slice_row[s] + nb->deg[i]; row++) {
            const size_t c = (size_t)row * IDM__LANES + l;
            r = find_record(h, IDM__HIST_PAIR, w->id[i], w->id[idm__rec_grain(nb->ell_rec[c])]);
            h->slot[c] = r ? r[3] : 0.0;
            if (h->rolling)
                h->slot_roll[c] = r ? r[4] : 0.0;
        }
        for (int c = 0; c < 3; c++) {
            r = find_record(h, IDM__HIST_WALL, w->id[i], (uint32_t)c);
            h->wall[c][i] = r ? r[3] : 0.0;
            if (h->rolling)
                h->wall_roll[c][i] = r ? r[4] : 0.0;
        }
    }
    for (int q = 0; q < nb->proj_n && h->proj; q++) {
        r = find_record(h, IDM__HIST_PROJECTILE, w->id[nb->proj_j[q]], 0);
        h->proj[q] = r ? r[3] : 0.0;
        if (h->rolling)
            h->proj_roll[q] = r ? r[4] : 0.0;
    }
    for (int c = 0; c < 3; c++) {
        r = find_record(h, IDM__HIST_PROJECTILE_WALL, 0, (uint32_t)c);
        h->proj_wall[c] = r ? r[3] : 0.0;
        h->proj_wall_roll[c] = r ? r[4] : 0.0;
    }
    free(h->import);
    h->import = NULL;
    h->import_n = 0;
}
