/* The world's hooks for checkpoints, benchmarks and tests (world_hooks.h):
 * what they read and set of a world beyond world.h, kept out of the
 * public API. */
#include "world_hooks.h"

#include <math.h>
#include <string.h>

#include "core/fail.h"
#include "history.h"
#include "neighbour.h"
#include "util/assert.h"
#include "world_internal.h"

void idm__world_invalidate_neighbours(idm_world *w)
{
    idm__neighbour_invalidate(w);
}

int idm__world_list_projectile_contacts(idm_world *w, uint32_t *ids, int cap)
{
    if (!w->nb->valid && idm__neighbour_rebuild(w) != IDM_OK)
        return -1;
    const idm__neighbour *nb = w->nb;
    int count = 0;
    for (int q = 0; q < nb->proj_n; q++) {
        uint32_t j = nb->proj_j[q];
        double dx = w->proj.x - w->x[j], dy = w->proj.y - w->y[j], rs = w->proj.r + w->r[j];
        if (dx * dx + dy * dy < rs * rs) {
            if (count < cap)
                ids[count] = w->id[j];
            count++;
        }
    }
    return count;
}

int idm__world_thread_shares(const idm_world *w, double *share, int max)
{
    for (int t = 0; t < w->nb->nthreads && t < max; t++)
        share[t] = w->nb->share[t];
    return w->nb->nthreads;
}

void idm__world_reference_positions(const idm_world *w, double *x, double *y)
{
    idm__reference_positions(w, x, y);
}

void idm__world_projectile_reference(const idm_world *w, double *px, double *py)
{
    *px = w->nb->px_ref;
    *py = w->nb->py_ref;
}

uint64_t idm__world_rebuilds_since_sort(const idm_world *w)
{
    return (uint64_t)w->nb->since_sort;
}

int idm__world_lone_leads(const idm_world *w, uint32_t *leads, int max)
{
    return idm__lone_leads(w->nb, leads, max);
}

idm_status idm__world_restore_neighbours(idm_world *w, const double *x_ref, const double *y_ref, double px_ref,
                                         double py_ref, const uint32_t *leads, int nleads, uint64_t since_sort)
{
    IDM_ASSERT(nleads >= 0 && (leads != NULL || nleads == 0));
    /* the lists are a function of the build positions and the grains' order
     * (neighbour.h): made again from them, in the saved order; the lone
     * groups from the same leads at the same positions too */
    const int n = w->n;
    memcpy(w->nb->x_ref, x_ref, (size_t)n * sizeof *x_ref);
    memcpy(w->nb->y_ref, y_ref, (size_t)n * sizeof *y_ref);
    double px = w->proj.x, py = w->proj.y;
    w->proj.x = px_ref;
    w->proj.y = py_ref;
    w->nb->restore_leads = leads;
    w->nb->restore_nleads = nleads;
    idm_status st = idm__neighbour_rebuild_at_references(w);
    w->nb->restore_leads = NULL;
    w->nb->since_sort = since_sort < IDM__SORT_EVERY ? (int)since_sort : IDM__SORT_EVERY;
    w->proj.x = px;
    w->proj.y = py;
    if (st != IDM_OK)
        return st;
    return idm_world_compute_forces(w); /* the lists are fresh: no rebuild */
}

void idm__world_restore_clock(idm_world *w, const idm__world_clock *c)
{
    w->time = c->time;
    w->step = c->step;
    w->kick_pending = c->kick_pending;
    w->rebuilds = c->rebuilds;
    w->rebuilds_in_place = c->rebuilds_in_place;
}

void idm__world_restore_forces(idm_world *w, const double *fx, const double *fy, double proj_fx, double proj_fy,
                               int proj_contacts)
{
    memcpy(w->fx, fx, (size_t)w->n * sizeof *fx);
    memcpy(w->fy, fy, (size_t)w->n * sizeof *fy);
    w->proj.fx = proj_fx;
    w->proj.fy = proj_fy;
    w->proj.contacts = proj_contacts;
}

size_t idm__world_contact_history(const idm_world *w, double *out)
{
    return idm__history_export(w, out);
}


bool idm__world_neighbours_built(const idm_world *w)
{
    return w->nb->valid;
}

idm_status idm__world_set_contact_history(idm_world *w, const double *records, size_t count)
{
    for (size_t k = 0; k < count; k++) {
        const double *q = records + IDM__HIST_RECORD * k;
        if (!(q[0] >= 0 && q[0] <= 3 && q[0] == (int)q[0]) || !(q[1] >= 0 && q[1] <= UINT32_MAX) ||
            !(q[2] >= 0 && q[2] <= UINT32_MAX) || !isfinite(q[3]) || !isfinite(q[4]))
            return idm_fail(IDM_ERR_FORMAT, "contact history record %zu of %zu is not {kind 0-3, id, id, xi, roll} "
                            "with finite displacements", k, count);
    }
    return idm__history_import(w, records, count);
}


bool idm__world_pending_state(const idm_world *w, double *vx, double *vy, double *omega, double proj[3])
{
    const idm__neighbour *nb = w->nb;
    if (!w->omega || !nb->presync)
        return false;
    for (int i = 0; i < w->n; i++) {
        vx[i] = nb->packed[4 * i + 2];
        vy[i] = nb->packed[4 * i + 3];
        omega[i] = nb->spin[2 * i];
    }
    memcpy(proj, nb->presync_proj, 3 * sizeof *proj);
    return true;
}


void idm__world_set_pending_state(idm_world *w, const double *vx, const double *vy, const double *omega,
                                  const double proj[3])
{
    if (!w->omega)
        return;
    idm__records_unpack(w);
    memcpy(w->vx, vx, (size_t)w->n * sizeof *vx);
    memcpy(w->vy, vy, (size_t)w->n * sizeof *vy);
    memcpy(w->omega, omega, (size_t)w->n * sizeof *omega);
    w->proj.vx = proj[0], w->proj.vy = proj[1], w->proj.omega = proj[2];
    w->kick_pending = true;
    w->nb->presync = false;
    w->nb->packed_fresh = false;
}


void idm__world_restore_projectile_mass(idm_world *w, double m)
{
    idm_projectile *p = &w->proj;
    p->m = m;
    p->inv_m = 1.0 / m;
    p->inv_inertia = idm__inverse_inertia(w, m, p->r);
}

void idm__world_restore_torques(idm_world *w, const double *torque, const double proj_spin[3])
{
    if (w->torque)
        memcpy(w->torque, torque, (size_t)w->n * sizeof *torque);
    w->proj.theta = proj_spin[0];
    w->proj.omega = proj_spin[1];
    w->proj.torque = proj_spin[2];
}
