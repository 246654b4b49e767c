/* Bed preparation by sedimentation: the protocol of include/impactdem/prepare.h.
 *
 * Why the accelerated stage cannot change the result: frictionless disks
 * settle into a random packing whose structure is set by geometry, not by
 * the contact stiffness, as long as overlaps stay tiny (here < 1e-3 d_g with
 * the softened law against ~1e-5 d_g with the true one); and the final
 * stages run the true law and time step, so the bed that impacts see is in
 * equilibrium under exactly the model of the impact runs.
 */
#include "impactdem/prepare.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <limits.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "core/fail.h"
#include "impactdem/version.h"
#include "run/checkpoint.h"
#include "util/clock.h"
#include "util/rng.h"

int idm_prepare_grains_for_height(const idm_params *p, double width, double height, double phi)
{
    const double a = p->bed.diameter_min, b = p->bed.diameter_max, dg = p->material.grain_diameter;
    const double mean_d2 = (a * a + a * b + b * b) / 3.0 * dg * dg; /* <d^2>, d uniform in [a, b] */
    const double n = floor(phi * width * height / (M_PI / 4.0 * mean_d2) + 0.5);
    /* a count past int (a plan's metre-wide beds) saturates, for the callers' range checks to refuse */
    if (!(n >= 0))
        return 0;
    return n < (double)INT_MAX ? (int)n : INT_MAX;
}

/* Stage A: rows 1.22 d_max apart (no overlap between rows), grains along a
 * row separated by random gaps whose mean sets the fill fraction. */
static idm_status place_rain(idm_world *w, const idm_params *p, int grains, idm_rng *rng, double *top)
{
    const double width = idm_world_get_state(w).width;
    const double dg = p->material.grain_diameter;
    const double dmin = p->bed.diameter_min * dg, dmax = p->bed.diameter_max * dg;
    const double row_h = 1.02 * dmax;
    const double mean_d = 0.5 * (dmin + dmax);
    const double mean_area = M_PI / 4.0 * (dmin * dmin + dmin * dmax + dmax * dmax) / 3.0;
    /* fill = mean_area / (row_h * (mean_d + mean_gap)) */
    double mean_gap = mean_area / (p->bed.fill_fraction * row_h) - mean_d;
    if (mean_gap < 0.02 * dg)
        mean_gap = 0.02 * dg;
    int placed = 0, row = 0;
    double y = 0.5 * row_h + 0.01 * dg;
    while (placed < grains) {
        double x = idm_rng_range(rng, 0.0, 2.0 * mean_gap); /* random row offset */
        double r_prev = 0.0;
        for (;;) {
            double r = 0.5 * idm_rng_range(rng, dmin, dmax);
            double gap = idm_rng_range(rng, 0.0, 2.0 * mean_gap);
            double cx = (r_prev == 0.0 ? x + r + 0.01 * dg : x + r_prev + gap + r);
            if (cx + r > width - 0.01 * dg)
                break;
            double vx = idm_rng_range(rng, -0.01, 0.01), vy = idm_rng_range(rng, -0.01, 0.01);
            idm_status st = idm_world_add_grain(w, cx, y, vx, vy, r, (uint32_t)placed);
            if (st != IDM_OK)
                return st;
            placed++;
            x = cx;
            r_prev = r;
            if (placed == grains)
                break;
        }
        if (++row > 10 * grains + 10)
            return idm_fail(IDM_ERR_CONFIG, "the box (width %g m) is too narrow for one grain", width);
        y += row_h;
    }
    *top = y + 0.5 * row_h;
    return IDM_OK;
}

typedef struct stage_state {
    const idm_params *p;
    idm_world *w;
    idm_prepare_callback callback;
    void *user;
    double t_start_wall;       /* this invocation's start                  */
    idm__prep_state ps;        /* where the protocol is: what a checkpoint keeps */
    const char *checkpoint;    /* NULL: none                               */
    const char *key;
    double t_last_checkpoint;
} stage_state;

/* false: the callback asks to stop */
static bool report(stage_state *s, const char *stage, double ke, double vmax)
{
    if (!s->callback)
        return true;
    idm_prepare_progress pr = {stage, s->ps.sim_time, s->ps.steps, ke, vmax,
                               s->ps.wall_before + idm_clock_seconds() - s->t_start_wall};
    return s->callback(s->user, &pr);
}

static idm_status save_checkpoint(stage_state *s)
{
    idm__prep_state ps = s->ps;
    ps.wall_before += idm_clock_seconds() - s->t_start_wall;
    s->t_last_checkpoint = idm_clock_seconds();
    return idm__checkpoint_save_prep(s->checkpoint, s->w, &ps, s->key);
}

/* Advance in chunks from the stage's start (s->ps.stage_t0); stop when the
 * rest criteria hold after min_time, or at max_time. A checkpoint is taken
 * only where the stage goes on, so that a resumed stage takes the same
 * chunks as one never stopped. */
static idm_status run_stage(stage_state *s, const char *stage, uint64_t chunk, double min_time, double max_time,
                            double ke_below, double vmax_below, bool *reached)
{
    idm_world *w = s->w;
    const double t0 = s->ps.stage_t0;
    const double every = 60.0 * s->p->impact.checkpoint_minutes;
    *reached = false;
    while (idm_world_get_state(w).time - t0 < max_time) {
        uint64_t before = idm_world_get_state(w).step;
        idm_status st = idm_world_advance(w, chunk);
        const idm_world_state ws = idm_world_get_state(w);
        s->ps.steps += ws.step - before;
        s->ps.sim_time += (double)(ws.step - before) * idm_world_get_params(w)->integration.dt;
        if (st != IDM_OK)
            return st;
        idm_world_sync(w);
        double ke = idm_world_kinetic_energy(w) / (ws.n ? ws.n : 1), vmax = idm_world_max_speed(w);
        bool go_on = report(s, stage, ke, vmax);
        if (ws.time - t0 >= min_time && ke < ke_below && vmax < vmax_below) {
            *reached = true; /* a stop asked for now is met at the next chunk */
            return IDM_OK;
        }
        bool saved = false;
        if (s->checkpoint && (!go_on || (every > 0 && idm_clock_seconds() - s->t_last_checkpoint >= every))) {
            st = save_checkpoint(s);
            if (st != IDM_OK)
                return st;
            saved = true;
        }
        if (!go_on)
            return idm_fail(IDM_ERR_INTERRUPTED, "bed preparation stopped in its %s stage at t = %.4g s (%llu steps)%s",
                            stage, s->ps.sim_time, (unsigned long long)s->ps.steps,
                            saved ? "; its checkpoint is saved and the same command resumes it" : "");
    }
    return IDM_OK;
}

/* Stage C's decades: each stiffness with its own time step (dt ~ k^{-2/5})
 * and a strong drag that removes the elastic energy the stiffer law
 * releases; a single jump injects (k_true/k_soft) times the stored energy
 * and the bed takes ~100x longer to calm down (measured). Grains are nearly
 * at rest: contacts are long (v^-1/5) and the stiffest linearised contact
 * has omega dt < 1 at 5 dt, so the quench may use it. */
static void start_decade(stage_state *s, double k_now)
{
    const idm_params *p = s->p;
    idm_world_set_time_step(s->w, fmin(p->bed.prep_dt, 5.0 * p->integration.dt * pow(k_now, -0.4)));
    idm_world_set_stiffness_scale(s->w, k_now);
    idm_world_set_drag(s->w, 5.0 * p->bed.prep_drag);
    s->ps.stage = 1;
    s->ps.stage_t0 = idm_world_get_state(s->w).time;
}

/* Stage D: the true model, nothing added. */
static void start_relax(stage_state *s)
{
    idm_world_set_time_step(s->w, s->p->integration.dt);
    idm_world_set_drag(s->w, 0.0);
    s->ps.t_harden = s->ps.sim_time - s->ps.t_sediment;
    s->ps.stage = 2;
    s->ps.stage_t0 = idm_world_get_state(s->w).time;
}

/* What a checkpoint must have been saved for: every parameter the
 * preparation depends on (not the thread count: any partition gives the
 * same bits), the box width and the grain count. */
static char *preparation_key(const idm_params *p, double width, int grains)
{
    size_t cap = 16384, len = 0;
    char *key = malloc(cap);
    if (!key)
        return NULL;
    len += (size_t)snprintf(key, cap, "width = %.17g\ngrains = %d\n", width, grains);
    const char *section, *name;
    char value[64];
    for (int i = 0; idm_params_entry(p, i, &section, &name, value, sizeof value); i++) {
        if (strcmp(section, "impact") == 0 || (strcmp(section, "integration") == 0 && strcmp(name, "threads") == 0))
            continue;
        int k = snprintf(key + len, cap - len, "%s.%s = %s\n", section, name, value);
        if (k < 0 || (size_t)k >= cap - len) {
            free(key);
            return NULL;
        }
        len += (size_t)k;
    }
    return key;
}

/* A new preparation: the rain (stage A), then stage B's softened world. */
static idm_status start_fresh(const idm_params *p, const idm_params *soft, double width, int grains,
                              idm_world **out, idm__prep_state *ps)
{
    idm_rng rng;
    idm_rng_seed(&rng, p->bed.seed);
    const double g = p->integration.gravity, dg = p->material.grain_diameter;
    const double est_height = grains * (M_PI / 4 * dg * dg) / (0.83 * width);
    idm_world *w;
    idm_status st = idm_world_create(&w, soft, width, 1.5 * est_height + 10 * dg, grains);
    if (st != IDM_OK)
        return st;
    double rain_top = 0.0;
    st = place_rain(w, p, grains, &rng, &rain_top);
    if (st != IDM_OK) {
        idm_world_destroy(w);
        return st;
    }
    idm_world_set_stiffness_scale(w, p->bed.prep_stiffness_factor);
    idm_world_set_drag(w, p->bed.prep_drag);
    memset(ps, 0, sizeof *ps);
    ps->stage_t0 = idm_world_get_state(w).time;
    /* the top row must fall the compaction distance: twice the free-fall time */
    double fall = fmax(rain_top - est_height, dg);
    ps->t_fall = 2.0 * sqrt(2.0 * fall / (g > 0 ? g : 1.0)) + 1.0 / (p->bed.prep_drag > 0 ? p->bed.prep_drag : 1.0);
    *out = w;
    return IDM_OK;
}

idm_status idm_bed_prepare(const idm_params *p, double width, int grains, idm_bed *out,
                           idm_prepare_callback callback, void *user)
{
    return idm_bed_prepare_resumable(p, width, grains, NULL, out, callback, user);
}

idm_status idm_bed_prepare_resumable(const idm_params *p, double width, int grains, const char *checkpoint,
                                     idm_bed *out, idm_prepare_callback callback, void *user)
{
    memset(out, 0, sizeof *out);
    if (grains < 1)
        return idm_fail(IDM_ERR_CONFIG, "a bed needs at least one grain (got %d)", grains);
    if (!(width > 4 * p->bed.diameter_max * p->material.grain_diameter))
        return idm_fail(IDM_ERR_CONFIG, "box width %g m is too narrow: it must exceed 4 d_max = %g m (4 x "
                                        "bed.diameter_max %g x material.grain_diameter %g m)", width,
                        4 * p->bed.diameter_max * p->material.grain_diameter, p->bed.diameter_max,
                        p->material.grain_diameter);
    const double t_wall0 = idm_clock_seconds();
    char *key = checkpoint ? preparation_key(p, width, grains) : NULL;
    if (checkpoint && !key)
        return idm_fail(IDM_ERR_MEMORY, "out of memory naming the preparation of checkpoint '%s'", checkpoint);
    /* stage B parameters: soft law, longer step, drag */
    idm_params soft = *p;
    soft.integration.dt = p->bed.prep_dt;
    idm_world *w = NULL;
    idm__prep_state ps;
    struct stat info; /* a file there, even one we cannot read, is resumed or refused, never overwritten */
    idm_status st;
    if (checkpoint && stat(checkpoint, &info) == 0) {
        st = idm__checkpoint_load_prep(checkpoint, &soft, key, &w, &ps);
    } else {
        st = start_fresh(p, &soft, width, grains, &w, &ps);
    }
    if (st != IDM_OK) {
        free(key);
        return st;
    }
    const double g = p->integration.gravity, dg = p->material.grain_diameter;
    stage_state s = {p, w, callback, user, t_wall0, ps, checkpoint, key, t_wall0};
    bool reached;
    if (s.ps.stage == 0) {
        const double m_g = idm_params_grain_mass(p, dg);
        const double soft_ke = 1e-3 * m_g * g * dg; /* a thousandth of a grain's lift energy */
        st = run_stage(&s, "sediment", 2000, s.ps.t_fall, p->bed.max_time, soft_ke, 1e-2, &reached);
        if (st != IDM_OK)
            goto done;
        s.ps.t_sediment = s.ps.sim_time;
        s.ps.steps_sediment = s.ps.steps;
        const double k_scale = idm_world_get_state(w).k_scale;
        if (k_scale < 1.0)
            start_decade(&s, fmin(1.0, 10.0 * k_scale));
        else
            start_relax(&s);
    }
    while (s.ps.stage == 1) {
        const double k_now = idm_world_get_state(w).k_scale, min_t = 2e-3; /* a few acoustic transit times of the bed */
        st = run_stage(&s, "harden", 1000, min_t, k_now < 1.0 ? min_t : p->bed.max_time,
                       k_now < 1.0 ? INFINITY : 0.1 * p->bed.rest_kinetic, k_now < 1.0 ? INFINITY : p->bed.rest_speed,
                       &reached);
        if (st != IDM_OK)
            goto done;
        if (k_now < 1.0)
            start_decade(&s, fmin(1.0, 10.0 * k_now));
        else
            start_relax(&s);
    }
    st = run_stage(&s, "relax", 1000, 2000 * p->integration.dt, p->bed.max_time, p->bed.rest_kinetic,
                   p->bed.rest_speed, &reached);
    if (st != IDM_OK)
        goto done;
    if (!reached) {
        st = idm_fail(IDM_ERR_UNSTABLE,
                      "the bed did not come to rest within bed.max_time = %g s of relaxation "
                      "(kinetic energy per grain %.3g J, rest_kinetic %.3g J); raise bed.max_time",
                      p->bed.max_time, idm_world_kinetic_energy(w) / idm_world_get_state(w).n, p->bed.rest_kinetic);
        goto done;
    }
    const double t_sediment = s.ps.t_sediment, t_harden = s.ps.t_harden;
    const double t_relax = s.ps.sim_time - t_sediment - t_harden, quench = 5.0 * p->bed.prep_drag;
    const uint64_t steps_sediment = s.ps.steps_sediment;

    st = idm_bed_from_world(out, w);
    if (st != IDM_OK)
        goto done;
    out->params = *p; /* the true parameters, not the softened ones */
    out->box_height = idm_world_get_state(w).box_height;
    st = idm_bed_measure(out);
    if (st != IDM_OK) {
        idm_bed_free(out);
        goto done;
    }
    idm_bed_provenance *pv = &out->prov;
    snprintf(pv->program_version, sizeof pv->program_version, "%s", IDM_VERSION_STRING);
    time_t now = time(NULL);
    struct tm tmv;
    gmtime_r(&now, &tmv);
    strftime(pv->created, sizeof pv->created, "%Y-%m-%dT%H:%M:%SZ", &tmv);
    pv->seed = p->bed.seed;
    pv->sim_time = s.ps.sim_time;
    pv->steps = s.ps.steps;
    pv->wall_seconds = s.ps.wall_before + idm_clock_seconds() - t_wall0;
    snprintf(pv->protocol, sizeof pv->protocol,
             "rain of %d grains at fill fraction %.3g (diameters uniform %.3g-%.3g d_g, seed %llu); "
             "sediment %.4g s: k x %.3g, dt %.3g s, drag %.3g 1/s (%llu steps); "
             "harden %.4g s: k x10 per stage up to the true k, dt ~ k^-0.4 down to 5 x %.3g s, drag %.3g 1/s; "
             "relax %.4g s: true model, no drag, until KE/grain < %.3g J and max speed < %.3g m/s",
             grains, p->bed.fill_fraction, p->bed.diameter_min, p->bed.diameter_max,
             (unsigned long long)p->bed.seed, t_sediment, p->bed.prep_stiffness_factor, p->bed.prep_dt,
             p->bed.prep_drag, (unsigned long long)steps_sediment, t_harden, p->integration.dt, quench, t_relax,
             p->bed.rest_kinetic, p->bed.rest_speed);
done:
    idm_world_destroy(w);
    free(key);
    return st;
}
