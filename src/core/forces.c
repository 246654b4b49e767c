/* The contact force pass: grain-grain pairs from the half Verlet list, the
 * three walls, and the projectile on its own list.
 *
 * Threads own contiguous ranges of the (cell-sorted) grains. A thread writes
 * forces of its own grains directly and forces on grains of later threads
 * into its own spill buffer; spills are added serially in thread order after
 * a barrier. No atomics, and for a given thread count the summation order is
 * fixed, so runs are bitwise reproducible. The projectile pass is serial and
 * runs last, in list order, for the same reason.
 *
 * The kernel is specialised on clamp_attraction at compile time (the flag is
 * a constant argument of an always-inlined function), so the option costs
 * nothing when it is off.
 */
#include "neighbour.h"

#include <math.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "impactdem/contact.h"

static inline __attribute__((always_inline)) void
grain_range(idm_world *restrict w, int t, const bool clamp)
{
    const idm__neighbour *nb = w->nb;
    const uint32_t b = nb->tbegin[t], e = nb->tbegin[t + 1];
    const double *restrict x = w->x, *restrict y = w->y;
    const double *restrict vx = w->vx, *restrict vy = w->vy, *restrict r = w->r;
    double *restrict fx = w->fx, *restrict fy = w->fy;
    double *restrict sfx = nb->spill_fx[t], *restrict sfy = nb->spill_fy[t];
    const uint32_t *restrict start = nb->start, *restrict nbr = nb->nbr;
    const double *restrict pk = nb->pair_k;
    const double gamma = w->params.contact.gamma;
    const double width = w->width;
    const double *restrict kw = w->k_wall;
    double max_ov = 0.0;

    for (uint32_t i = b; i < e; i++) {
        fx[i] = 0.0;
        fy[i] = 0.0;
    }
    if (nb->spill_len[t]) {
        memset(sfx, 0, nb->spill_len[t] * sizeof *sfx);
        memset(sfy, 0, nb->spill_len[t] * sizeof *sfy);
    }
    for (uint32_t i = b; i < e; i++) {
        const double xi = x[i], yi = y[i], ri = r[i], vxi = vx[i], vyi = vy[i];
        double fxi = 0.0, fyi = 0.0;
        for (uint32_t p = start[i]; p < start[i + 1]; p++) {
            const uint32_t j = nbr[p];
            const double dx = xi - x[j], dy = yi - y[j], rs = ri + r[j];
            const double d2 = dx * dx + dy * dy;
            if (d2 >= rs * rs)
                continue;
            const double dist = sqrt(d2);
            const double inv = 1.0 / dist;
            const double nx = dx * inv, ny = dy * inv;
            const double ov = rs - dist;
            /* approach rate: overlap grows when i moves towards j */
            const double rate = (vx[j] - vxi) * nx + (vy[j] - vyi) * ny;
            const double f = idm_contact_force(pk[p], gamma, ov, rate, clamp);
            max_ov = ov > max_ov ? ov : max_ov;
            const double gx = f * nx, gy = f * ny;
            fxi += gx;
            fyi += gy;
            if (j < e) {
                fx[j] -= gx;
                fy[j] -= gy;
            } else {
                sfx[j - e] -= gx;
                sfy[j - e] -= gy;
            }
        }
        /* walls: left x = 0, right x = width, bottom y = 0 */
        double ov = ri - xi;
        if (ov > 0.0) {
            fxi += idm_contact_force(kw[i], gamma, ov, -vxi, clamp);
            max_ov = ov > max_ov ? ov : max_ov;
        }
        ov = xi + ri - width;
        if (ov > 0.0) {
            fxi -= idm_contact_force(kw[i], gamma, ov, vxi, clamp);
            max_ov = ov > max_ov ? ov : max_ov;
        }
        ov = ri - yi;
        if (ov > 0.0) {
            fyi += idm_contact_force(kw[i], gamma, ov, -vyi, clamp);
            max_ov = ov > max_ov ? ov : max_ov;
        }
        fx[i] += fxi;
        fy[i] += fyi;
    }
    w->nb->thread_max_overlap[t] = max_ov;
}

static void projectile_pass(idm_world *w, const bool clamp)
{
    idm__neighbour *nb = w->nb;
    idm_projectile *p = &w->proj;
    const double gamma = w->params.contact.gamma;
    double pfx = 0.0, pfy = 0.0, max_ov = 0.0;
    int contacts = 0;
    for (int q = 0; q < nb->proj_n; q++) {
        const uint32_t j = nb->proj_j[q];
        const double dx = p->x - w->x[j], dy = p->y - w->y[j], rs = p->r + w->r[j];
        const double d2 = dx * dx + dy * dy;
        if (d2 >= rs * rs)
            continue;
        const double dist = sqrt(d2), inv = 1.0 / dist;
        const double nx = dx * inv, ny = dy * inv, ov = rs - dist;
        const double rate = (w->vx[j] - p->vx) * nx + (w->vy[j] - p->vy) * ny;
        const double f = idm_contact_force(nb->proj_k[q], gamma, ov, rate, clamp);
        max_ov = ov > max_ov ? ov : max_ov;
        pfx += f * nx;
        pfy += f * ny;
        w->fx[j] -= f * nx;
        w->fy[j] -= f * ny;
        contacts++;
    }
    /* the projectile against the walls */
    const double k_ref = idm_params_k_ref(&w->params) * w->k_scale;
    const double kw = idm_pair_stiffness(k_ref, w->params.material.grain_diameter / 4.0,
                                         w->params.contact.stiffness, p->r, INFINITY);
    double ov = p->r - p->x;
    if (ov > 0.0) pfx += idm_contact_force(kw, gamma, ov, -p->vx, clamp);
    ov = p->x + p->r - w->width;
    if (ov > 0.0) pfx -= idm_contact_force(kw, gamma, ov, p->vx, clamp);
    ov = p->r - p->y;
    if (ov > 0.0) pfy += idm_contact_force(kw, gamma, ov, -p->vy, clamp);
    p->fx = pfx;
    p->fy = pfy;
    p->contacts = contacts;
    if (max_ov > w->max_overlap)
        w->max_overlap = max_ov;
}

void idm__forces_compute(idm_world *w)
{
    idm__neighbour *nb = w->nb;
    const bool clamp = w->params.contact.clamp_attraction;
    const int T = nb->nthreads;
    if (T == 1) {
        if (clamp) grain_range(w, 0, true);
        else grain_range(w, 0, false);
    } else {
#pragma omp parallel num_threads(T)
        {
#ifdef _OPENMP
            int first = omp_get_thread_num(), stride = omp_get_num_threads();
#else
            int first = 0, stride = 1;
#endif
            /* ranges are fixed by the partition; a smaller team than asked
             * for only runs them in a different order */
            for (int t = first; t < T; t += stride) {
                if (clamp) grain_range(w, t, true);
                else grain_range(w, t, false);
            }
        }
        /* spills in thread order: a fixed summation order */
        for (int t = 0; t < T; t++) {
            const uint32_t e = nb->tbegin[t + 1];
            const double *sfx = nb->spill_fx[t], *sfy = nb->spill_fy[t];
            for (uint32_t k = 0; k < nb->spill_len[t]; k++) {
                w->fx[e + k] += sfx[k];
                w->fy[e + k] += sfy[k];
            }
        }
    }
    w->max_overlap = 0.0;
    for (int t = 0; t < T; t++)
        if (nb->thread_max_overlap[t] > w->max_overlap)
            w->max_overlap = nb->thread_max_overlap[t];
    if (w->proj.active)
        projectile_pass(w, clamp);
}
