/* Two-body collisions through the full engine (world, neighbour list, force
 * pass), not a separate integrator: what they measure is what impacts use.
 * Contact start and end are located between steps by linear interpolation
 * of the gap, so t_c is resolved far below one time step.
 *
 * The bodies are placed so that, flying free, they would touch after a
 * gap of 1 % of their contact distance with the line of centres exactly
 * along x (along y for the floor), whatever the tangential speed: the
 * normal at contact is then the one asked for. */
#include "impactdem/collide.h"

#include <math.h>

#include "core/fail.h"
#include "core/world_internal.h" /* the engine's own check reads the state directly */
#include "impactdem/world.h"

typedef struct body {
    double x, y, vx, vy, omega, r, m, inertia;
    double fx, fy; /* the contact force at (x, y) */
} body;

/* grain 1 and 2 by id (the world re-sorts its grains) */
static void read_bodies(const idm_world *w, bool wall, body *b1, body *b2)
{
    for (int i = 0; i < w->n; i++) {
        body *b = w->id[i] == 0 ? b1 : b2;
        b->x = w->x[i];
        b->y = w->y[i];
        b->vx = w->vx[i];
        b->vy = w->vy[i];
        b->omega = w->omega ? w->omega[i] : 0.0;
        b->fx = w->fx[i];
        b->fy = w->fy[i];
    }
    if (wall)
        *b2 = (body){0};
}

static double kinetic(const body *b)
{
    return 0.5 * b->m * (b->vx * b->vx + b->vy * b->vy) + 0.5 * b->inertia * b->omega * b->omega;
}

/* the gap between the surfaces (negative: overlap) */
static double gap_of(const body *b1, const body *b2, bool wall)
{
    if (wall)
        return b1->y - b1->r;
    return hypot(b1->x - b2->x, b1->y - b2->y) - (b1->r + b2->r);
}

idm_status idm_collide_oblique(const idm_params *p_in, const idm_oblique *o, idm_oblique_result *out)
{
    if (!(o->v_n > 0) || !isfinite(o->v_n) || !isfinite(o->v_t) || !isfinite(o->omega1) || !isfinite(o->omega2))
        return idm_fail(IDM_ERR_ARGUMENT, "collision: the normal speed must be positive and finite, the tangential "
                        "speed and the spins finite (got v_n = %g, v_t = %g m/s)", o->v_n, o->v_t);
    idm_params p = *p_in;
    p.integration.gravity = 0.0;
    p.integration.threads = 1;
    const double d1 = o->d1 > 0 ? o->d1 : p.material.grain_diameter;
    const double d2 = o->d2 > 0 ? o->d2 : p.material.grain_diameter;
    const double box = 100.0 * (d1 + d2), cx = 0.5 * box, cy = 0.5 * box;
    idm_world *w;
    idm_status st = idm_world_create(&w, &p, box, box, 2);
    if (st != IDM_OK)
        return st;
    const double kappa = idm_params_inertia_factor(&p);
    body b1 = {.r = 0.5 * d1, .m = idm_params_grain_mass(&p, d1)}, b2 = {.r = 0.5 * d2, .m = idm_params_grain_mass(&p, d2)};
    b1.inertia = kappa * b1.m * b1.r * b1.r;
    b2.inertia = kappa * b2.m * b2.r * b2.r;
    /* With friction the contact starts in the middle of a step: placed to
     * touch exactly at a step, the first overlap would be round-off, the
     * Mindlin spring k_t a (a = sqrt(R_eff xi)) nearly nothing, and the
     * slip's reset of the history (Luding's rule, LAMMPS's) -(mu |F_n| -
     * eta v_t) / (k_t a) so large that the next step's friction turns
     * round (docs/model.md, "Friction"). A contact in a bed starts at a
     * random phase; the frictionless law keeps the placement its measured
     * e_n and t_c were made with. */
    const double rs = b1.r + b2.r, dt_step = p.integration.dt;
    double t0 = 0.01 * (o->wall ? b1.r : rs) / o->v_n;
    if (idm_params_friction_on(&p))
        t0 = (floor(t0 / dt_step) + 0.5) * dt_step;
    /* the normal n from the other body to grain 1 and the tangent t = z x n */
    double nx, ny;
    if (o->wall) {
        nx = 0.0, ny = 1.0; /* t = (-1, 0) */
        b1.vx = -o->v_t, b1.vy = -o->v_n;
        b1.x = cx - b1.vx * t0, b1.y = b1.r - b1.vy * t0;
    } else {
        nx = -1.0, ny = 0.0; /* grain 1 on the left: t = (0, -1) */
        const double f1 = b2.m / (b1.m + b2.m), f2 = -b1.m / (b1.m + b2.m); /* centre of mass at rest */
        const double ux = o->v_n, uy = -o->v_t; /* grain 1's velocity relative to grain 2 */
        b1.vx = f1 * ux, b1.vy = f1 * uy, b2.vx = f2 * ux, b2.vy = f2 * uy;
        b1.x = cx - b1.r - b1.vx * t0, b1.y = cy - b1.vy * t0;
        b2.x = cx + b2.r - b2.vx * t0, b2.y = cy - b2.vy * t0;
    }
    b1.omega = o->omega1;
    b2.omega = o->wall ? 0.0 : o->omega2;
    const double tx = -ny, ty = nx;
    st = idm_world_add_grain(w, b1.x, b1.y, b1.vx, b1.vy, b1.r, 0);
    if (st == IDM_OK && !o->wall)
        st = idm_world_add_grain(w, b2.x, b2.y, b2.vx, b2.vy, b2.r, 1);
    if (st == IDM_OK)
        st = idm_world_set_grain_spin(w, 0, 0.0, b1.omega);
    if (st == IDM_OK && !o->wall)
        st = idm_world_set_grain_spin(w, 1, 0.0, b2.omega);
    if (st != IDM_OK) {
        idm_world_destroy(w);
        return st;
    }
    const bool turns = w->omega != NULL;
    if (!turns)
        b1.omega = b2.omega = 0.0; /* frictionless: spins are never used (world.h) */
    const body first = b1, second = b2;
    const double e0 = kinetic(&b1) + (o->wall ? 0.0 : kinetic(&b2));
    const double px0 = b1.m * b1.vx + b2.m * b2.vx, py0 = b1.m * b1.vy + b2.m * b2.vy;
    const double l0 = b1.m * (b1.x * b1.vy - b1.y * b1.vx) + b2.m * (b2.x * b2.vy - b2.y * b2.vx) +
                      b1.inertia * b1.omega + b2.inertia * b2.omega;
    const double p_scale = b1.m * hypot(b1.vx, b1.vy), l_scale = p_scale * b1.r;
    const double dt = p.integration.dt;
    double t_start = NAN, t_end = NAN, max_ov = 0.0, drift = 0.0, ldrift = 0.0, jn = 0.0, jt = 0.0;
    double prev_gap = gap_of(&b1, &b2, o->wall), prev_t = 0.0;
    long steps = 0, limit = (long)(1.0 / dt); /* one simulated second at most */
    while (steps < limit) {
        st = idm_world_advance(w, 1);
        if (st != IDM_OK)
            break;
        steps++;
        idm_world_sync(w);
        read_bodies(w, o->wall, &b1, &b2);
        const double gap = gap_of(&b1, &b2, o->wall), t = w->time;
        /* the impulse on grain 1 in the frame of each step: each force the
         * engine computes moves the velocity by force x dt (two half kicks) */
        double mx = nx, my = ny;
        if (!o->wall) {
            const double d = hypot(b1.x - b2.x, b1.y - b2.y);
            mx = (b1.x - b2.x) / d, my = (b1.y - b2.y) / d;
        }
        jn += (b1.fx * mx + b1.fy * my) * dt;
        jt += (-b1.fx * my + b1.fy * mx) * dt;
        if (!o->wall) {
            const double px = b1.m * b1.vx + b2.m * b2.vx, py = b1.m * b1.vy + b2.m * b2.vy;
            const double l = b1.m * (b1.x * b1.vy - b1.y * b1.vx) + b2.m * (b2.x * b2.vy - b2.y * b2.vx) +
                             b1.inertia * b1.omega + b2.inertia * b2.omega;
            drift = fmax(drift, hypot(px - px0, py - py0) / p_scale);
            ldrift = fmax(ldrift, fabs(l - l0) / l_scale);
        }
        max_ov = fmax(max_ov, -gap);
        if (isnan(t_start) && gap < 0)
            t_start = prev_t + (t - prev_t) * prev_gap / (prev_gap - gap);
        if (!isnan(t_start) && gap >= 0 && prev_gap < 0) {
            t_end = prev_t + (t - prev_t) * (-prev_gap) / (gap - prev_gap);
            break;
        }
        prev_gap = gap;
        prev_t = t;
    }
    if (st == IDM_OK && isnan(t_end))
        st = idm_fail(IDM_ERR_UNSTABLE, "the bodies did not separate within %ld steps", limit);
    if (st == IDM_OK) {
        /* the relative velocity of the centres and the contact point's slip
         * before, along the normal of the contact's start, and after, along
         * the line of centres as the contact ends (the line turns by ~v_t
         * t_c / (R_1 + R_2) during a contact, which in the frame of the
         * start would move a part of v_t into a slow v_n) */
        double mx = nx, my = ny;
        if (!o->wall) {
            const double dx = b1.x - b2.x, dy = b1.y - b2.y, d = hypot(dx, dy);
            mx = dx / d, my = dy / d;
        }
        const double ux0 = first.vx - second.vx, uy0 = first.vy - second.vy;
        const double ux1 = b1.vx - b2.vx, uy1 = b1.vy - b2.vy;
        const double vn0 = ux0 * nx + uy0 * ny, vn1 = ux1 * mx + uy1 * my;
        const double vt0 = ux0 * tx + uy0 * ty, vt1 = -ux1 * my + uy1 * mx;
        const double r2 = o->wall ? 0.0 : b2.r;
        const double slip0 = vt0 - (first.r * first.omega + r2 * second.omega);
        const double slip1 = vt1 - (b1.r * b1.omega + r2 * b2.omega);
        out->e_n = -vn1 / vn0;
        out->e_t = slip0 != 0.0 ? -slip1 / slip0 : NAN;
        out->vt_ratio = vt0 != 0.0 ? vt1 / vt0 : NAN;
        out->omega1 = b1.omega;
        out->omega2 = o->wall ? 0.0 : b2.omega;
        out->impulse_ratio = -jt / jn;
        out->t_c = t_end - t_start;
        out->max_overlap = max_ov;
        out->energy_ratio = (kinetic(&b1) + (o->wall ? 0.0 : kinetic(&b2))) / e0;
        out->momentum_drift = drift;
        out->angular_drift = ldrift;
        out->steps = steps;
    }
    idm_world_destroy(w);
    return st;
}

idm_status idm_collide(const idm_params *p, double v_rel, double d1, double d2, idm_collision *out)
{
    if (!(v_rel > 0) || !isfinite(v_rel))
        return idm_fail(IDM_ERR_ARGUMENT, "collision speed must be positive and finite (got %g m/s)", v_rel);
    idm_oblique_result r;
    idm_status st = idm_collide_oblique(p, &(idm_oblique){.v_n = v_rel, .d1 = d1, .d2 = d2}, &r);
    if (st != IDM_OK)
        return st;
    out->e_n = r.e_n;
    out->t_c = r.t_c;
    out->max_overlap = r.max_overlap;
    out->energy_ratio = r.energy_ratio;
    out->momentum_drift = r.momentum_drift;
    out->steps = r.steps;
    return IDM_OK;
}
