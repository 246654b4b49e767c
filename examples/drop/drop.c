/* A custom drop experiment written against impactdem's public headers
 * alone, linking only the engine (impactdem::engine, or pkg-config's
 * impactdem-engine): no files, no HDF5, no cairo.
 *
 * A bed of grains is laid out on a loose triangular lattice and left to settle
 * under gravity, softened and with a viscous drag (the modifiers bed
 * preparation uses: a stiffness scale, which allows a longer time step,
 * and a drag rate); then the true law is restored, a disk of diameter
 * 8 d_g is thrown onto the middle of the surface at 1 m/s, and the
 * program follows it until it comes to rest. It prints the depth it reached, the time it took and the
 * grains it touched at the end.
 *
 *   drop [GRAINS_ACROSS [THREADS]]      (default 30 across, 1 thread)
 *
 * Exit 0 when the projectile came to rest inside the bed, 1 otherwise.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "impactdem/impactdem.h"

/* Highest grain top (y + r) within `half` of x = xc: the surface there. */
static double surface_near(const idm_world_state *s, double xc, double half)
{
    double top = 0.0;
    for (int i = 0; i < s->n; i++)
        if (fabs(s->x[i] - xc) < half && s->y[i] + s->r[i] > top)
            top = s->y[i] + s->r[i];
    return top;
}

static int fail(const char *what, idm_status st)
{
    fprintf(stderr, "drop: %s: %s: %s\n", what, idm_status_name(st), idm_last_error());
    return 1;
}

int main(int argc, char **argv)
{
    const int across = argc > 1 ? atoi(argv[1]) : 30, rows = across;
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = argc > 2 ? atoi(argv[2]) : 1;
    idm_status st = idm_params_validate(&p);
    if (across < 10 || st != IDM_OK)
        return fail("parameters (GRAINS_ACROSS >= 10)", st != IDM_OK ? st : IDM_ERR_ARGUMENT);

    /* grains of 0.9-1.1 d_g on a triangular lattice of pitch 1.12 d_g: no
     * two touch, and the bed they settle into is dense and stable */
    const double dg = p.material.grain_diameter, pitch = 1.12 * dg, row_h = 0.5 * sqrt(3.0) * pitch;
    const double width = (across + 0.5) * pitch;
    idm_world *w;
    if ((st = idm_world_create(&w, &p, width, 2.0 * rows * row_h, across * rows)) != IDM_OK)
        return fail("world", st);
    uint32_t id = 0;
    for (int j = 0; j < rows; j++)
        for (int i = 0; i < across; i++, id++) {
            const double d = dg * (0.9 + 0.2 * (double)((id * 2654435761u) % 1000) / 999.0);
            st = idm_world_add_grain(w, (i + 0.5 + 0.5 * (j % 2)) * pitch, 0.5 * pitch + j * row_h, 0.0, 0.0, 0.5 * d, id);
            if (st != IDM_OK)
                return fail("grain", st);
        }

    /* settle with a drag of 50 /s, softened: 60 ms at a hundredth of the
     * stiffness with 5 times the time step (contacts last 0.01^-0.4 = 6
     * times longer), 5 ms at a tenth with 2.5 times, 3 ms of the true law
     * (a single jump to it would release the soft overlaps' energy at
     * once), then 1 ms without drag */
    const uint64_t per_ms = (uint64_t)(1e-3 / p.integration.dt + 0.5);
    const double stage_k[3] = {0.01, 0.1, 1.0}, stage_dt[3] = {5.0, 2.5, 1.0}, stage_ms[3] = {60, 5, 3};
    idm_world_set_drag(w, 50.0);
    for (int k = 0; k < 3; k++) {
        idm_world_set_stiffness_scale(w, stage_k[k]);
        idm_world_set_time_step(w, stage_dt[k] * p.integration.dt);
        if ((st = idm_world_advance(w, (uint64_t)(stage_ms[k] / stage_dt[k] * per_ms))) != IDM_OK)
            return fail("settling", st);
    }
    idm_world_set_drag(w, 0.0);
    if ((st = idm_world_advance(w, per_ms)) != IDM_OK)
        return fail("settling", st);
    idm_world_sync(w);
    idm_world_state s = idm_world_get_state(w);
    const double d = 8.0 * dg, xc = 0.5 * width;
    const double surface = surface_near(&s, xc, d);
    printf("drop: %d grains settled, surface at %.2f mm, kinetic energy %.3g J\n", s.n, 1e3 * surface,
           idm_world_kinetic_energy(w));

    /* throw: touching the surface at 1 m/s, followed in 0.1 ms blocks */
    idm_world_set_projectile(w, xc, surface + 0.5 * d + 0.05 * dg, 0.0, -1.0, d, p.material.grain_density);
    const double t0 = s.time;
    double depth = 0.0, t_max = 0.0, t = 0.0;
    int resting = 0;
    while (t < 0.2 && resting < 20) { /* at rest: 2 ms below 5 mm/s */
        if ((st = idm_world_advance(w, per_ms / 10)) != IDM_OK)
            return fail("impact", st);
        idm_world_sync(w);
        s = idm_world_get_state(w);
        t = s.time - t0;
        const double z = surface - (s.proj.y - s.proj.r);
        if (z > depth) {
            depth = z;
            t_max = t;
        }
        resting = fabs(s.proj.vy) < 5e-3 ? resting + 1 : 0;
    }
    const idm_world_stats stats = idm_world_get_stats(w);
    printf("drop: d = %.0f mm at 1 m/s: depth %.3f mm (%.3f d) at %.2f ms, %s after %.1f ms; "
           "%d grains touching it; %llu steps, %llu neighbour rebuilds\n",
           1e3 * d, 1e3 * depth, depth / d, 1e3 * t_max, resting >= 20 ? "at rest" : "still moving", 1e3 * t,
           s.proj.contacts, (unsigned long long)s.step, (unsigned long long)stats.rebuilds);
    const int ok = resting >= 20 && depth > 0.0 && depth < surface && isfinite(depth);
    idm_world_destroy(w);
    return ok ? 0 : 1;
}
