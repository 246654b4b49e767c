/* Ordinary least squares with standard errors (include/impactdem/fit.h).
 *
 * The normal equations are not formed: gsl_multifit_linear solves by the
 * singular value decomposition of X with its columns balanced, and gives
 * Cov(b) = sigma^2 (X^T X)^-1 with sigma^2 = RSS/(n - p). The design is
 * refused when the reciprocal condition number of the balanced X is below
 * IDM__FIT_RCOND (a column within ~1e-10 of a combination of the others). */
#include "impactdem/fit.h"

#include <gsl/gsl_multifit.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fail.h"
#include "util/median.h"

#define IDM__FIT_RCOND 1e-10

idm_status idm_fit_ols(const double *X, const double *y, int n, int p, idm_fit *out)
{
    if (p < 1 || p > IDM_FIT_MAX_P)
        return idm_fail(IDM_ERR_ARGUMENT, "fit: %d parameters asked, between 1 and %d supported", p, IDM_FIT_MAX_P);
    if (n <= p)
        return idm_fail(IDM_ERR_ARGUMENT, "fit: %d points for %d parameters, at least %d needed", n, p, p + 1);
    for (int i = 0; i < n; i++) {
        if (!isfinite(y[i]))
            return idm_fail(IDM_ERR_ARGUMENT, "fit: y[%d] = %g is not finite", i, y[i]);
        for (int j = 0; j < p; j++)
            if (!isfinite(X[(size_t)i * p + j]))
                return idm_fail(IDM_ERR_ARGUMENT, "fit: X[%d][%d] = %g is not finite", i, j, X[(size_t)i * p + j]);
    }
    gsl_matrix *A = gsl_matrix_alloc((size_t)n, (size_t)p), *cov = gsl_matrix_alloc((size_t)p, (size_t)p);
    gsl_vector *b = gsl_vector_alloc((size_t)p);
    gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc((size_t)n, (size_t)p);
    idm_status st = IDM_OK;
    if (!A || !cov || !b || !w) {
        st = idm_fail(IDM_ERR_MEMORY, "fit: no memory for %d x %d design", n, p);
        goto done;
    }
    memcpy(A->data, X, (size_t)n * p * sizeof *X); /* row-major, tda = p */
    gsl_vector_const_view yv = gsl_vector_const_view_array(y, (size_t)n);
    double rss = 0;
    size_t rank = 0;
    if (gsl_multifit_linear_tsvd(A, &yv.vector, GSL_DBL_EPSILON, b, cov, &rss, &rank, w) != GSL_SUCCESS) {
        st = idm_fail(IDM_ERR_ARGUMENT, "fit: the least-squares solver failed over %d points", n);
        goto done;
    }
    const double rcond = gsl_multifit_linear_rcond(w);
    if (!(rcond >= IDM__FIT_RCOND) || rank < (size_t)p) {
        st = idm_fail(IDM_ERR_ARGUMENT,
                      "fit: the design's columns are (nearly) dependent over %d points (reciprocal condition "
                      "number %.2g; e.g. all x values equal): the fit is undetermined", n, rcond);
        goto done;
    }
    idm_fit f;
    memset(&f, 0, sizeof f);
    f.n = n;
    f.p = p;
    f.dof = n - p;
    for (int j = 0; j < p; j++)
        f.coef[j] = gsl_vector_get(b, (size_t)j);
    double mean = 0, tss = 0;
    for (int i = 0; i < n; i++)
        mean += y[i];
    mean /= n;
    for (int i = 0; i < n; i++)
        tss += (y[i] - mean) * (y[i] - mean);
    f.rss = rss;
    f.sigma2 = rss / f.dof;
    f.r2 = tss > 0 ? 1.0 - rss / tss : 1.0;
    for (int a = 0; a < p; a++)
        for (int c = 0; c < p; c++)
            f.cov[a][c] = gsl_matrix_get(cov, (size_t)a, (size_t)c);
    for (int j = 0; j < p; j++)
        f.se[j] = sqrt(f.cov[j][j]);
    *out = f;
done:
    gsl_multifit_linear_free(w);
    gsl_vector_free(b);
    gsl_matrix_free(cov);
    gsl_matrix_free(A);
    return st;
}

static idm_status idm__line(const double *x, const double *y, int n, int through_origin, idm_line_fit *out)
{
    if (n < 0 || (n > 0 && (!x || !y)))
        return idm_fail(IDM_ERR_ARGUMENT, "line fit: no data arrays");
    const int p = through_origin ? 1 : 2;
    double *X = malloc((size_t)(n > 0 ? n : 1) * p * sizeof *X);
    if (!X)
        return idm_fail(IDM_ERR_MEMORY, "line fit: no memory for %d points", n);
    for (int i = 0; i < n; i++) {
        if (through_origin) {
            X[i] = x[i];
        } else {
            X[2 * i] = 1.0;
            X[2 * i + 1] = x[i];
        }
    }
    idm_fit f = {0};
    idm_status st = idm_fit_ols(X, y, n, p, &f);
    free(X);
    if (st != IDM_OK)
        return st;
    idm_line_fit r = {0};
    if (through_origin) {
        r.slope = f.coef[0];
        r.slope_se = f.se[0];
    } else {
        r.intercept = f.coef[0];
        r.intercept_se = f.se[0];
        r.slope = f.coef[1];
        r.slope_se = f.se[1];
    }
    r.sigma = sqrt(f.sigma2);
    r.n = f.n;
    r.dof = f.dof;
    *out = r;
    return IDM_OK;
}

idm_status idm_fit_line(const double *x, const double *y, int n, idm_line_fit *out)
{
    return idm__line(x, y, n, 0, out);
}

idm_status idm_fit_proportional(const double *x, const double *y, int n, idm_line_fit *out)
{
    return idm__line(x, y, n, 1, out);
}

idm_status idm_fit_power(const double *x, const double *y, int n, idm_power_fit *out)
{
    if (n < 0 || (n > 0 && (!x || !y)))
        return idm_fail(IDM_ERR_ARGUMENT, "power-law fit: no data arrays");
    double *lx = malloc((size_t)(n > 0 ? n : 1) * 2 * sizeof *lx);
    if (!lx)
        return idm_fail(IDM_ERR_MEMORY, "power-law fit: no memory for %d points", n);
    double *ly = lx + (n > 0 ? n : 1);
    for (int i = 0; i < n; i++) {
        if (!(x[i] > 0 && y[i] > 0 && isfinite(x[i]) && isfinite(y[i]))) {
            free(lx);
            return idm_fail(IDM_ERR_ARGUMENT, "power-law fit: point %d (x = %g, y = %g) is not positive and finite",
                            i, x[i], y[i]);
        }
        lx[i] = log(x[i]);
        ly[i] = log(y[i]);
    }
    idm_line_fit l = {0};
    idm_status st = idm_fit_line(lx, ly, n, &l);
    free(lx);
    if (st != IDM_OK)
        return st;
    idm_power_fit r;
    r.exponent = l.slope;
    r.exponent_se = l.slope_se;
    r.log_prefactor = l.intercept;
    r.log_prefactor_se = l.intercept_se;
    r.prefactor = exp(l.intercept);
    r.prefactor_se = r.prefactor * l.intercept_se;
    r.n = l.n;
    r.dof = l.dof;
    *out = r;
    return IDM_OK;
}

idm_status idm_fit_scaling(const double *delta_over_d, const double *rho_ratio, const double *H_over_d, int n,
                           idm_scaling_fit *out)
{
    if (n < 0 || (n > 0 && (!delta_over_d || !rho_ratio || !H_over_d)))
        return idm_fail(IDM_ERR_ARGUMENT, "scaling fit: no data arrays");
    double *X = malloc((size_t)(n > 0 ? n : 1) * 4 * sizeof *X);
    if (!X)
        return idm_fail(IDM_ERR_MEMORY, "scaling fit: no memory for %d points", n);
    double *y = X + (size_t)(n > 0 ? n : 1) * 3;
    for (int i = 0; i < n; i++) {
        double a = delta_over_d[i], b = rho_ratio[i], c = H_over_d[i];
        if (!(a > 0 && b > 0 && c > 0 && isfinite(a) && isfinite(b) && isfinite(c))) {
            free(X);
            return idm_fail(IDM_ERR_ARGUMENT,
                            "scaling fit: point %d (delta/d = %g, rho/rho_g = %g, H/d = %g) is not positive and finite",
                            i, a, b, c);
        }
        X[3 * i] = 1.0;
        X[3 * i + 1] = log(b);
        X[3 * i + 2] = log(c);
        y[i] = log(a);
    }
    idm_fit f = {0};
    idm_status st = idm_fit_ols(X, y, n, 3, &f);
    free(X);
    if (st != IDM_OK)
        return st;
    idm_scaling_fit r;
    r.log_A = f.coef[0];
    r.log_A_se = f.se[0];
    r.A = exp(f.coef[0]);
    r.A_se = r.A * f.se[0];
    r.beta = f.coef[1];
    r.beta_se = f.se[1];
    r.alpha = f.coef[2];
    r.alpha_se = f.se[2];
    r.cov_alpha_beta = f.cov[1][2];
    r.n = f.n;
    r.dof = f.dof;
    *out = r;
    return IDM_OK;
}

/* c and s of the hinge at ln x_on = uon by least squares; returns the RSS
 * (INFINITY where the design is singular: every z = 0) */
static double hinge_at(const double *u, const double *w, int n, double uon, double *c, double *s, double *se_c,
                       double *se_s)
{
    double sz = 0, szz = 0, sw = 0, szw = 0;
    for (int i = 0; i < n; i++) {
        const double z = u[i] < uon ? u[i] - uon : 0.0;
        sz += z;
        szz += z * z;
        sw += w[i];
        szw += z * w[i];
    }
    const double det = n * szz - sz * sz;
    if (!(det > 0))
        return INFINITY;
    *s = (n * szw - sz * sw) / det;
    *c = (sw - *s * sz) / n;
    double rss = 0;
    for (int i = 0; i < n; i++) {
        const double z = u[i] < uon ? u[i] - uon : 0.0, e = w[i] - *c - *s * z;
        rss += e * e;
    }
    if (se_c && se_s) { /* (X^T X)^-1 of the two columns, times sigma^2 of the three-parameter fit */
        const double s2 = n > 3 ? rss / (n - 3) : NAN;
        *se_c = sqrt(s2 * szz / det);
        *se_s = sqrt(s2 * n / det);
    }
    return rss;
}

idm_status idm_fit_plateau_onset(const double *x, const double *y, int n, idm_onset_fit *out)
{
    if (n < 4 || !x || !y)
        return idm_fail(IDM_ERR_ARGUMENT, "plateau onset fit: needs >= 4 points, got %d", n);
    double *u = malloc((size_t)n * 3 * sizeof *u);
    if (!u)
        return idm_fail(IDM_ERR_MEMORY, "plateau onset fit: no memory for %d points", n);
    double *w = u + n, *sorted = u + 2 * n;
    for (int i = 0; i < n; i++) {
        if (!(x[i] > 0 && y[i] > 0 && isfinite(x[i]) && isfinite(y[i]))) {
            free(u);
            return idm_fail(IDM_ERR_ARGUMENT, "plateau onset fit: point %d (x = %g, y = %g) is not positive and finite",
                            i, x[i], y[i]);
        }
        u[i] = sorted[i] = log(x[i]);
        w[i] = log(y[i]);
    }
    qsort(sorted, (size_t)n, sizeof *sorted, idm__cmp_double);
    /* the distinct values: clusters of values within IDM_FIT_ONSET_DISTINCT
     * of their first, each kept as its largest, in place */
    int k = 0;
    double first = 0;
    for (int i = 0; i < n; i++) {
        if (k == 0 || sorted[i] > first + IDM_FIT_ONSET_DISTINCT) {
            first = sorted[i];
            k++;
        }
        sorted[k - 1] = sorted[i];
    }
    if (k < 3) {
        free(u);
        return idm_fail(IDM_ERR_ARGUMENT, "plateau onset fit: needs >= 3 distinct x, got %d", k);
    }
    /* the scan: (u_(2), u_(k)], two whole clusters always below */
    const double lo = sorted[1], hi = sorted[k - 1], step = (hi - lo) / IDM_FIT_ONSET_GRID;
    double *rss = malloc((size_t)IDM_FIT_ONSET_GRID * sizeof *rss);
    if (!rss) {
        free(u);
        return idm_fail(IDM_ERR_MEMORY, "plateau onset fit: no memory for the scan");
    }
    int best = -1;
    for (int g = 0; g < IDM_FIT_ONSET_GRID; g++) {
        double c, s;
        rss[g] = hinge_at(u, w, n, lo + (g + 1) * step, &c, &s, NULL, NULL);
        if (best < 0 || rss[g] < rss[best])
            best = g;
    }
    idm_onset_fit r = {0};
    const double uon = lo + (best + 1) * step;
    double c, s, se_c, se_s;
    r.rss = hinge_at(u, w, n, uon, &c, &s, &se_c, &se_s);
    r.n = n;
    r.dof = n - 3;
    const double bound = r.rss * (1.0 + 1.0 / r.dof);
    int g0 = best, g1 = best;
    while (g0 > 0 && rss[g0 - 1] <= bound)
        g0--;
    while (g1 < IDM_FIT_ONSET_GRID - 1 && rss[g1 + 1] <= bound)
        g1++;
    r.onset_at_edge = g0 == 0 || g1 == IDM_FIT_ONSET_GRID - 1;
    r.onset = exp(uon);
    r.onset_lo = exp(lo + (g0 + 1) * step);
    r.onset_hi = exp(lo + (g1 + 1) * step);
    r.onset_se = 0.5 * (r.onset_hi - r.onset_lo);
    r.plateau = exp(c);
    r.plateau_se = r.plateau * se_c;
    r.slope = s;
    r.slope_se = se_s;
    free(rss);
    free(u);
    *out = r;
    return IDM_OK;
}
