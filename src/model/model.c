/* Eq. (4.2) of Seguin et al. (EPL 2009): the two-force law of
 * src/model/kd_ode.h with c_z = a_z g/(R d), c_v = a_v/(R d), integrated
 * with gsl_odeiv2 to the stop. See include/impactdem/model.h. */
#include "impactdem/model.h"

#include <math.h>
#include <stdlib.h>

#include "model/kd_ode.h"
#include "core/fail.h"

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

/* The law of the model for an impact at v_i. */
static idm__kd_law idm__law(const idm_model *m, double v_i)
{
    const double L = m->rho_ratio * m->d; /* rho d / rho_g */
    idm__kd_law law = {.gravity = m->gravity, .c_z = m->a_z * m->gravity / L, .c_v = m->a_v / L, .v_i = v_i};
    return law;
}

static idm_status idm__check(const idm_model *m, double v_i)
{
    idm_status st = idm_model_validate(m);
    if (st != IDM_OK)
        return st;
    if (!(isfinite(v_i) && v_i >= 0))
        return idm_fail(IDM_ERR_ARGUMENT, "model: impact speed v_i = %g m/s must be finite and >= 0", v_i);
    return IDM_OK;
}

idm_status idm_model_solve(const idm_model *m, double v_i, idm_model_result *out)
{
    return idm_model_trajectory(m, v_i, NULL, 0, NULL, NULL, out);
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

idm_status idm_model_trajectory(const idm_model *m, double v_i, const double *t, int n, double *z,
                                double *v, idm_model_result *out)
{
    if (n < 0 || (n > 0 && !t))
        return idm_fail(IDM_ERR_ARGUMENT, "model trajectory: %d sample times given without an array", n);
    idm_status st = idm__check(m, v_i);
    if (st != IDM_OK)
        return st;
    for (int i = 0; i < n; i++)
        if (!(isfinite(t[i]) && t[i] >= 0))
            return idm_fail(IDM_ERR_ARGUMENT, "model trajectory: sample time t[%d] = %g s must be finite and >= 0",
                            i, t[i]);
    /* the samples in time order, then the states back in the caller's order */
    idm__sample *samples = n > 0 ? malloc((size_t)n * sizeof *samples) : NULL;
    double *ts = n > 0 ? malloc((size_t)n * (1 + IDM__KD_STATE) * sizeof *ts) : NULL;
    if (n > 0 && (!samples || !ts)) {
        free(samples);
        free(ts);
        return idm_fail(IDM_ERR_MEMORY, "model trajectory: no memory for %d sample times", n);
    }
    for (int i = 0; i < n; i++) {
        samples[i].t = t[i];
        samples[i].index = i;
    }
    if (n > 1)
        qsort(samples, (size_t)n, sizeof *samples, idm__sample_cmp);
    for (int i = 0; i < n; i++)
        ts[i] = samples[i].t;
    double *states = n > 0 ? ts + n : NULL;
    const idm__kd_law law = idm__law(m, v_i);
    idm__kd_stop stop;
    st = idm__kd_solve(&law, false, ts, n, states, &stop);
    if (st == IDM_OK) {
        for (int i = 0; i < n; i++) {
            if (z)
                z[samples[i].index] = states[IDM__KD_STATE * i];
            if (v)
                v[samples[i].index] = fmax(states[IDM__KD_STATE * i + 1], 0.0);
        }
        if (out) {
            out->delta = stop.y[0];
            out->t_s = stop.t_s;
            out->steps = stop.steps;
        }
    }
    free(samples);
    free(ts);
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
    if (depth == 0) {
        *t = 0;
        return IDM_OK;
    }
    const idm__kd_law law = idm__law(m, v_i);
    double delta = NAN;
    st = idm__kd_time_to_depth(&law, depth, t, &delta);
    if (st == IDM_ERR_ARGUMENT)
        return idm_fail(IDM_ERR_ARGUMENT, "model: the sphere stops at %g m, above the depth %g m asked for", delta,
                        depth);
    return st;
}
