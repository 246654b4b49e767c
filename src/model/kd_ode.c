/* The two-force law of the penetration integrated with gsl_odeiv2 to its
 * stop (src/model/kd_ode.h has the scheme and its accuracy).
 *
 * Design: the path advances with gsl_odeiv2_evolve_apply on its own
 * adaptive steps, towards a far end it never reaches, so the steps (and so
 * delta and t_s) do not depend on which times are sampled. A sample, the
 * stop and a depth crossing are each one gsl_odeiv2_step_apply from the
 * start of the step that holds them; rk8pd keeps no state between steps,
 * so these extra steps leave the evolution as it was. Rejected: the GSL
 * driver stepping to each sample time (the path, and the stop, would then
 * move with the sampling), and a Hermite interpolant between steps (less
 * accurate than a step of the method itself). */
#include "model/kd_ode.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_roots.h>
#include <math.h>
#include <string.h>

#include "core/fail.h"

typedef struct kd_path {
    idm__kd_law law;
    int dim;
    gsl_odeiv2_system sys;
    gsl_odeiv2_step *step;
    gsl_odeiv2_control *control;
    gsl_odeiv2_evolve *evolve;
    gsl_root_fsolver *root;
    double t_far;                            /* the evolution's end, never reached */
    double t0, y0[IDM__KD_STATE_SENS];       /* start of the current step          */
    double t, y[IDM__KD_STATE_SENS];         /* its end (the stop once stopped)    */
    double h, yerr[IDM__KD_STATE_SENS];
    double dv_dq[3]; /* at the stop, before the speed is held at 0 */
    bool stopped;
    long steps;
} kd_path;

static int kd_rhs(double t, const double y[], double f[], void *params)
{
    (void)t;
    const kd_path *p = params;
    const idm__kd_law *L = &p->law;
    const double z = y[0], v = y[1];
    f[0] = v;
    f[1] = L->gravity - L->c_z * z - L->c_v * v * v;
    if (p->dim == IDM__KD_STATE_SENS) {
        /* variational equations: d/dt (dz/dq, dv/dq) for q = c_z, c_v, v_i */
        const double df_dz = -L->c_z, df_dv = -2.0 * L->c_v * v;
        f[2] = y[3];
        f[3] = df_dz * y[2] + df_dv * y[3] - z;
        f[4] = y[5];
        f[5] = df_dz * y[4] + df_dv * y[5] - v * v;
        f[6] = y[7];
        f[7] = df_dz * y[6] + df_dv * y[7];
    }
    return GSL_SUCCESS;
}

static void kd_close(kd_path *p)
{
    if (p->root)
        gsl_root_fsolver_free(p->root);
    if (p->evolve)
        gsl_odeiv2_evolve_free(p->evolve);
    if (p->control)
        gsl_odeiv2_control_free(p->control);
    if (p->step)
        gsl_odeiv2_step_free(p->step);
}

static idm_status kd_open(kd_path *p, const idm__kd_law *law, bool sensitivities)
{
    memset(p, 0, sizeof *p);
    if (!(isfinite(law->gravity) && law->gravity > 0 && isfinite(law->c_z) && law->c_z > 0 &&
          isfinite(law->c_v) && law->c_v >= 0 && isfinite(law->v_i) && law->v_i >= 0))
        return idm_fail(IDM_ERR_ARGUMENT,
                        "two-force law: g = %g m/s^2, k/m = %g 1/s^2, 1/d_1 = %g 1/m, v_i = %g m/s: need g > 0, "
                        "k/m > 0, 1/d_1 >= 0, v_i >= 0, all finite",
                        law->gravity, law->c_z, law->c_v, law->v_i);
    p->law = *law;
    p->dim = sensitivities ? IDM__KD_STATE_SENS : IDM__KD_STATE;
    const double omega = sqrt(law->c_z), tau = 1.0 / omega;
    const double ell = law->gravity / law->c_z + law->v_i * tau;
    /* natural scale of each component: z, v, d/dc_z, d/dc_v, d/dv_i */
    const double scale[IDM__KD_STATE_SENS] = {ell,     ell / tau,       ell / law->c_z, ell / (tau * law->c_z),
                                              ell * ell, ell * ell / tau, tau,            1.0};
    p->sys = (gsl_odeiv2_system){kd_rhs, NULL, (size_t)p->dim, p};
    p->step = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, (size_t)p->dim);
    p->control = gsl_odeiv2_control_scaled_new(IDM__KD_TOLERANCE, IDM__KD_TOLERANCE, 1.0, 0.0, scale,
                                               (size_t)p->dim);
    p->evolve = gsl_odeiv2_evolve_alloc((size_t)p->dim);
    p->root = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!p->step || !p->control || !p->evolve || !p->root) {
        kd_close(p);
        return idm_fail(IDM_ERR_MEMORY, "two-force law: no memory for the integrator");
    }
    p->t_far = 1e9 * tau;
    p->h = 1e-3 * tau;
    p->y[1] = law->v_i;
    if (sensitivities)
        p->y[7] = 1.0; /* dv/dv_i at t = 0 */
    return IDM_OK;
}

/* The state one rk8pd step of length s after the current step's start. */
static void kd_single(kd_path *p, double s, double *out)
{
    memcpy(out, p->y0, (size_t)p->dim * sizeof *out);
    if (s > 0)
        gsl_odeiv2_step_apply(p->step, p->t0, s, out, p->yerr, NULL, NULL, &p->sys);
}

typedef struct kd_event {
    kd_path *path;
    int component; /* 1: v (the stop), 0: z (a depth)           */
    double target; /* the event is component - target = 0        */
    double sign;   /* +1 or -1: the function is positive before it */
} kd_event;

static double kd_event_value(double s, void *params)
{
    kd_event *e = params;
    double y[IDM__KD_STATE_SENS];
    kd_single(e->path, s, y);
    return e->sign * (y[e->component] - e->target);
}

/* The length s in (0, hi] of a single step from the step's start at which
 * the event function crosses zero, given that it is > 0 at 0 and <= 0 at hi. */
static double kd_locate(kd_path *p, kd_event *e, double hi)
{
    if (kd_event_value(hi, e) == 0)
        return hi;
    gsl_function F = {kd_event_value, e};
    if (gsl_root_fsolver_set(p->root, &F, 0.0, hi) != GSL_SUCCESS)
        return hi;
    double lo = 0, up = hi;
    for (int it = 0; it < 200; it++) {
        if (gsl_root_fsolver_iterate(p->root) != GSL_SUCCESS)
            break;
        lo = gsl_root_fsolver_x_lower(p->root);
        up = gsl_root_fsolver_x_upper(p->root);
        if (gsl_root_test_interval(lo, up, 4 * GSL_DBL_EPSILON * hi, 0) == GSL_SUCCESS)
            break;
    }
    /* the end at or past the event, so that a stop found here has v <= 0 */
    return kd_event_value(lo, e) <= 0 ? lo : up;
}

/* One accepted step; in a step where v changes sign, the path ends at the stop. */
static idm_status kd_next(kd_path *p)
{
    if (p->steps >= IDM__KD_MAX_STEPS)
        return idm_fail(IDM_ERR_UNSTABLE,
                        "two-force law: no stop after %ld steps (k/m = %g 1/s^2, 1/d_1 = %g 1/m, v_i = %g m/s)",
                        p->steps, p->law.c_z, p->law.c_v, p->law.v_i);
    p->t0 = p->t;
    memcpy(p->y0, p->y, (size_t)p->dim * sizeof *p->y);
    int rc = gsl_odeiv2_evolve_apply(p->evolve, p->control, p->step, &p->sys, &p->t, p->t_far, &p->h, p->y);
    if (rc != GSL_SUCCESS || !isfinite(p->y[0]) || !isfinite(p->y[1]))
        return idm_fail(IDM_ERR_UNSTABLE,
                        "two-force law: the integrator failed at t = %g s (%s; k/m = %g 1/s^2, 1/d_1 = %g 1/m, "
                        "v_i = %g m/s)",
                        p->t0, gsl_strerror(rc), p->law.c_z, p->law.c_v, p->law.v_i);
    p->steps++;
    if (p->y[1] > 0)
        return IDM_OK;
    double s = 0;
    if (p->y0[1] > 0) {
        kd_event e = {p, 1, 0.0, 1.0};
        s = kd_locate(p, &e, p->t - p->t0);
    }
    p->t = p->t0 + s;
    kd_single(p, s, p->y);
    p->y[1] = 0;
    if (p->dim == IDM__KD_STATE_SENS) {
        p->dv_dq[0] = p->y[3];
        p->dv_dq[1] = p->y[5];
        p->dv_dq[2] = p->y[7];
        p->y[3] = p->y[5] = p->y[7] = 0; /* held: the speed stays 0 whatever the parameters */
    }
    p->stopped = true;
    return IDM_OK;
}

static void kd_stop_of(const kd_path *p, idm__kd_stop *stop)
{
    stop->t_s = p->t;
    memset(stop->y, 0, sizeof stop->y);
    memcpy(stop->y, p->y, (size_t)p->dim * sizeof *p->y);
    stop->accel = p->law.gravity - p->law.c_z * p->y[0];
    memcpy(stop->dv_dq, p->dv_dq, sizeof stop->dv_dq);
    stop->steps = p->steps;
}

idm_status idm__kd_solve(const idm__kd_law *law, bool sensitivities, const double *t, int n, double *y,
                         idm__kd_stop *stop)
{
    if (n < 0 || (n > 0 && (!t || !y)))
        return idm_fail(IDM_ERR_ARGUMENT, "two-force law: %d sample times without arrays", n);
    for (int i = 0; i < n; i++)
        if (!(isfinite(t[i]) && t[i] >= 0 && (i == 0 || t[i] >= t[i - 1])))
            return idm_fail(IDM_ERR_ARGUMENT,
                            "two-force law: sample time t[%d] = %g s must be finite, >= 0 and not before t[%d]", i,
                            t[i], i > 0 ? i - 1 : 0);
    kd_path p;
    idm_status st = kd_open(&p, law, sensitivities);
    if (st != IDM_OK)
        return st;
    const int dim = p.dim;
    int i = 0;
    for (; i < n && t[i] <= 0; i++)
        memcpy(y + (size_t)i * dim, p.y, (size_t)dim * sizeof *y);
    while (!p.stopped) {
        if ((st = kd_next(&p)) != IDM_OK) {
            kd_close(&p);
            return st;
        }
        for (; i < n && t[i] <= p.t; i++) {
            if (p.stopped && t[i] == p.t)
                memcpy(y + (size_t)i * dim, p.y, (size_t)dim * sizeof *y);
            else
                kd_single(&p, t[i] - p.t0, y + (size_t)i * dim);
        }
    }
    for (; i < n; i++)
        memcpy(y + (size_t)i * dim, p.y, (size_t)dim * sizeof *y);
    if (stop)
        kd_stop_of(&p, stop);
    kd_close(&p);
    return IDM_OK;
}

idm_status idm__kd_time_to_depth(const idm__kd_law *law, double depth, double *t, double *delta)
{
    kd_path p;
    idm_status st = kd_open(&p, law, false);
    if (st != IDM_OK)
        return st;
    for (;;) {
        if ((st = kd_next(&p)) != IDM_OK)
            break;
        if (p.y[0] >= depth) {
            kd_event e = {&p, 0, depth, -1.0};
            *t = p.t0 + kd_locate(&p, &e, p.t - p.t0);
            break;
        }
        if (p.stopped) {
            st = IDM_ERR_ARGUMENT;
            break;
        }
    }
    if (delta)
        *delta = p.stopped ? p.y[0] : NAN;
    kd_close(&p);
    return st;
}
