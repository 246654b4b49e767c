/* The force pass's partition between threads (neighbour.h): contiguous
 * slices, each thread's share of the work following the threads'
 * measured speeds; the bits do not depend on it. */
#include "balance.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/fail.h"
#include "impactdem/contact.h"

static void start_window(idm__neighbour *nb)
{
    for (int t = 0; t < nb->nthreads; t++)
        nb->busy[t] = 0.0;
    nb->balance_passes = 0;
}

/* Threads own contiguous slices of the n grains, thread t the fraction
 * share[t] of the work counted as rows x lanes + grains; a new partition
 * starts a new balance window. */
void idm__balance_partition(idm__neighbour *nb, uint32_t n)
{
    const int T = nb->nthreads;
    const uint32_t ns = nb->nslices;
    const double total = (double)nb->slice_row[ns] * IDM__LANES + n;
    double before = 0.0;
    uint32_t s = 0;
    nb->tslice[0] = 0;
    for (int t = 1; t < T; t++) {
        before += nb->share[t - 1];
        const double target = total * before;
        while (s < ns && (double)nb->slice_row[s] * IDM__LANES + (double)s * IDM__LANES < target)
            s++;
        nb->tslice[t] = s;
    }
    nb->tslice[T] = ns;
    start_window(nb);
}

bool idm__balance_shares(int T, const double *work, const double *busy, double *share)
{
    if (T < 2 || T > IDM__BALANCE_MAX_THREADS)
        return false;
    double rate_sum = 0.0;
    for (int t = 0; t < T; t++) {
        if (!(busy[t] > 0.0) || !(work[t] > 0.0))
            return false; /* a thread without a measurement: keep the shares */
        rate_sum += work[t] / busy[t];
    }
    /* halfway to the shares at which the threads would have finished together */
    double next[IDM__BALANCE_MAX_THREADS];
    bool floored[IDM__BALANCE_MAX_THREADS];
    for (int t = 0; t < T; t++) {
        next[t] = 0.5 * (share[t] + work[t] / busy[t] / rate_sum);
        floored[t] = false;
    }
    /* the floor, taken from the others in proportion (again while that
     * takes another under it) */
    const double floor_share = IDM__BALANCE_FLOOR / T;
    for (bool again = true; again;) {
        again = false;
        double held = 0.0, rest = 0.0;
        for (int t = 0; t < T; t++) {
            if (!floored[t] && next[t] < floor_share) {
                floored[t] = again = true;
                next[t] = floor_share;
            }
            if (floored[t])
                held += floor_share;
            else
                rest += next[t];
        }
        for (int t = 0; t < T; t++)
            if (!floored[t])
                next[t] *= (1.0 - held) / rest;
    }
    double moved = 0.0;
    for (int t = 0; t < T; t++)
        moved = fabs(next[t] - share[t]) > moved ? fabs(next[t] - share[t]) : moved;
    if (!(moved > IDM__BALANCE_TOLERANCE))
        return false;
    for (int t = 0; t < T; t++)
        share[t] = next[t];
    return true;
}

static double range_work(const idm__neighbour *nb, int t, uint32_t n)
{
    const uint32_t s0 = nb->tslice[t], s1 = nb->tslice[t + 1];
    const uint32_t g1 = s1 * IDM__LANES < n ? s1 * IDM__LANES : n;
    const uint32_t g0 = s0 * IDM__LANES < g1 ? s0 * IDM__LANES : g1;
    return (double)(nb->slice_row[s1] - nb->slice_row[s0]) * IDM__LANES + (double)(g1 - g0);
}

void idm__balance_window(idm_world *w)
{
    idm__neighbour *nb = w->nb;
    const int T = nb->nthreads;
    if (T < 2 || T > IDM__BALANCE_MAX_THREADS || ++nb->balance_passes < IDM__BALANCE_PASSES)
        return;
    double work[IDM__BALANCE_MAX_THREADS];
    for (int t = 0; t < T; t++)
        work[t] = range_work(nb, t, (uint32_t)w->n);
    if (idm__balance_shares(T, work, nb->busy, nb->share))
        idm__balance_partition(nb, (uint32_t)w->n);
    else
        start_window(nb);
}

void idm__balance_set_shares(idm_world *w, const double *share)
{
    idm__neighbour *nb = w->nb;
    double sum = 0.0;
    for (int t = 0; t < nb->nthreads; t++)
        sum += share[t];
    for (int t = 0; t < nb->nthreads; t++)
        nb->share[t] = share[t] / sum;
    if (nb->valid)
        idm__balance_partition(nb, (uint32_t)w->n);
}
