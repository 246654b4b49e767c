/* Eq. (4.2) of Seguin et al. (EPL 2009): RK4 from first contact to the stop.
 * See include/impactdem/model.h for the scheme and its accuracy. */
#include "impactdem/model.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>

/* Step = IDM__STEP_FRACTION / (fastest local rate of the equation). */
#define IDM__STEP_FRACTION 2e-3
#define IDM__MAX_STEPS 100000000L

typedef struct idm__state {
    double t, z, v;
} idm__state;

idm_model idm_model_paper(double d, double rho_ratio, double gravity)
{
    idm_model m = {.d = d, .rho_ratio = rho_ratio, .gravity = gravity, .a_z = IDM_MODEL_A_Z_PAPER,
                   .a_v = IDM_MODEL_A_V_PAPER};
    return m;
}

double idm_model_tau_z(const idm_model *m)
{
    return sqrt(m->rho_ratio * m->d / m->gravity);
}

double idm_model_velocity_scale(const idm_model *m)
{
    return sqrt(m->rho_ratio * m->gravity * m->d);
}

double idm_model_tau_v(const idm_model *m, double v_i)
{
    return v_i > 0 ? m->rho_ratio * m->d / v_i : INFINITY;
}

idm_status idm_model_validate(const idm_model *m)
{
    if (!(isfinite(m->d) && m->d > 0))
        return idm_fail(IDM_ERR_ARGUMENT, "model: projectile diameter d = %g m must be finite and > 0", m->d);
    if (!(isfinite(m->rho_ratio) && m->rho_ratio > 0))
        return idm_fail(IDM_ERR_ARGUMENT, "model: density ratio rho/rho_g = %g must be finite and > 0",
                        m->rho_ratio);
    if (!(isfinite(m->gravity) && m->gravity > 0))
        return idm_fail(IDM_ERR_ARGUMENT, "model: gravity g = %g m/s^2 must be finite and > 0", m->gravity);
    if (!(isfinite(m->a_z) && m->a_z > 0))
        return idm_fail(IDM_ERR_ARGUMENT,
                        "model: a_z = %g must be finite and > 0 (without the depth force the sphere never stops)",
                        m->a_z);
    if (!(isfinite(m->a_v) && m->a_v >= 0))
        return idm_fail(IDM_ERR_ARGUMENT, "model: a_v = %g must be finite and >= 0", m->a_v);
    return IDM_OK;
}

static double idm__accel(const idm_model *m, double z, double v)
{
    const double L = m->rho_ratio * m->d; /* rho d / rho_g */
    return m->gravity - m->a_z * m->gravity * z / L - m->a_v * v * v / L;
}

static idm__state idm__rk4(const idm_model *m, idm__state s, double h)
{
    double k1z = s.v, k1v = idm__accel(m, s.z, s.v);
    double k2z = s.v + 0.5 * h * k1v, k2v = idm__accel(m, s.z + 0.5 * h * k1z, k2z);
    double k3z = s.v + 0.5 * h * k2v, k3v = idm__accel(m, s.z + 0.5 * h * k2z, k3z);
    double k4z = s.v + h * k3v, k4v = idm__accel(m, s.z + h * k3z, k4z);
    idm__state r = {s.t + h, s.z + h / 6.0 * (k1z + 2 * k2z + 2 * k3z + k4z),
                    s.v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)};
    return r;
}

static double idm__step(const idm_model *m, double v)
{
    const double L = m->rho_ratio * m->d;
    double rate = sqrt(m->a_z * m->gravity / L);
    double rv = 2.0 * m->a_v * fabs(v) / L;
    if (rv > rate)
        rate = rv;
    return IDM__STEP_FRACTION / rate;
}

/* The length s in (0, h] of one RK4 step from s0 (v > 0) that ends at v = 0,
 * given that the full step h ends at v <= 0: safeguarded Newton. */
static idm__state idm__refine_stop(const idm_model *m, idm__state s0, double h, double v1)
{
    double lo = 0, hi = h;
    double s = h * s0.v / (s0.v - v1);
    idm__state e = idm__rk4(m, s0, s);
    for (int it = 0; it < 60; it++) {
        if (e.v > 0)
            lo = s;
        else
            hi = s;
        double slope = idm__accel(m, e.z, e.v);
        double next = slope < 0 ? s - e.v / slope : 0.5 * (lo + hi);
        if (!(next > lo && next < hi))
            next = 0.5 * (lo + hi);
        double change = fabs(next - s);
        s = next;
        e = idm__rk4(m, s0, s);
        if (change <= 1e-15 * h || hi - lo <= 1e-15 * h)
            break;
    }
    e.v = 0;
    return e;
}

typedef struct idm__sample {
    double t;
    int index;
} idm__sample;

static int idm__sample_cmp(const void *a, const void *b)
{
    double ta = ((const idm__sample *)a)->t, tb = ((const idm__sample *)b)->t;
    return (ta > tb) - (ta < tb);
}

/* March to the stop; samples (sorted by t) are filled on the way. */
static idm_status idm__integrate(const idm_model *m, double v_i, const idm__sample *samples, int n, double *z,
                                 double *v, idm_model_result *out)
{
    idm_status st = idm_model_validate(m);
    if (st != IDM_OK)
        return st;
    if (!(isfinite(v_i) && v_i >= 0))
        return idm_fail(IDM_ERR_ARGUMENT, "model: impact speed v_i = %g m/s must be finite and >= 0", v_i);
    idm__state s = {0, 0, v_i};
    int next = 0;
    long steps = 0;
    for (;;) {
        if (steps >= IDM__MAX_STEPS)
            return idm_fail(IDM_ERR_UNSTABLE, "model: no stop after %ld RK4 steps (d = %g m, R = %g, v_i = %g m/s)",
                            steps, m->d, m->rho_ratio, v_i);
        double h = idm__step(m, s.v);
        idm__state e = idm__rk4(m, s, h);
        steps++;
        bool stopped = e.v <= 0;
        if (stopped)
            e = idm__refine_stop(m, s, h, e.v);
        while (next < n && samples[next].t <= e.t) {
            double dt = samples[next].t - s.t;
            idm__state p = dt > 0 ? idm__rk4(m, s, dt) : s;
            if (z)
                z[samples[next].index] = p.z;
            if (v)
                v[samples[next].index] = p.v > 0 ? p.v : 0;
            next++;
        }
        s = e;
        if (stopped)
            break;
    }
    for (; next < n; next++) {
        if (z)
            z[samples[next].index] = s.z;
        if (v)
            v[samples[next].index] = 0;
    }
    if (out) {
        out->delta = s.z;
        out->t_s = s.t;
        out->steps = steps;
    }
    return IDM_OK;
}

idm_status idm_model_solve(const idm_model *m, double v_i, idm_model_result *out)
{
    return idm__integrate(m, v_i, NULL, 0, NULL, NULL, out);
}

idm_status idm_model_trajectory(const idm_model *m, double v_i, const double *t, int n, double *z,
                                double *v, idm_model_result *out)
{
    if (n < 0 || (n > 0 && !t))
        return idm_fail(IDM_ERR_ARGUMENT, "model trajectory: %d sample times given without an array", n);
    idm__sample *samples = n > 0 ? malloc((size_t)n * sizeof *samples) : NULL;
    if (n > 0 && !samples)
        return idm_fail(IDM_ERR_MEMORY, "model trajectory: no memory for %d sample times", n);
    for (int i = 0; i < n; i++) {
        if (!(isfinite(t[i]) && t[i] >= 0)) {
            free(samples);
            return idm_fail(IDM_ERR_ARGUMENT, "model trajectory: sample time t[%d] = %g s must be finite and >= 0",
                            i, t[i]);
        }
        samples[i].t = t[i];
        samples[i].index = i;
    }
    if (n > 1)
        qsort(samples, (size_t)n, sizeof *samples, idm__sample_cmp);
    idm_status st = idm__integrate(m, v_i, samples, n, z, v, out);
    free(samples);
    return st;
}

idm_status idm_model_time_to_depth(const idm_model *m, double v_i, double depth, double *t)
{
    idm_status st = idm_model_validate(m);
    if (st != IDM_OK)
        return st;
    if (!(isfinite(v_i) && v_i >= 0) || !(isfinite(depth) && depth >= 0))
        return idm_fail(IDM_ERR_ARGUMENT, "model: impact speed %g m/s and depth %g m must be finite and >= 0", v_i,
                        depth);
    idm__state s = {0, 0, v_i};
    if (depth == 0) {
        *t = 0;
        return IDM_OK;
    }
    for (long steps = 0; steps < IDM__MAX_STEPS; steps++) {
        const double h = idm__step(m, s.v);
        idm__state e = idm__rk4(m, s, h);
        const bool stopped = e.v <= 0;
        if (stopped)
            e = idm__refine_stop(m, s, h, e.v);
        if (e.z >= depth) {
            double lo = 0, hi = e.t - s.t;
            for (int it = 0; it < 200 && hi - lo > 1e-15 * (e.t - s.t); it++) {
                const double mid = 0.5 * (lo + hi);
                if (idm__rk4(m, s, mid).z >= depth)
                    hi = mid;
                else
                    lo = mid;
            }
            *t = s.t + hi;
            return IDM_OK;
        }
        if (stopped)
            return idm_fail(IDM_ERR_ARGUMENT, "model: the sphere stops at %g m, above the depth %g m asked for", e.z,
                            depth);
        s = e;
    }
    return idm_fail(IDM_ERR_UNSTABLE, "model: depth %g m not reached after %ld RK4 steps", depth, IDM__MAX_STEPS);
}
