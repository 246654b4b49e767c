/* The force law of a measured trajectory (include/impactdem/trajectory_fit.h).
 *
 * Design: the residuals are those of z itself, model - data, with the model
 * the law integrated to each row's time (src/model/kd_ode.h) together
 * with its variational equations, so the Jacobian is exact rather than a
 * finite difference of an adaptive integration (whose step choices would
 * put noise of ~1e-12 / h into it). The fit runs in ln k, ln d_1 (both stay
 * positive, and their standard errors are relative ones), v_i / V and
 * (t_0 - t_0,start) / T with V, T the start's speed and duration, so the
 * parameters are of order one. The convergence test is our own: GSL's
 * gradient test compares with max(cost, 1), an absolute test for residuals
 * of millimetres. */
#include "impactdem/trajectory_fit.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model/kd_ode.h"
#include "core/fail.h"
#include "impactdem/fit.h"

#define IDM__TF_MAX_ITER 200
#define IDM__TF_XTOL 1e-10
#define IDM__TF_STEP_SE 1e-4  /* converged: the step left, in standard errors         */
#define IDM__TF_STALL_SE 0.1  /* ... when the solver can make no further progress    */
#define IDM__TF_RCOND 1e-12
#define IDM__TF_START_GRID 40   /* values of d_1 tried for the start            */
#define IDM__TF_NEAR_SURFACE 0.3 /* rows within this fraction of delta: v_i, t_0 */

void idm_trajectory_fit_options_default(idm_trajectory_fit_options *o)
{
    o->d = NAN;
    o->mass = NAN;
    o->rho_ratio = NAN;
    o->gravity = 9.8;
    o->t0 = NAN;
    o->v_i = NAN;
    o->bootstrap = 300;
    o->block = 0;
    o->seed = 1;
}

/* ---------------------------------------------------------------- the model */

typedef struct fit_ctx {
    const double *t;  /* the window's times (file clock), n rows */
    const double *z;  /* what is fitted: the data, or a bootstrap replicate */
    int n, p;
    double g;
    bool free_v, free_t;
    double v_fixed, t_fixed;   /* when given                        */
    double v_scale, t_scale;   /* V, T of the parametrisation       */
    double t_ref;              /* t_0 at x = 0                      */
    double *tau, *states;      /* scratch: n, 8 n                   */
    double *jac;               /* the Jacobian at x_cache, n x p    */
    double x_cache[4];
    bool have_cache;
    idm_status failure;        /* a failure inside a callback       */
} fit_ctx;

typedef struct law_params {
    double kappa, d_1, v_i, t_0; /* k/m (1/s^2), m, m/s, s */
} law_params;

static law_params unpack(const fit_ctx *c, const double *x)
{
    law_params q = {exp(x[0]), exp(x[1]), c->v_fixed, c->t_fixed};
    int k = 2;
    if (c->free_v)
        q.v_i = c->v_scale * x[k++];
    if (c->free_t)
        q.t_0 = c->t_ref + c->t_scale * x[k++];
    return q;
}

/* z of the law at the window's rows into f (model - data); with jac (n x p,
 * row-major) also the derivatives in the fit's parameters. */
static idm_status evaluate(fit_ctx *c, const double *x, double *f, double *jac)
{
    const law_params q = unpack(c, x);
    const int n = c->n, p = c->p;
    if (!(isfinite(q.kappa) && q.kappa > 0 && isfinite(q.d_1) && q.d_1 > 0 && isfinite(q.v_i) && q.v_i >= 0 &&
          isfinite(q.t_0)))
        return IDM_ERR_ARGUMENT;
    int j0 = 0; /* rows before the contact: free fall */
    for (; j0 < n && c->t[j0] < q.t_0; j0++) {
        const double tau = c->t[j0] - q.t_0;
        f[j0] = q.v_i * tau + 0.5 * c->g * tau * tau - c->z[j0];
        if (jac) {
            double *row = jac + (size_t)j0 * p;
            row[0] = row[1] = 0;
            int k = 2;
            if (c->free_v)
                row[k++] = c->v_scale * tau;
            if (c->free_t)
                row[k++] = -c->t_scale * (q.v_i + c->g * tau);
        }
    }
    const int m = n - j0;
    for (int j = 0; j < m; j++)
        c->tau[j] = c->t[j0 + j] - q.t_0;
    const idm__kd_law law = {.gravity = c->g, .c_z = q.kappa, .c_v = 1.0 / q.d_1, .v_i = q.v_i};
    const int dim = jac ? IDM__KD_STATE_SENS : IDM__KD_STATE;
    idm_status st = idm__kd_solve(&law, jac != NULL, c->tau, m, c->states, NULL);
    if (st != IDM_OK)
        return st;
    for (int j = 0; j < m; j++) {
        const double *y = c->states + (size_t)j * dim;
        f[j0 + j] = y[0] - c->z[j0 + j];
        if (jac) {
            double *row = jac + (size_t)(j0 + j) * p;
            row[0] = q.kappa * y[2];         /* d/d ln k = k d/dk          */
            row[1] = -y[4] / q.d_1;          /* d/d ln d_1 = -(1/d_1) d/dc_v */
            int k = 2;
            if (c->free_v)
                row[k++] = c->v_scale * y[6];
            if (c->free_t)
                row[k++] = -c->t_scale * y[1]; /* z(t - t_0): d/dt_0 = -v   */
        }
    }
    return IDM_OK;
}

static int gsl_f(const gsl_vector *x, void *params, gsl_vector *f)
{
    fit_ctx *c = params;
    idm_status st = evaluate(c, x->data, f->data, c->jac);
    if (st == IDM_ERR_ARGUMENT || st == IDM_ERR_UNSTABLE) {
        /* a trial step outside the law's domain (v_i < 0), or where it cannot
         * be integrated: a cost the solver rejects */
        for (int j = 0; j < c->n; j++)
            gsl_vector_set(f, (size_t)j, 1e3);
        c->have_cache = false;
        return GSL_SUCCESS;
    }
    if (st != IDM_OK) {
        c->failure = st;
        c->have_cache = false;
        return GSL_EBADFUNC;
    }
    memcpy(c->x_cache, x->data, (size_t)c->p * sizeof *x->data);
    c->have_cache = true;
    return GSL_SUCCESS;
}

static int gsl_df(const gsl_vector *x, void *params, gsl_matrix *J)
{
    fit_ctx *c = params;
    if (!(c->have_cache && memcmp(c->x_cache, x->data, (size_t)c->p * sizeof *x->data) == 0)) {
        double *f = malloc((size_t)c->n * sizeof *f);
        if (!f) {
            c->failure = idm_fail(IDM_ERR_MEMORY, "trajectory fit: no memory for %d residuals", c->n);
            return GSL_ENOMEM;
        }
        idm_status st = evaluate(c, x->data, f, c->jac);
        free(f);
        if (st != IDM_OK) {
            c->failure = st == IDM_ERR_ARGUMENT ? idm_fail(st, "trajectory fit: a Jacobian asked outside the law's "
                                                               "domain") : st;
            return GSL_EBADFUNC;
        }
        memcpy(c->x_cache, x->data, (size_t)c->p * sizeof *x->data);
        c->have_cache = true;
    }
    memcpy(J->data, c->jac, (size_t)c->n * c->p * sizeof *c->jac); /* J: n x p, tda = p */
    return GSL_SUCCESS;
}

/* The Gauss-Newton step left at the solver's point, in standard errors
 * squared: g^T (J^T J)^-1 g / sigma^2, g = J^T f, sigma^2 = |f|^2/(n - p). */
static double remaining_step(const fit_ctx *c, gsl_multifit_nlinear_workspace *w, gsl_matrix *cov)
{
    gsl_multifit_nlinear_covar(w->J, 0.0, cov);
    double q = 0;
    for (int a = 0; a < c->p; a++)
        for (int b = 0; b < c->p; b++)
            q += gsl_vector_get(w->g, (size_t)a) * gsl_matrix_get(cov, (size_t)a, (size_t)b) *
                 gsl_vector_get(w->g, (size_t)b);
    const double fnorm = gsl_blas_dnrm2(w->f), sigma2 = fnorm * fnorm / (c->n - c->p);
    return sigma2 > 0 ? q / sigma2 : q > 0 ? INFINITY : 0;
}

/* Levenberg-Marquardt from x (in: start, out: optimum). Converged when the
 * step is below IDM__TF_XTOL relative, or the Gauss-Newton step left is
 * below IDM__TF_STEP_SE standard errors; when no step lowers the cost any
 * more (the model's precision), if that is below IDM__TF_STALL_SE. */
static idm_status solve(fit_ctx *c, gsl_multifit_nlinear_workspace *w, gsl_matrix *cov, double *x, int *iterations)
{
    gsl_multifit_nlinear_fdf fdf = {gsl_f, gsl_df, NULL, (size_t)c->n, (size_t)c->p, c, 0, 0, 0};
    gsl_vector_view xv = gsl_vector_view_array(x, (size_t)c->p);
    c->failure = IDM_OK;
    c->have_cache = false;
    if (gsl_multifit_nlinear_init(&xv.vector, &fdf, w) != GSL_SUCCESS)
        return c->failure != IDM_OK ? c->failure
                                    : idm_fail(IDM_ERR_ARGUMENT, "trajectory fit: the law fails at the start values");
    bool converged = false;
    int it = 0;
    double left = INFINITY;
    for (; it < IDM__TF_MAX_ITER && !converged; it++) {
        const int rc = gsl_multifit_nlinear_iterate(w);
        if (rc == GSL_ENOPROG) {
            left = remaining_step(c, w, cov);
            converged = left <= IDM__TF_STALL_SE * IDM__TF_STALL_SE;
            break;
        }
        if (rc != GSL_SUCCESS)
            return c->failure != IDM_OK ? c->failure
                                        : idm_fail(IDM_ERR_ARGUMENT, "trajectory fit: the solver failed (%s)",
                                                   gsl_strerror(rc));
        int info = 0;
        left = remaining_step(c, w, cov);
        converged = gsl_multifit_nlinear_test(IDM__TF_XTOL, 0.0, 0.0, &info, w) == GSL_SUCCESS ||
                    left <= IDM__TF_STEP_SE * IDM__TF_STEP_SE;
    }
    memcpy(x, w->x->data, (size_t)c->p * sizeof *x);
    if (iterations)
        *iterations = it;
    if (!converged)
        return idm_fail(IDM_ERR_ARGUMENT,
                        "trajectory fit: no convergence after %d iterations (a Gauss-Newton step of %.3g standard "
                        "errors left)", it, sqrt(left));
    return IDM_OK;
}

/* --------------------------------------------------------- start values */

/* The k/m whose law stops exactly at depth delta, for d_1 and v_i: from
 * v^2(z) = (v_i^2 - A) e^{-2z/d_1} + A - (k/m) d_1 z, A = g d_1 + (k/m) d_1^2 / 2
 * (d(v^2)/dz is linear in v^2), set to 0 at z = delta. */
static double kappa_for_stop(double g, double d_1, double v_i, double delta)
{
    const double x = delta / d_1, e = expm1(-2 * x);
    return (v_i * v_i * (1 + e) - g * d_1 * e) / (0.5 * d_1 * d_1 * (2 * x + e));
}

/* v_i and t_0 at the surface from a parabola through the rows near it
 * (|z| <= IDM__TF_NEAR_SURFACE delta, at most 64 of them, evenly thinned;
 * the first 6 rows when fewer than 4 are). */
static void start_contact(const idm_trajectory *tr, int first, int last, double delta, bool free_v, bool free_t,
                          double *v_i, double *t_0)
{
    enum { ROWS = 64 };
    double X[3 * ROWS], y[ROWS];
    int rows[ROWS], m = 0, count = 0;
    const double near = IDM__TF_NEAR_SURFACE * delta;
    for (int j = first; j <= last; j++)
        count += fabs(tr->z[j]) <= near;
    const int stride = count > ROWS ? (count + ROWS - 1) / ROWS : 1;
    for (int j = first, seen = 0; j <= last && m < ROWS; j++)
        if (fabs(tr->z[j]) <= near && seen++ % stride == 0)
            rows[m++] = j;
    if (m < 4)
        for (m = 0; first + m <= last && m < 6; m++)
            rows[m] = first + m;
    double tc = 0;
    for (int i = 0; i < m; i++)
        tc += tr->t[rows[i]] / m;
    for (int i = 0; i < m; i++) {
        const double u = tr->t[rows[i]] - tc;
        X[3 * i] = 1;
        X[3 * i + 1] = u;
        X[3 * i + 2] = u * u;
        y[i] = tr->z[rows[i]];
    }
    double b0 = tr->z[rows[0]], b1 = 0, b2 = 0;
    idm_fit f;
    if (m >= 4 && idm_fit_ols(X, y, m, 3, &f) == IDM_OK) {
        b0 = f.coef[0];
        b1 = f.coef[1];
        b2 = f.coef[2];
    } else if (m >= 2) {
        b1 = (tr->z[rows[m - 1]] - tr->z[rows[0]]) / (tr->t[rows[m - 1]] - tr->t[rows[0]]);
        b0 = tr->z[rows[0]] + b1 * (tc - tr->t[rows[0]]);
    }
    if (free_t) {
        /* the root where the parabola rises through z = 0, nearest its centre */
        double u = b1 > 0 ? -b0 / b1 : tr->t[rows[0]] - tc;
        const double disc = b1 * b1 - 4 * b2 * b0;
        if (b2 != 0 && disc >= 0) {
            const double s = sqrt(disc), r[2] = {(-b1 + s) / (2 * b2), (-b1 - s) / (2 * b2)};
            int best = -1;
            for (int k = 0; k < 2; k++)
                if (b1 + 2 * b2 * r[k] > 0 && (best < 0 || fabs(r[k]) < fabs(r[best])))
                    best = k;
            if (best >= 0)
                u = r[best];
        }
        *t_0 = tc + u;
    }
    if (free_v)
        *v_i = b1 + 2 * b2 * (*t_0 - tc);
}

/* The sum of squares at x, the law without its sensitivities (INFINITY
 * outside its domain). */
static double cost_at(fit_ctx *c, const double *x, double *f)
{
    if (evaluate(c, x, f, NULL) != IDM_OK)
        return INFINITY;
    double s = 0;
    for (int j = 0; j < c->n; j++)
        s += f[j] * f[j];
    return s;
}

/* ------------------------------------------------------------- the fit */

/* "FILE:LINE: " of row j (or "FILE: " for j < 0). */
static const char *where(const idm_trajectory *tr, int j, char *buf, size_t size)
{
    if (j >= 0 && tr->line)
        snprintf(buf, size, "%s:%d", tr->source[0] ? tr->source : "trajectory", tr->line[j]);
    else
        snprintf(buf, size, "%s", tr->source[0] ? tr->source : "trajectory");
    return buf;
}

static idm_status check_options(const idm_trajectory_fit_options *o)
{
    if (!(isfinite(o->d) && o->d > 0))
        return idm_fail(IDM_ERR_ARGUMENT, "trajectory fit: the projectile diameter d = %g m must be finite and > 0",
                        o->d);
    if (!(isfinite(o->mass) && o->mass > 0))
        return idm_fail(IDM_ERR_ARGUMENT, "trajectory fit: the projectile mass m = %g kg must be finite and > 0",
                        o->mass);
    if (!(isfinite(o->gravity) && o->gravity > 0))
        return idm_fail(IDM_ERR_ARGUMENT, "trajectory fit: gravity g = %g m/s^2 must be finite and > 0", o->gravity);
    if (!isnan(o->rho_ratio) && !(isfinite(o->rho_ratio) && o->rho_ratio > 0))
        return idm_fail(IDM_ERR_ARGUMENT, "trajectory fit: rho/rho_g = %g must be finite and > 0", o->rho_ratio);
    if (!isnan(o->v_i) && !(isfinite(o->v_i) && o->v_i >= 0))
        return idm_fail(IDM_ERR_ARGUMENT, "trajectory fit: the impact speed v_i = %g m/s must be finite and >= 0",
                        o->v_i);
    if (!isnan(o->t0) && !isfinite(o->t0))
        return idm_fail(IDM_ERR_ARGUMENT, "trajectory fit: the contact time t_0 = %g s must be finite", o->t0);
    if (o->bootstrap < 0 || o->bootstrap > 100000 || o->block < 0)
        return idm_fail(IDM_ERR_ARGUMENT, "trajectory fit: %d bootstrap replicates (0-100000) in blocks of %d rows",
                        o->bootstrap, o->block);
    return IDM_OK;
}

/* The bootstrap's block length: the first lag at which the autocorrelation
 * of the (centred) residuals e falls below 1/e, at least n^(1/3), at most n/4. */
static int block_length(const double *e, int n)
{
    const int lo = (int)ceil(cbrt((double)n)), hi = n / 4 > 1 ? n / 4 : 1;
    double c0 = 0;
    for (int j = 0; j < n; j++)
        c0 += e[j] * e[j];
    int lag = hi;
    for (int k = 1; k <= hi && c0 > 0; k++) {
        double ck = 0;
        for (int j = 0; j + k < n; j++)
            ck += e[j] * e[j + k];
        if (ck / c0 < exp(-1.0)) {
            lag = k;
            break;
        }
    }
    const int b = lag > lo ? lag : lo;
    return b < hi ? b : hi;
}

/* Half the width of the central 68.27 % of the m values (sorted in place). */
static double central_half_width(double *v, int m)
{
    if (m < 10)
        return NAN;
    gsl_sort(v, 1, (size_t)m);
    return 0.5 * (gsl_stats_quantile_from_sorted_data(v, 1, (size_t)m, 0.841345) -
                  gsl_stats_quantile_from_sorted_data(v, 1, (size_t)m, 0.158655));
}

/* What a replicate (or the fit) gives: k, d_1, v_i, t_0, a_z, a_v, delta, t_s. */
enum { Q_K, Q_D1, Q_VI, Q_T0, Q_AZ, Q_AV, Q_DELTA, Q_TS, N_Q };

static idm_status quantities(const fit_ctx *c, const double *x, const idm_trajectory_fit_options *o, double *q,
                             idm__kd_stop *stop)
{
    const law_params lp = unpack(c, x);
    const idm__kd_law law = {.gravity = c->g, .c_z = lp.kappa, .c_v = 1.0 / lp.d_1, .v_i = lp.v_i};
    idm_status st = idm__kd_solve(&law, true, NULL, 0, NULL, stop);
    if (st != IDM_OK)
        return st;
    const double R = o->rho_ratio;
    q[Q_K] = o->mass * lp.kappa;
    q[Q_D1] = lp.d_1;
    q[Q_VI] = lp.v_i;
    q[Q_T0] = lp.t_0;
    q[Q_AZ] = isnan(R) ? NAN : lp.kappa * R * o->d / c->g;
    q[Q_AV] = isnan(R) ? NAN : R * o->d / lp.d_1;
    q[Q_DELTA] = stop->y[0];
    q[Q_TS] = stop->t_s;
    return IDM_OK;
}

typedef struct fit_memory {
    double *tau, *states, *jac, *f, *zstar, *rep;
} fit_memory;

static void fit_memory_free(fit_memory *m)
{
    free(m->tau);
    free(m->states);
    free(m->jac);
    free(m->f);
    free(m->zstar);
    free(m->rep);
}

idm_status idm_trajectory_fit(const idm_trajectory *tr, const idm_trajectory_fit_options *o,
                              idm_trajectory_fit_result *out)
{
    idm_status st = check_options(o);
    if (st != IDM_OK)
        return st;
    char at[300], at2[300];
    if (!tr || tr->n < 1 || !tr->t || !tr->z)
        return idm_fail(IDM_ERR_ARGUMENT, "trajectory fit: no rows");
    const double g = o->gravity, d = o->d;
    /* the window: the first row to the first at the maximum depth */
    int last = 0;
    for (int j = 1; j < tr->n; j++)
        if (tr->z[j] > tr->z[last])
            last = j;
    const double delta_data = tr->z[last];
    if (!(delta_data > 0))
        return idm_fail(IDM_ERR_ARGUMENT,
                        "%s: the sphere never goes below the surface (largest z = %g m, line %d): z must be the "
                        "depth below the initial surface, positive downward",
                        where(tr, -1, at, sizeof at), delta_data, tr->line ? tr->line[last] : last + 1);
    const int n = last + 1;
    if (n < IDM_TRAJECTORY_MIN_POINTS)
        return idm_fail(IDM_ERR_ARGUMENT,
                        "%s: only %d rows from the first (line %d) to the maximum depth (line %d); the fit needs at "
                        "least %d",
                        where(tr, -1, at, sizeof at), n, tr->line ? tr->line[0] : 1,
                        tr->line ? tr->line[last] : n, IDM_TRAJECTORY_MIN_POINTS);
    if (delta_data > 100 * d)
        return idm_fail(IDM_ERR_ARGUMENT,
                        "%s: z = %g m is %.0f diameters deep (d = %g m): are the depths (and d) in metres?",
                        where(tr, last, at, sizeof at), delta_data, delta_data / d, d);
    const double t_scale_max = 100 * sqrt(d / g);
    if (tr->t[last] - tr->t[0] > t_scale_max)
        return idm_fail(IDM_ERR_ARGUMENT,
                        "%s: the maximum depth comes %g s after the first row (%s), more than 100 (d/g)^(1/2) = "
                        "%g s: are the times in seconds?",
                        where(tr, last, at, sizeof at), tr->t[last] - tr->t[0], where(tr, 0, at2, sizeof at2),
                        t_scale_max);
    if (!isnan(o->t0) && !(o->t0 < tr->t[last]))
        return idm_fail(IDM_ERR_ARGUMENT, "%s: the contact time t_0 = %g s given is not before the maximum depth",
                        where(tr, last, at, sizeof at), o->t0);

    fit_ctx c;
    memset(&c, 0, sizeof c);
    c.t = tr->t;
    c.z = tr->z;
    c.n = n;
    c.g = g;
    c.free_v = isnan(o->v_i);
    c.free_t = isnan(o->t0);
    c.p = 2 + c.free_v + c.free_t;
    c.v_fixed = o->v_i;
    c.t_fixed = o->t0;
    double v0 = o->v_i, t00 = o->t0;
    start_contact(tr, 0, last, delta_data, c.free_v, c.free_t, &v0, &t00);
    if (!(isfinite(t00) && t00 < tr->t[last]))
        t00 = tr->t[0];
    if (c.free_v && !(isfinite(v0) && v0 > 0))
        v0 = 2 * delta_data / (tr->t[last] - t00); /* a uniform deceleration to the stop */
    c.t_ref = t00;
    c.v_scale = v0 > 0 ? v0 : 1.0;
    c.t_scale = tr->t[last] - t00;
    if (c.free_t)
        c.t_fixed = NAN;

    fit_memory mem = {0};
    const int B = o->bootstrap;
    mem.tau = malloc((size_t)n * sizeof *mem.tau);
    mem.states = malloc((size_t)n * IDM__KD_STATE_SENS * sizeof *mem.states);
    mem.jac = malloc((size_t)n * c.p * sizeof *mem.jac);
    mem.f = malloc((size_t)n * sizeof *mem.f);
    mem.zstar = malloc((size_t)n * 2 * sizeof *mem.zstar);
    mem.rep = malloc((size_t)(B > 0 ? B : 1) * N_Q * sizeof *mem.rep);
    if (!mem.tau || !mem.states || !mem.jac || !mem.f || !mem.zstar || !mem.rep) {
        fit_memory_free(&mem);
        return idm_fail(IDM_ERR_MEMORY, "trajectory fit: no memory for %d rows", n);
    }
    c.tau = mem.tau;
    c.states = mem.states;
    c.jac = mem.jac;

    /* start: on a grid of d_1, the k/m whose law stops at the data's depth */
    double x[4] = {0}, best[4] = {0}, best_cost = INFINITY;
    for (int i = 0; i < IDM__TF_START_GRID; i++) {
        const double d_1 = delta_data / (0.02 * pow(1000.0, (double)i / (IDM__TF_START_GRID - 1)));
        const double kappa = kappa_for_stop(g, d_1, c.free_v ? v0 : o->v_i, delta_data);
        if (!(isfinite(kappa) && kappa > 0))
            continue;
        x[0] = log(kappa);
        x[1] = log(d_1);
        int k = 2;
        if (c.free_v)
            x[k++] = v0 / c.v_scale;
        if (c.free_t)
            x[k++] = 0;
        const double cost = cost_at(&c, x, mem.f);
        if (cost < best_cost) {
            best_cost = cost;
            memcpy(best, x, sizeof best);
        }
    }
    if (!isfinite(best_cost)) {
        fit_memory_free(&mem);
        return idm_fail(IDM_ERR_ARGUMENT, "%s: no start for the fit: the law cannot be solved near the data",
                        where(tr, -1, at, sizeof at));
    }

    gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
    params.trs = gsl_multifit_nlinear_trs_lm;
    params.scale = gsl_multifit_nlinear_scale_more;
    gsl_multifit_nlinear_workspace *w =
        gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, (size_t)n, (size_t)c.p);
    gsl_matrix *cov = gsl_matrix_alloc((size_t)c.p, (size_t)c.p);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    if (!w || !cov || !rng) {
        st = idm_fail(IDM_ERR_MEMORY, "trajectory fit: no memory for the solver");
        goto done;
    }
    memcpy(x, best, sizeof x);
    int iterations = 0;
    if ((st = solve(&c, w, cov, x, &iterations)) != IDM_OK) {
        char why[512];
        snprintf(why, sizeof why, "%s", idm_last_error());
        st = idm_fail(st, "%s: %s (from k = %g N/m, d_1 = %g m: the law may not describe these data, or the units "
                          "are not SI)", where(tr, -1, at, sizeof at), why, o->mass * exp(best[0]), exp(best[1]));
        goto done;
    }
    double rcond = 0;
    gsl_multifit_nlinear_rcond(&rcond, w);
    if ((st = evaluate(&c, x, mem.f, mem.jac)) != IDM_OK)
        goto done;
    if (!(rcond >= IDM__TF_RCOND)) {
        st = idm_fail(IDM_ERR_ARGUMENT,
                      "%s: the rows up to the maximum depth do not determine k and d_1 apart (reciprocal condition "
                      "number %.2g): more rows, or --vi / --t0 given, are needed",
                      where(tr, -1, at, sizeof at), rcond);
        goto done;
    }
    double rss = 0;
    for (int j = 0; j < n; j++)
        rss += mem.f[j] * mem.f[j];
    gsl_matrix_view J = gsl_matrix_view_array(mem.jac, (size_t)n, (size_t)c.p);
    gsl_multifit_nlinear_covar(&J.matrix, 0.0, cov);
    const double sigma2 = rss / (n - c.p);
    gsl_matrix_scale(cov, sigma2);

    double q[N_Q];
    idm__kd_stop stop;
    if ((st = quantities(&c, x, o, q, &stop)) != IDM_OK)
        goto done;
    /* d(delta)/dx and d(t_s)/dx from the sensitivities at the stop */
    const law_params lp = unpack(&c, x);
    double gd[4] = {lp.kappa * stop.y[2], -stop.y[4] / lp.d_1, 0, 0};
    double gt[4] = {-lp.kappa * stop.dv_dq[0] / stop.accel, stop.dv_dq[1] / (lp.d_1 * stop.accel), 0, 0};
    if (c.free_v) {
        gd[2] = c.v_scale * stop.y[6];
        gt[2] = -c.v_scale * stop.dv_dq[2] / stop.accel;
    }
    double var_d = 0, var_t = 0;
    for (int a = 0; a < c.p; a++)
        for (int b = 0; b < c.p; b++) {
            var_d += gd[a] * gsl_matrix_get(cov, (size_t)a, (size_t)b) * gd[b];
            var_t += gt[a] * gsl_matrix_get(cov, (size_t)a, (size_t)b) * gt[b];
        }
    double se_x[4] = {0};
    for (int a = 0; a < c.p; a++)
        se_x[a] = sqrt(gsl_matrix_get(cov, (size_t)a, (size_t)a));

    idm_trajectory_fit_result r;
    memset(&r, 0, sizeof r);
    r.k = (idm_trajectory_estimate){q[Q_K], q[Q_K] * se_x[0], NAN};
    r.d_1 = (idm_trajectory_estimate){q[Q_D1], q[Q_D1] * se_x[1], NAN};
    r.v_i = (idm_trajectory_estimate){q[Q_VI], c.free_v ? c.v_scale * se_x[2] : 0, c.free_v ? NAN : 0};
    r.t_0 = (idm_trajectory_estimate){q[Q_T0], c.free_t ? c.t_scale * se_x[c.p - 1] : 0, c.free_t ? NAN : 0};
    r.a_z = (idm_trajectory_estimate){q[Q_AZ], q[Q_AZ] * se_x[0], NAN};
    r.a_v = (idm_trajectory_estimate){q[Q_AV], q[Q_AV] * se_x[1], NAN};
    r.delta = (idm_trajectory_estimate){q[Q_DELTA], sqrt(var_d), NAN};
    r.t_s = (idm_trajectory_estimate){q[Q_TS], sqrt(var_t), NAN};
    r.v_i_fixed = !c.free_v;
    r.t_0_fixed = !c.free_t;
    r.delta_data = delta_data;
    r.t_s_data = tr->t[last] - q[Q_T0];
    r.rms = sqrt(rss / n);
    r.points = n;
    r.first = 0;
    r.last = last;
    r.max_is_last = last == tr->n - 1;
    r.parameters = c.p;
    r.iterations = iterations;
    r.gravity = g;
    r.mass = o->mass;
    r.d = d;
    r.rho_ratio = o->rho_ratio;

    if (B > 0) {
        /* moving-block bootstrap: the fitted curve plus the centred residuals in blocks */
        double *fitted = mem.zstar + n, *e = mem.f, mean = 0;
        for (int j = 0; j < n; j++) {
            fitted[j] = tr->z[j] + mem.f[j];
            e[j] = -mem.f[j];
            mean += e[j] / n;
        }
        for (int j = 0; j < n; j++)
            e[j] -= mean;
        const int L = o->block > 0 ? (o->block < n ? o->block : n) : block_length(e, n);
        gsl_rng_set(rng, o->seed);
        double *residuals = malloc((size_t)n * sizeof *residuals);
        if (!residuals) {
            st = idm_fail(IDM_ERR_MEMORY, "trajectory fit: no memory for the bootstrap");
            goto done;
        }
        memcpy(residuals, e, (size_t)n * sizeof *e);
        int ok = 0;
        c.z = mem.zstar;
        for (int b = 0; b < B; b++) {
            for (int j = 0; j < n;) {
                const size_t s = gsl_rng_uniform_int(rng, (unsigned long)(n - L + 1));
                for (int i = 0; i < L && j < n; i++, j++)
                    mem.zstar[j] = fitted[j] + residuals[s + (size_t)i];
            }
            double xb[4];
            memcpy(xb, x, sizeof xb);
            idm__kd_stop sb;
            if (solve(&c, w, cov, xb, NULL) == IDM_OK && quantities(&c, xb, o, mem.rep + (size_t)ok * N_Q, &sb) == IDM_OK)
                ok++;
        }
        free(residuals);
        c.z = tr->z;
        r.block = L;
        r.replicates = ok;
        double *column = malloc((size_t)(ok > 0 ? ok : 1) * sizeof *column);
        if (!column) {
            st = idm_fail(IDM_ERR_MEMORY, "trajectory fit: no memory for the bootstrap");
            goto done;
        }
        idm_trajectory_estimate *target[N_Q] = {&r.k, &r.d_1, &r.v_i, &r.t_0, &r.a_z, &r.a_v, &r.delta, &r.t_s};
        for (int k = 0; k < N_Q; k++) {
            if ((k == Q_VI && !c.free_v) || (k == Q_T0 && !c.free_t) || isnan(q[k]))
                continue;
            for (int b = 0; b < ok; b++)
                column[b] = mem.rep[(size_t)b * N_Q + k];
            target[k]->se_bootstrap = central_half_width(column, ok);
        }
        free(column);
    }
    *out = r;
    st = IDM_OK;
done:
    gsl_rng_free(rng);
    gsl_matrix_free(cov);
    gsl_multifit_nlinear_free(w);
    fit_memory_free(&mem);
    return st;
}

/* ------------------------------------------------------------ the curve */

typedef struct timed {
    double t;
    int index;
} timed;

static int timed_cmp(const void *a, const void *b)
{
    const double x = ((const timed *)a)->t, y = ((const timed *)b)->t;
    return (x > y) - (x < y);
}

idm_status idm_trajectory_fit_curve(const idm_trajectory_fit_result *r, const double *t, int n, double *z, double *v,
                                    double *a)
{
    if (n < 0 || (n > 0 && !t))
        return idm_fail(IDM_ERR_ARGUMENT, "trajectory fit curve: %d times without an array", n);
    const double kappa = r->k.value / r->mass, d_1 = r->d_1.value, v_i = r->v_i.value, t_0 = r->t_0.value;
    const double g = r->gravity;
    timed *order = malloc((size_t)(n > 0 ? n : 1) * sizeof *order);
    double *tau = malloc((size_t)(n > 0 ? n : 1) * (1 + IDM__KD_STATE) * sizeof *tau);
    if (!order || !tau) {
        free(order);
        free(tau);
        return idm_fail(IDM_ERR_MEMORY, "trajectory fit curve: no memory for %d times", n);
    }
    for (int i = 0; i < n; i++) {
        if (!isfinite(t[i])) {
            free(order);
            free(tau);
            return idm_fail(IDM_ERR_ARGUMENT, "trajectory fit curve: t[%d] = %g is not finite", i, t[i]);
        }
        order[i] = (timed){t[i], i};
    }
    qsort(order, (size_t)n, sizeof *order, timed_cmp);
    int j0 = 0;
    for (; j0 < n && order[j0].t < t_0; j0++) {
        const double s = order[j0].t - t_0;
        const int i = order[j0].index;
        if (z)
            z[i] = v_i * s + 0.5 * g * s * s;
        if (v)
            v[i] = v_i + g * s;
        if (a)
            a[i] = g;
    }
    const int m = n - j0;
    double *states = tau + (n > 0 ? n : 1);
    for (int k = 0; k < m; k++)
        tau[k] = order[j0 + k].t - t_0;
    const idm__kd_law law = {.gravity = g, .c_z = kappa, .c_v = 1.0 / d_1, .v_i = v_i};
    idm__kd_stop stop;
    idm_status st = idm__kd_solve(&law, false, tau, m, states, &stop);
    if (st == IDM_OK)
        for (int k = 0; k < m; k++) {
            const int i = order[j0 + k].index;
            const double zk = states[IDM__KD_STATE * k], vk = states[IDM__KD_STATE * k + 1];
            if (z)
                z[i] = zk;
            if (v)
                v[i] = vk;
            if (a)
                a[i] = tau[k] >= stop.t_s ? 0.0 : g - kappa * zk - vk * vk / d_1;
        }
    free(order);
    free(tau);
    return st;
}
