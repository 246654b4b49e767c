/* The world: grain storage, the projectile, and the velocity-Verlet step.
 *
 * One step is: (deferred closing half kick of the previous step) + opening
 * half kick + drift, fused in one sweep over the grains together with the
 * displacement check of the Verlet list; a neighbour rebuild when any grain
 * may have crossed half the skin; then the force pass. The closing half kick
 * is deferred to the next step's sweep (or to idm_world_sync), applied as a
 * separate addition so the arithmetic, and hence the trajectory, is bitwise
 * the same whichever way the steps are grouped. Damping forces use the
 * half-step velocities, as LAMMPS's velocity Verlet does.
 */
#include "impactdem/world.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/fail.h"
#include "forces.h"
#include "impactdem/contact.h"
#include "lanes_scalar.h"
#include "lane_laws.h"
#include "neighbour.h"
#include "util/assert.h"
#include "util/clock.h"
#include "world_internal.h"

static int resolve_threads(int requested)
{
#ifdef _OPENMP
    return requested > 0 ? requested : omp_get_max_threads();
#else
    (void)requested;
    return 1;
#endif
}

idm_status idm_world_create(idm_world **out, const idm_params *params, double width, double box_height,
                            int capacity)
{
    *out = NULL;
    if (!(width > 0) || !isfinite(width))
        return idm_fail(IDM_ERR_CONFIG, "box width must be positive and finite (got %g m)", width);
    if (capacity < 1)
        capacity = 1;
    if ((uint64_t)capacity > IDM__MAX_GRAINS) /* the lists hold 32-bit record offsets (neighbour.h) */
        return idm_fail(IDM_ERR_CONFIG, "%d grains is more than one world holds (%u)", capacity,
                        (unsigned)IDM__MAX_GRAINS);
    idm_world *w = calloc(1, sizeof *w);
    if (!w)
        return idm_fail(IDM_ERR_MEMORY, "out of memory creating the world");
    w->params = idm_params_engine(params); /* the engine's part alone */
    w->width = width;
    w->box_height = box_height > 0 ? box_height : width;
    w->capacity = capacity;
    w->k_scale = 1.0;
    w->threads = resolve_threads(params->integration.threads);
    size_t c = (size_t)capacity;
    w->x = malloc(c * sizeof(double));
    w->y = malloc(c * sizeof(double));
    w->vx = malloc(c * sizeof(double));
    w->vy = malloc(c * sizeof(double));
    w->fx = calloc(c, sizeof(double));
    w->fy = calloc(c, sizeof(double));
    w->r = malloc(c * sizeof(double));
    w->inv_m = malloc(c * sizeof(double));
    w->id = malloc(c * sizeof(uint32_t));
    if (!w->x || !w->y || !w->vx || !w->vy || !w->fx || !w->fy || !w->r || !w->inv_m || !w->id) {
        idm_world_destroy(w);
        return idm_fail(IDM_ERR_MEMORY, "out of memory for %d grains", capacity);
    }
    if (idm_params_friction_on(params)) { /* without friction nothing turns a grain: no rotation state */
        w->theta = calloc(c, sizeof(double));
        w->omega = calloc(c, sizeof(double));
        w->torque = calloc(c, sizeof(double));
        w->inv_inertia = malloc(c * sizeof(double));
        if (!w->theta || !w->omega || !w->torque || !w->inv_inertia) {
            idm_world_destroy(w);
            return idm_fail(IDM_ERR_MEMORY, "out of memory for the rotation of %d grains", capacity);
        }
    }
    idm_status st = idm__neighbour_init(w);
    if (st != IDM_OK) {
        idm_world_destroy(w);
        return st;
    }
    idm__kernel_select(w); /* by the CPU; the FMA roots need the AVX-512 instance */
    *out = w;
    return IDM_OK;
}

void idm_world_destroy(idm_world *w)
{
    if (!w)
        return;
    idm__neighbour_free(w);
    free(w->x);
    free(w->y);
    free(w->vx);
    free(w->vy);
    free(w->fx);
    free(w->fy);
    free(w->r);
    free(w->inv_m);
    free(w->id);
    free(w->theta);
    free(w->omega);
    free(w->torque);
    free(w->inv_inertia);
    free(w);
}

idm_status idm_world_add_grain(idm_world *w, double x, double y, double vx, double vy, double r, uint32_t id)
{
    if (w->n >= w->capacity)
        return idm_fail(IDM_ERR_ARGUMENT, "world is full (%d grains)", w->capacity);
    if (!(r > 0) || !isfinite(x) || !isfinite(y) || !isfinite(vx) || !isfinite(vy))
        return idm_fail(IDM_ERR_FORMAT, "grain %u: radius must be positive and the state finite", id);
    int i = w->n++;
    w->x[i] = x;
    w->y[i] = y;
    w->vx[i] = vx;
    w->vy[i] = vy;
    w->fx[i] = 0.0;
    w->fy[i] = 0.0;
    w->r[i] = r;
    w->inv_m[i] = 1.0 / idm_engine_grain_mass(&w->params, 2.0 * r);
    w->id[i] = id;
    if (w->omega) {
        w->theta[i] = w->omega[i] = w->torque[i] = 0.0;
        w->inv_inertia[i] = idm__inverse_inertia(w, 1.0 / w->inv_m[i], r);
        for (int c = 0; c < 3; c++) {
            w->nb->hist.wall[c][i] = 0.0;
            if (w->nb->hist.rolling)
                w->nb->hist.wall_roll[c][i] = 0.0;
        }
    }
    idm__neighbour_invalidate(w);
    return IDM_OK;
}

idm_status idm_world_set_grain_spin(idm_world *w, int i, double theta, double omega)
{
    if (i < 0 || i >= w->n)
        return idm_fail(IDM_ERR_ARGUMENT, "grain index %d of %d", i, w->n);
    if (!isfinite(theta) || !isfinite(omega))
        return idm_fail(IDM_ERR_FORMAT, "grain %u: the angle and spin must be finite", w->id[i]);
    if (!w->omega)
        return IDM_OK; /* frictionless: nothing turns a grain, its spin is never used */
    idm__records_unpack(w);
    w->nb->presync = false;
    w->theta[i] = theta;
    w->omega[i] = omega;
    w->nb->packed_fresh = false;
    return IDM_OK;
}

void idm_world_set_projectile(idm_world *w, double x, double y, double vx, double vy, double d, double density)
{
    idm_projectile *p = &w->proj;
    memset(p, 0, sizeof *p);
    p->active = true;
    p->x = x;
    p->y = y;
    p->vx = vx;
    p->vy = vy;
    p->r = 0.5 * d;
    p->m = idm_engine_body_mass(&w->params, d, density);
    p->inv_m = 1.0 / p->m;
    p->inv_inertia = idm__inverse_inertia(w, p->m, p->r);
    idm__neighbour_forget_projectile(w);
    idm__neighbour_invalidate(w);
}

void idm_world_remove_projectile(idm_world *w)
{
    w->proj.active = false;
    idm__neighbour_forget_projectile(w);
    idm__neighbour_invalidate(w);
}

void idm_world_set_stiffness_scale(idm_world *w, double k_scale)
{
    w->k_scale = k_scale; /* the pair stiffnesses are made at the rebuild, the walls' in the force pass */
    idm__neighbour_invalidate(w);
}

void idm_world_set_drag(idm_world *w, double drag)
{
    IDM_ASSERT(drag >= 0 && isfinite(drag));
    w->drag = drag; /* read by each step (idm__step_constants) */
}

void idm_world_set_time_step(idm_world *w, double dt)
{
    IDM_ASSERT(dt > 0 && isfinite(dt));
    w->params.integration.dt = dt; /* read by each step */
}

idm_world_state idm_world_get_state(const idm_world *w)
{
    return (idm_world_state){.n = w->n, .x = w->x, .y = w->y, .vx = w->vx, .vy = w->vy, .fx = w->fx, .fy = w->fy,
                             .r = w->r, .inv_m = w->inv_m, .id = w->id, .theta = w->theta, .omega = w->omega, .torque = w->torque, .proj = w->proj, .time = w->time,
                             .step = w->step, .kick_pending = w->kick_pending, .width = w->width,
                             .box_height = w->box_height, .k_scale = w->k_scale, .drag = w->drag};
}

idm_world_stats idm_world_get_stats(const idm_world *w)
{
    return (idm_world_stats){.rebuilds = w->rebuilds, .rebuilds_in_place = w->rebuilds_in_place,
                             .max_overlap = w->max_overlap, .timers = w->timers, .threads = w->threads,
                             .neighbour_pairs = w->nb->half_pairs,
                             .memory_bytes = (size_t)w->capacity * (8 * sizeof(double) + sizeof(uint32_t) +
                                                                    (w->omega ? 4 * sizeof(double) : 0)) +
                                             idm__neighbour_bytes(w) + sizeof *w, /* theta, omega, torque, 1/I */
                             .root_kernel = idm__roots_name(w->nb)};
}

const idm_engine_params *idm_world_get_params(const idm_world *w)
{
    return &w->params;
}

/* Guards run after each force pass and at rebuilds: what went wrong, where,
 * and what to change. */
static idm_status check_overlap(const idm_world *w)
{
    const double limit = w->params.integration.max_overlap * w->params.material.grain_diameter;
    if (w->max_overlap > limit || isnan(w->max_overlap))
        return idm_fail(IDM_ERR_UNSTABLE,
                        "step %llu (t = %.6g s): an overlap of %.3g d_g exceeds integration.max_overlap = %g d_g; "
                        "the time step integration.dt = %g s is too large for these speeds and stiffness "
                        "(reduce it), or the input state is corrupt",
                        (unsigned long long)w->step, w->time, w->max_overlap / w->params.material.grain_diameter,
                        w->params.integration.max_overlap, w->params.integration.dt);
    return IDM_OK;
}

static idm_status check_state(const idm_world *w)
{
    for (int i = 0; i < w->n; i++) {
        if (!isfinite(w->x[i]) || !isfinite(w->y[i]) || !isfinite(w->vx[i]) || !isfinite(w->vy[i]) ||
            (w->omega && !isfinite(w->omega[i])))
            return idm_fail(IDM_ERR_UNSTABLE,
                            "step %llu (t = %.6g s): grain %u has a non-finite position or velocity; "
                            "reduce integration.dt = %g s", (unsigned long long)w->step, w->time, w->id[i],
                            w->params.integration.dt);
        if (w->x[i] < 0.0 || w->x[i] > w->width || w->y[i] < 0.0)
            return idm_fail(IDM_ERR_ESCAPED,
                            "step %llu (t = %.6g s): grain %u left the box at (%.6g, %.6g) m (box width %.6g m); "
                            "the time step integration.dt = %g s is too large or the walls too soft",
                            (unsigned long long)w->step, w->time, w->id[i], w->x[i], w->y[i], w->width,
                            w->params.integration.dt);
    }
    const idm_projectile *p = &w->proj;
    if (p->active && (!isfinite(p->x) || !isfinite(p->y) || !isfinite(p->vx) || !isfinite(p->vy)))
        return idm_fail(IDM_ERR_UNSTABLE, "step %llu: the projectile state is not finite; reduce integration.dt",
                        (unsigned long long)w->step);
    return IDM_OK;
}

/* Rebuild the lists if a grain may have closed a skin since the last
 * build; the rebuild checks and sorts x, y, vx, vy, so they are first
 * brought up to date from the records (a no-op outside fused steps). */
static idm_status ensure_fresh_lists(idm_world *w)
{
    if (w->nb->valid)
        return IDM_OK;
    idm__records_unpack(w);
    idm_status st = check_state(w);
    return st != IDM_OK ? st : idm__neighbour_rebuild(w);
}

idm_status idm_world_compute_forces(idm_world *w)
{
    double t0 = idm_clock_seconds();
    idm_status st = ensure_fresh_lists(w);
    if (st != IDM_OK)
        return st;
    double t1 = idm_clock_seconds();
    idm__forces_compute(w);
    double t2 = idm_clock_seconds();
    w->timers.neighbour += t1 - t0;
    w->timers.force += t2 - t1;
    return check_overlap(w);
}

/* The fused sweep; `pending` selects whether the deferred half kick is
 * applied first. The step is lane_laws.h's, at width 1: the force kernel's
 * own. Returns the largest squared displacement since the last rebuild and
 * counts non-finite positions. */
static inline __attribute__((always_inline)) double
kick_drift(idm_world *restrict w, const bool pending, long *nonfinite)
{
    const int n = w->n;
    const idm__step_lanes c = idm__step_lanes_of(idm__step_constants(w));
    double *restrict x = w->x, *restrict y = w->y, *restrict vx = w->vx, *restrict vy = w->vy;
    const double *restrict fx = w->fx, *restrict fy = w->fy, *restrict inv_m = w->inv_m;
    const double *restrict xr = w->nb->x_ref, *restrict yr = w->nb->y_ref;
    double *restrict rec = w->nb->packed; /* the force pass's {x, y, vx, vy} records */
    double maxd2 = 0.0;
    long bad = 0;
#pragma omp parallel for schedule(static) reduction(max : maxd2) reduction(+ : bad) num_threads(w->threads) if (w->threads > 1)
    for (int i = 0; i < n; i++) {
        double ax, ay, nx = x[i], ny = y[i], ux = vx[i], uy = vy[i];
        idm__accelerations(&c, fx[i], fy[i], inv_m[i], &ax, &ay);
        idm__kick_drift(&c, ax, pending, &nx, &ux);
        idm__kick_drift(&c, ay, pending, &ny, &uy);
        vx[i] = ux;
        vy[i] = uy;
        x[i] = nx;
        y[i] = ny;
        rec[4 * i] = nx;
        rec[4 * i + 1] = ny;
        rec[4 * i + 2] = ux;
        rec[4 * i + 3] = uy;
        const double d2 = idm__length2(nx - xr[i], ny - yr[i]);
        maxd2 = d2 > maxd2 ? d2 : maxd2;
        bad += !(d2 < INFINITY);
    }
    *nonfinite = bad;
    w->nb->packed_fresh = true;
    return maxd2;
}

static void projectile_kick(idm_world *w, double h)
{
    idm_projectile *p = &w->proj;
    p->vx += h * p->fx * p->inv_m;
    if (w->gravity_x != 0) /* a tilt (world.h): apart, so an untilted run rounds as it always has */
        p->vx -= h * w->gravity_x;
    p->vy += h * (p->fy * p->inv_m - w->params.integration.gravity);
    if (w->omega)
        p->omega += h * p->torque * p->inv_inertia;
}

/* A step is kick (closing the deferred half kick), kick, drift with the
 * forces at the current positions. The first step of a call uses the
 * forces already computed (the separate sweep, kick_drift); every later one
 * computes them and integrates in the same pass (idm__forces_step), one
 * sweep over memory instead of two, on the records alone (x, y, vx, vy
 * are brought up to date at rebuilds and at the end); the call ends with a
 * force pass at the final positions, so that the world is left as the
 * separate scheme leaves it, bit for bit (tests/test_fused.c). */
idm_status idm_world_advance(idm_world *w, uint64_t steps)
{
    if (!w->nb->valid || w->step == 0) {
        idm_status st = idm_world_compute_forces(w);
        if (st != IDM_OK)
            return st;
    }
    const double dt = w->params.integration.dt, hdt = 0.5 * dt;
    const double skin = w->nb->skin;
    idm_projectile *p = &w->proj;
    /* with friction every step is the fused pass, the first one too: it is
     * the pass that advances the contacts' history (history.h), which a
     * force pass alone leaves as it is; the first step recomputes the
     * forces at the state the call starts from, to the same bits */
    const bool every_step_fused = w->nb->fric.model != IDM__TANGENTIAL_NONE;
    if (w->nb->presync && steps > 0) { /* the state before the last sync: the records and these */
        w->kick_pending = true;
        p->vx = w->nb->presync_proj[0];
        p->vy = w->nb->presync_proj[1];
        p->omega = w->nb->presync_proj[2];
        w->nb->state_in_records = true;
    }
    w->nb->presync = false;
    for (uint64_t s = 0; s < steps; s++) {
        long nonfinite = 0;
        double maxd2;
        if (s == 0 && !every_step_fused) {
            double t0 = idm_clock_seconds();
            maxd2 = w->kick_pending ? kick_drift(w, true, &nonfinite) : kick_drift(w, false, &nonfinite);
            w->timers.integrate += idm_clock_seconds() - t0;
        } else {
            /* the kick is pending from the previous step */
            double t0 = idm_clock_seconds();
            idm_status st = ensure_fresh_lists(w);
            if (st != IDM_OK)
                return st;
            double t1 = idm_clock_seconds();
            maxd2 = idm__forces_step(w, &nonfinite);
            w->timers.neighbour += t1 - t0;
            w->timers.force += idm_clock_seconds() - t1;
            st = check_overlap(w); /* of the positions the step started from */
            if (st != IDM_OK) {
                idm__records_unpack(w);
                return st;
            }
        }
        double pd = 0.0;
        if (p->active) {
            if (w->kick_pending)
                projectile_kick(w, hdt);
            projectile_kick(w, hdt);
            p->x += dt * p->vx;
            p->y += dt * p->vy;
            if (w->omega)
                p->theta += dt * p->omega;
            pd = hypot(p->x - w->nb->px_ref, p->y - w->nb->py_ref);
        }
        w->kick_pending = true;
        w->time += dt;
        w->step++;
        if (nonfinite) {
            idm__records_unpack(w);
            idm__neighbour_invalidate(w); /* let check_state name the grain */
            idm_status st = check_state(w);
            return st != IDM_OK ? st : idm_fail(IDM_ERR_UNSTABLE, "non-finite state at step %llu", (unsigned long long)w->step);
        }
        /* the list stays valid while no pair can have closed by a skin
         * (by a lone grain's clearance where one of them is lone); the lone
         * test goes first, every step: it also moves their x_ref */
        double gd = sqrt(maxd2);
        if (!idm__lone_grains_hold(w->nb, gd, pd) || 2.0 * gd > skin || gd + pd > skin)
            w->nb->valid = false;
    }
    idm__records_unpack(w);
    return steps > 0 ? idm_world_compute_forces(w) : IDM_OK;
}

void idm_world_sync(idm_world *w)
{
    if (!w->kick_pending)
        return;
    if (w->omega) {
        /* friction: every step recomputes its forces (idm_world_advance), so
         * the next one must see the state this sync closes, not the closed
         * one: the records keep it (made from x, v, omega first if stale) */
        idm__records_refresh(w);
        w->nb->presync = true;
        w->nb->presync_proj[0] = w->proj.vx;
        w->nb->presync_proj[1] = w->proj.vy;
        w->nb->presync_proj[2] = w->proj.omega;
    }
    /* the closing kick of the step's own functions (drag, when on, goes
     * with the opening kick), so that a sync between calls changes no bit
     * of the trajectory (tests/test_fused.c) */
    const idm__step_lanes c = idm__step_lanes_of(idm__step_constants(w));
    double *restrict vx = w->vx, *restrict vy = w->vy;
    const double *restrict fx = w->fx, *restrict fy = w->fy, *restrict inv_m = w->inv_m;
    const int n = w->n;
    /* an impact syncs at every series row (every 100 steps): serial, this
     * loop cost ~1 % of a 2-thread run (bench/NOTES.md round 20) */
#pragma omp parallel for schedule(static) num_threads(w->threads) if (w->threads > 1)
    for (int i = 0; i < n; i++) {
        double ax, ay;
        idm__accelerations(&c, fx[i], fy[i], inv_m[i], &ax, &ay);
        vx[i] = idm__kick_close(&c, ax, vx[i]);
        vy[i] = idm__kick_close(&c, ay, vy[i]);
    }
    if (w->omega) {
        double *restrict omega = w->omega;
        const double *restrict torque = w->torque, *restrict inv_i = w->inv_inertia;
#pragma omp parallel for schedule(static) num_threads(w->threads) if (w->threads > 1)
        for (int i = 0; i < n; i++)
            omega[i] = idm__kick_close(&c, torque[i] * inv_i[i], omega[i]);
    }
    if (w->proj.active)
        projectile_kick(w, c.hdt);
    w->kick_pending = false;
}

double idm_world_kinetic_energy(const idm_world *w)
{
    double e = 0.0;
    for (int i = 0; i < w->n; i++)
        e += 0.5 * (w->vx[i] * w->vx[i] + w->vy[i] * w->vy[i]) / w->inv_m[i];
    if (w->omega)
        for (int i = 0; i < w->n; i++)
            e += 0.5 * w->omega[i] * w->omega[i] / w->inv_inertia[i];
    return e;
}

double idm_world_max_speed(const idm_world *w)
{
    double m = 0.0;
    for (int i = 0; i < w->n; i++) {
        double v2 = w->vx[i] * w->vx[i] + w->vy[i] * w->vy[i];
        if (v2 > m)
            m = v2;
    }
    return sqrt(m);
}

static idm_status ensure_lists(idm_world *w)
{
    if (w->nb->valid)
        return IDM_OK;
    return idm__neighbour_rebuild(w);
}

/* The neighbours j > i of grain i, from its ELL rows (padding skipped):
 * every pair of the lists once. At most 256 (build_full_list). */
static int later_neighbours(const idm__neighbour *nb, uint32_t i, uint32_t js[256])
{
    const uint32_t s = i / IDM__LANES, l = i % IDM__LANES;
    int m = 0;
    for (uint32_t row = nb->slice_row[s]; row < nb->slice_row[s + 1]; row++) {
        const size_t q = (size_t)row * IDM__LANES + l;
        const uint32_t j = idm__rec_grain(nb->ell_rec[q]);
        if (nb->ell_rs[q] > 0 && j > i)
            js[m++] = j;
    }
    return m;
}

void idm_world_contact_stats(idm_world *w, long *contacts, double *mean_overlap, double *max_overlap)
{
    *contacts = 0;
    *mean_overlap = 0.0;
    *max_overlap = 0.0;
    if (ensure_lists(w) != IDM_OK)
        return;
    const idm__neighbour *nb = w->nb;
    uint32_t js[256];
    double sum = 0.0;
    for (int i = 0; i < w->n; i++) {
        const int m = later_neighbours(nb, (uint32_t)i, js);
        for (int p = 0; p < m; p++) {
            const uint32_t j = js[p];
            double ov = w->r[i] + w->r[j] - hypot(w->x[i] - w->x[j], w->y[i] - w->y[j]);
            if (ov > 0) {
                (*contacts)++;
                sum += ov;
                if (ov > *max_overlap)
                    *max_overlap = ov;
            }
        }
    }
    if (*contacts)
        *mean_overlap = sum / (double)*contacts;
}

long idm_world_list_contacts(idm_world *w, uint32_t *pairs, long cap)
{
    if (ensure_lists(w) != IDM_OK)
        return -1;
    const idm__neighbour *nb = w->nb;
    uint32_t js[256];
    long count = 0;
    for (int i = 0; i < w->n; i++) {
        const int m = later_neighbours(nb, (uint32_t)i, js);
        for (int p = 0; p < m; p++) {
            const uint32_t j = js[p];
            double dx = w->x[i] - w->x[j], dy = w->y[i] - w->y[j], rs = w->r[i] + w->r[j];
            if (dx * dx + dy * dy < rs * rs) {
                if (count < cap) {
                    uint32_t a = w->id[i], b = w->id[j];
                    pairs[2 * count] = a < b ? a : b;
                    pairs[2 * count + 1] = a < b ? b : a;
                }
                count++;
            }
        }
    }
    return count;
}

idm_status idm_world_contact_pressure(idm_world *w, double *pressure)
{
    idm_status st = ensure_lists(w);
    if (st != IDM_OK)
        return st;
    const idm__neighbour *nb = w->nb;
    const double k_ref = idm_engine_k_ref(&w->params) * w->k_scale;
    const double r_ref = w->params.material.grain_diameter / 4.0;
    uint32_t js[256];
    for (int i = 0; i < w->n; i++)
        pressure[i] = 0.0;
    for (int i = 0; i < w->n; i++) {
        const int m = later_neighbours(nb, (uint32_t)i, js);
        for (int p = 0; p < m; p++) {
            const uint32_t j = js[p];
            double ov = w->r[i] + w->r[j] - hypot(w->x[i] - w->x[j], w->y[i] - w->y[j]);
            if (ov > 0) {
                double k = idm_pair_stiffness(k_ref, r_ref, w->params.contact.stiffness, w->r[i], w->r[j]);
                double f = k * ov * sqrt(ov);
                pressure[i] += f;
                pressure[j] += f;
            }
        }
    }
    for (int i = 0; i < w->n; i++)
        pressure[i] /= 2.0 * 3.14159265358979323846 * w->r[i];
    return IDM_OK;
}
