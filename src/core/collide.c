/* Two-grain collision through the full engine (world, neighbour list, force
 * pass), not a separate integrator: what it measures is what impacts use.
 * Contact start and end are located between steps by linear interpolation
 * of the gap, so t_c is resolved far below one time step. */
#include "impactdem/collide.h"

#include <math.h>

#include "core/fail.h"
#include "impactdem/world.h"

idm_status idm_collide(const idm_params *p_in, double v_rel, double d1, double d2, idm_collision *out)
{
    if (!(v_rel > 0) || !isfinite(v_rel))
        return idm_fail(IDM_ERR_ARGUMENT, "collision speed must be positive and finite (got %g m/s)", v_rel);
    idm_params p = *p_in;
    p.integration.gravity = 0.0;
    p.integration.threads = 1;
    const double box = 100.0 * (d1 + d2);
    idm_world *w;
    idm_status st = idm_world_create(&w, &p, box, box, 2);
    if (st != IDM_OK)
        return st;
    const double r1 = 0.5 * d1, r2 = 0.5 * d2, gap0 = 0.01 * (r1 + r2);
    const double m1 = idm_params_grain_mass(&p, d1), m2 = idm_params_grain_mass(&p, d2);
    /* centre-of-mass frame: total momentum zero */
    const double v1 = v_rel * m2 / (m1 + m2), v2 = -v_rel * m1 / (m1 + m2);
    idm_world_add_grain(w, 0.5 * box - r1 - 0.5 * gap0, 0.5 * box, v1, 0.0, r1, 0);
    idm_world_add_grain(w, 0.5 * box + r2 + 0.5 * gap0, 0.5 * box, v2, 0.0, r2, 1);
    const double e0 = 0.5 * m1 * v1 * v1 + 0.5 * m2 * v2 * v2;
    const double p_scale = m1 * fabs(v1);
    const double dt = p.integration.dt;
    double t_start = NAN, t_end = NAN, max_ov = 0.0, drift = 0.0;
    double prev_gap = gap0, prev_t = 0.0;
    long steps = 0, limit = (long)(1.0 / dt); /* one simulated second at most */
    while (steps < limit) {
        st = idm_world_advance(w, 1);
        if (st != IDM_OK)
            break;
        steps++;
        idm_world_sync(w);
        const idm_world_state ws = idm_world_get_state(w);
        int a = ws.id[0] == 0 ? 0 : 1, b = 1 - a;
        double gap = fabs(ws.x[b] - ws.x[a]) - (r1 + r2);
        double t = ws.time;
        double mom = ws.vx[a] * m1 + ws.vx[b] * m2;
        if (fabs(mom) / p_scale > drift)
            drift = fabs(mom) / p_scale;
        if (-gap > max_ov)
            max_ov = -gap;
        if (isnan(t_start) && gap < 0)
            t_start = prev_t + (t - prev_t) * prev_gap / (prev_gap - gap);
        if (!isnan(t_start) && gap >= 0 && prev_gap < 0) {
            t_end = prev_t + (t - prev_t) * (-prev_gap) / (gap - prev_gap);
            /* run a few more steps so both grains are free, then measure */
            break;
        }
        prev_gap = gap;
        prev_t = t;
    }
    if (st == IDM_OK && isnan(t_end))
        st = idm_fail(IDM_ERR_UNSTABLE, "the grains did not separate within %ld steps", limit);
    if (st == IDM_OK) {
        idm_world_sync(w);
        const idm_world_state ws = idm_world_get_state(w);
        int a = ws.id[0] == 0 ? 0 : 1, b = 1 - a;
        double u1 = ws.vx[a], u2 = ws.vx[b];
        out->e_n = (u2 - u1) / v_rel;
        out->t_c = t_end - t_start;
        out->max_overlap = max_ov;
        out->energy_ratio = (0.5 * m1 * u1 * u1 + 0.5 * m2 * u2 * u2) / e0;
        out->momentum_drift = drift;
        out->steps = steps;
    }
    idm_world_destroy(w);
    return st;
}
