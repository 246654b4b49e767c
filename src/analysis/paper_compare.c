/* Comparisons with the paper that REPORT.md makes beside the analysis
 * (report_parts.h): the d_1 slope of fig. 5c and the side study's collapse
 * in fig. 2's axes. */
#include "analysis/report_parts.h"

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/fail.h"
#include "core/input_file.h"
#include "impactdem/fit.h"
#include "impactdem/model.h"
#include "impactdem/paper_protocol.h"
#include "impactdem/version.h"
#include "io/io_internal.h"
#include "util/median.h"


/* d_1/d = c rho/rho_g over the groups (fig. 5c). */
idm_estimate idm__paper_d1_slope(const idm_analysis *a)
{
    idm_estimate e = {0};
    e.value = e.se = e.se_jackknife = NAN;
    double *x = malloc((size_t)(a->n_groups + 1) * sizeof *x), *y = malloc((size_t)(a->n_groups + 1) * sizeof *y);
    int n = 0;
    for (int k = 0; x && y && k < a->n_groups; k++)
        if (a->groups[k].d1_over_d.ok) {
            x[n] = a->groups[k].rho_ratio;
            y[n++] = a->groups[k].d1_over_d.value;
        }
    e.n = n;
    idm_line_fit lf;
    if (n >= 2 && idm_fit_proportional(x, y, n, &lf) == IDM_OK) {
        e.ok = true;
        e.value = lf.slope;
        e.se = lf.slope_se;
    } else {
        snprintf(e.reason, sizeof e.reason, "needs d_1/d of at least 2 groups (d, rho/rho_g), have %d", n);
    }
    free(x);
    free(y);
    return e;
}

/* ln(delta/d) of the runs at one diameter by ln(h/d), ascending; runs at
 * equal h/d (repeats on other beds) enter as their mean. */
typedef struct depth_curve {
    int n;
    double *ln_x, *sum_ln_y, *sum_ln_y21; /* ln(h/d); sums of ln(delta/d) and of eq. (2.1)'s */
    int *count;
} depth_curve;

static void add_to_curve(depth_curve *c, double x, double y, double y21)
{
    const double lx = log(x);
    int i = 0;
    while (i < c->n && c->ln_x[i] < lx - 1e-9)
        i++;
    if (i == c->n || fabs(c->ln_x[i] - lx) > 1e-9) {
        for (int k = c->n; k > i; k--) {
            c->ln_x[k] = c->ln_x[k - 1];
            c->sum_ln_y[k] = c->sum_ln_y[k - 1];
            c->sum_ln_y21[k] = c->sum_ln_y21[k - 1];
            c->count[k] = c->count[k - 1];
        }
        c->ln_x[i] = lx;
        c->sum_ln_y[i] = c->sum_ln_y21[i] = 0;
        c->count[i] = 0;
        c->n++;
    }
    c->sum_ln_y[i] += log(y);
    c->sum_ln_y21[i] += log(y21);
    c->count[i]++;
}

/* Log-log interpolation of curve `c` at ln_x. False outside its range, but
 * for a 2 % margin: the impact speed is measured at the first contact, so
 * runs planned at equal v_i/V differ in h/d by a few 0.1 %; across the
 * margin the end segment is extended. */
static bool curve_at(const depth_curve *c, double ln_x, double *ln_y, double *ln_y21)
{
    const double margin = log(1.02);
    if (c->n == 0 || ln_x < c->ln_x[0] - margin || ln_x > c->ln_x[c->n - 1] + margin)
        return false;
    int i = 0;
    while (i + 2 < c->n && c->ln_x[i + 1] < ln_x)
        i++;
    const double y0 = c->sum_ln_y[i] / c->count[i], y21_0 = c->sum_ln_y21[i] / c->count[i];
    if (c->n == 1) {
        *ln_y = y0;
        *ln_y21 = y21_0;
        return true;
    }
    const double w = (ln_x - c->ln_x[i]) / (c->ln_x[i + 1] - c->ln_x[i]);
    *ln_y = y0 + w * (c->sum_ln_y[i + 1] / c->count[i + 1] - y0);
    *ln_y21 = y21_0 + w * (c->sum_ln_y21[i + 1] / c->count[i + 1] - y21_0);
    return true;
}

/* Fig. 2's collapse over the runs of `s` and `more` (NULL: none) at
 * rho = rho_g whose d is one of `ds`, in two ways. In fig. 2's axes
 * (delta/d against H/d, H = h + delta): the common power law and each
 * d's offset from it. At equal drop height h/d, which at equal rho is equal
 * v_i/V: the largest d's delta/d over the smallest's, interpolated in
 * log-log between the smallest d's runs; this one still sees a separation
 * when delta >> h puts every run on delta = H, where fig. 2's axes cannot.
 * `p`: the plan's parameters, for eq. (2.1) at the effective density
 * ratio of its mass model. Each run measured is a row of `csv` (NULL:
 * none), named by `model`. */
idm__collapse idm__paper_collapse(const idm_run_set *s, const idm_run_set *more, const double *ds, int nds,
                                 const idm_params *p, FILE *csv, const char *model)
{
    idm__collapse c;
    memset(&c, 0, sizeof c);
    c.alpha = c.alpha_se = c.scatter = NAN;
    c.separation = c.separation_lo = c.separation_hi = c.separation_eq21 = NAN;
    const int n_s = s->n, n = n_s + (more ? more->n : 0);
    double *x = malloc((size_t)(n + 1) * sizeof *x), *y = malloc((size_t)(n + 1) * sizeof *y);
    double *h = malloc((size_t)(n + 1) * sizeof *h), *y21 = malloc((size_t)(n + 1) * sizeof *y21);
    double *curve_buf = malloc((size_t)(3 * (n + 1)) * sizeof *curve_buf);
    int *which = malloc((size_t)(n + 1) * sizeof *which), *curve_count = malloc((size_t)(n + 1) * sizeof *curve_count);
    if (!x || !y || !h || !y21 || !curve_buf || !which || !curve_count)
        goto out;
    c.n_d = nds < 8 ? nds : 8;
    for (int j = 0; j < c.n_d; j++)
        c.d[j] = ds[j];
    for (int i = 0; i < n; i++) {
        const idm_run *r = i < n_s ? &s->runs[i] : &more->runs[i - n_s];
        if (fabs(r->rho_ratio - 1.0) > 1e-6 || !(r->delta > 0) || !(r->H > 0) || !(r->h > 0))
            continue;
        int j = -1;
        for (int q = 0; q < c.n_d; q++)
            if (fabs(r->d - ds[q]) <= 1e-6 * ds[q])
                j = q;
        if (j < 0)
            continue;
        x[c.n] = r->H / r->d;
        y[c.n] = r->delta / r->d;
        h[c.n] = r->h / r->d;
        y21[c.n] = idm_sweep_depth_estimate(r->d, idm_sweep_effective_ratio(p, r->d, r->rho_ratio), r->v_i,
                                            r->gravity) / r->d;
        if (csv)
            fprintf(csv, "%s,%.9g,%.9g,%.9g,%.9g,%.9g,%s\n", model, 1e3 * r->d, h[c.n], x[c.n], y[c.n], y21[c.n],
                    r->name);
        which[c.n++] = j;
    }
    idm_power_fit pf;
    if (c.n >= 3 && idm_fit_power(x, y, c.n, &pf) == IDM_OK) {
        c.ok = true;
        c.alpha = pf.exponent;
        c.alpha_se = pf.exponent_se;
        double ss = 0;
        double sum[8] = {0};
        for (int i = 0; i < c.n; i++) {
            double res = log(y[i]) - (pf.log_prefactor + pf.exponent * log(x[i]));
            ss += res * res;
            sum[which[i]] += res;
            c.count[which[i]]++;
        }
        c.scatter = sqrt(ss / c.n);
        for (int j = 0; j < c.n_d; j++)
            c.offset[j] = c.count[j] ? sum[j] / c.count[j] : NAN;
    } else {
        for (int i = 0; i < c.n; i++)
            c.count[which[i]]++;
    }
    if (c.n_d >= 2) {
        int lo = 0, hi = 0; /* the smallest and the largest d, in whatever order the plan lists them */
        for (int j = 1; j < c.n_d; j++) {
            lo = c.d[j] < c.d[lo] ? j : lo;
            hi = c.d[j] > c.d[hi] ? j : hi;
        }
        depth_curve small = {0, curve_buf, curve_buf + n + 1, curve_buf + 2 * (n + 1), curve_count};
        for (int i = 0; i < c.n; i++)
            if (which[i] == lo && isfinite(y21[i]) && y21[i] > 0)
                add_to_curve(&small, h[i], y[i], y21[i]);
        double sum = 0, sum21 = 0;
        for (int i = 0; i < c.n; i++) {
            double ln_y, ln_y21;
            if (which[i] != hi || !isfinite(y21[i]) || !(y21[i] > 0) || !curve_at(&small, log(h[i]), &ln_y, &ln_y21))
                continue;
            const double ratio = y[i] / exp(ln_y);
            c.separation_lo = c.pairs ? fmin(c.separation_lo, ratio) : ratio;
            c.separation_hi = c.pairs ? fmax(c.separation_hi, ratio) : ratio;
            sum += log(ratio);
            sum21 += log(y21[i]) - ln_y21;
            c.pairs++;
        }
        if (c.pairs) {
            c.separation = exp(sum / c.pairs);
            c.separation_eq21 = exp(sum21 / c.pairs);
        }
    }
out:
    free(x);
    free(y);
    free(h);
    free(y21);
    free(curve_buf);
    free(which);
    free(curve_count);
    return c;
}
