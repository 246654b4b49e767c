/* Least squares against hand-computed numbers and Monte-Carlo:
 *  - a straight line through 5 points worked by hand (slope 0.8, intercept 1.4,
 *    sigma^2 = 3.6/3, se(slope) = sqrt(0.12), se(intercept) = sqrt(0.72));
 *  - a line through the origin, an exact p = 4 fit, an exact power law;
 *  - eq. (2.1) on synthetic data from known A, alpha, beta with multiplicative
 *    lognormal noise (fixed seed): recovered within 3 standard errors, and the
 *    reported standard errors within 30 % of the spread over 200 datasets;
 *  - refused fits: too few points, a degenerate design, non-positive logs. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <cmocka.h>

#include "impactdem/fit.h"

static void line_by_hand(void **state)
{
    (void)state;
    const double x[5] = {0, 1, 2, 3, 4}, y[5] = {1, 3, 2, 5, 4};
    idm_line_fit f;
    assert_int_equal(idm_fit_line(x, y, 5, &f), IDM_OK);
    assert_float_equal(f.slope, 0.8, 1e-13);
    assert_float_equal(f.intercept, 1.4, 1e-13);
    assert_float_equal(f.slope_se, sqrt(0.12), 1e-13);
    assert_float_equal(f.intercept_se, sqrt(0.72), 1e-13);
    assert_float_equal(f.sigma, sqrt(1.2), 1e-13);
    assert_int_equal(f.n, 5);
    assert_int_equal(f.dof, 3);
}

static void line_through_origin(void **state)
{
    (void)state;
    const double x[3] = {1, 2, 3}, y[3] = {2, 4.5, 5.5};
    idm_line_fit f;
    assert_int_equal(idm_fit_proportional(x, y, 3, &f), IDM_OK);
    /* slope = sum xy / sum x^2 = 27.5 / 14; RSS = sum y^2 - slope * sum xy */
    double slope = 27.5 / 14, rss = (4 + 20.25 + 30.25) - slope * 27.5;
    assert_float_equal(f.slope, slope, 1e-13);
    assert_float_equal(f.slope_se, sqrt(rss / 2 / 14), 1e-12);
    assert_float_equal(f.intercept, 0, 0);
    assert_int_equal(f.dof, 2);
}

static void exact_four_parameters(void **state)
{
    (void)state;
    double X[8 * 4], y[8];
    for (int i = 0; i < 8; i++) {
        double a = i, b = (i * i) % 5, c = sin(i);
        X[4 * i] = 1;
        X[4 * i + 1] = a;
        X[4 * i + 2] = b;
        X[4 * i + 3] = c;
        y[i] = 1 + 2 * a - b + 0.5 * c;
    }
    idm_fit f;
    assert_int_equal(idm_fit_ols(X, y, 8, 4, &f), IDM_OK);
    const double want[4] = {1, 2, -1, 0.5};
    for (int j = 0; j < 4; j++) {
        assert_float_equal(f.coef[j], want[j], 1e-12);
        assert_true(f.se[j] < 1e-10);
    }
    assert_int_equal(f.dof, 4);
    assert_float_equal(f.r2, 1.0, 1e-12);
}

static void exact_power_law(void **state)
{
    (void)state;
    double x[6], y[6];
    for (int i = 0; i < 6; i++) {
        x[i] = 0.5 + i;
        y[i] = 3.0 * pow(x[i], 0.5);
    }
    idm_power_fit f;
    assert_int_equal(idm_fit_power(x, y, 6, &f), IDM_OK);
    assert_float_equal(f.prefactor, 3.0, 1e-12);
    assert_float_equal(f.exponent, 0.5, 1e-12);
    assert_true(f.exponent_se < 1e-12 && f.prefactor_se < 1e-11);
}

#include "test_rng.h"

enum { NPTS = 40, NSETS = 200 };
static const double A0 = 0.92, ALPHA0 = 0.31, BETA0 = 0.74, NOISE = 0.08;

static void synthetic(double *dd, double *rr, double *hh)
{
    static const double ratios[5] = {0.5, 1, 2, 4, 6};
    for (int i = 0; i < NPTS; i++) {
        rr[i] = ratios[i % 5];
        hh[i] = 1.0 * pow(40.0, (double)(i / 5) / 7.0); /* H/d from 1 to 40 */
        dd[i] = A0 * pow(rr[i], BETA0) * pow(hh[i], ALPHA0) * exp(NOISE * gaussian());
    }
}

static void scaling_recovered_within_errors(void **state)
{
    (void)state;
    double dd[NPTS], rr[NPTS], hh[NPTS];
    rng_state = 0x9E3779B97F4A7C15ULL;
    synthetic(dd, rr, hh);
    idm_scaling_fit f;
    assert_int_equal(idm_fit_scaling(dd, rr, hh, NPTS, &f), IDM_OK);
    print_message("A = %.4f +- %.4f, alpha = %.4f +- %.4f, beta = %.4f +- %.4f\n", f.A, f.A_se, f.alpha, f.alpha_se,
                  f.beta, f.beta_se);
    assert_true(fabs(f.A - A0) < 3 * f.A_se);
    assert_true(fabs(f.alpha - ALPHA0) < 3 * f.alpha_se);
    assert_true(fabs(f.beta - BETA0) < 3 * f.beta_se);
    assert_int_equal(f.n, NPTS);
    assert_int_equal(f.dof, NPTS - 3);

    /* the same through the single power law at fixed rho: alpha within 3 se */
    double x[8], y[8];
    int m = 0;
    for (int i = 0; i < NPTS; i++)
        if (rr[i] == 1) {
            x[m] = hh[i];
            y[m] = dd[i];
            m++;
        }
    idm_power_fit p;
    assert_int_equal(idm_fit_power(x, y, m, &p), IDM_OK);
    assert_true(fabs(p.exponent - ALPHA0) < 3 * p.exponent_se);
}

static void stderr_matches_monte_carlo(void **state)
{
    (void)state;
    double dd[NPTS], rr[NPTS], hh[NPTS];
    double s[3] = {0}, s2[3] = {0}, se[3] = {0};
    rng_state = 12345;
    for (int k = 0; k < NSETS; k++) {
        synthetic(dd, rr, hh);
        idm_scaling_fit f;
        assert_int_equal(idm_fit_scaling(dd, rr, hh, NPTS, &f), IDM_OK);
        const double v[3] = {f.A, f.alpha, f.beta}, e[3] = {f.A_se, f.alpha_se, f.beta_se};
        for (int j = 0; j < 3; j++) {
            s[j] += v[j];
            s2[j] += v[j] * v[j];
            se[j] += e[j];
        }
    }
    const char *names[3] = {"A", "alpha", "beta"};
    for (int j = 0; j < 3; j++) {
        double mean = s[j] / NSETS, sd = sqrt((s2[j] - NSETS * mean * mean) / (NSETS - 1));
        double mse = se[j] / NSETS;
        print_message("%s: mean %.4f, Monte-Carlo sd %.4f, mean reported se %.4f (ratio %.3f)\n", names[j], mean, sd,
                      mse, mse / sd);
        assert_true(fabs(mse / sd - 1.0) < 0.3);
    }
}

static void refused_fits(void **state)
{
    (void)state;
    const double x[3] = {1, 1, 1}, y[3] = {1, 2, 3}, neg[3] = {1, -1, 2};
    idm_line_fit l;
    idm_power_fit p;
    assert_int_equal(idm_fit_line(x, y, 2, &l), IDM_ERR_ARGUMENT);  /* n = p */
    assert_int_equal(idm_fit_line(x, y, 3, &l), IDM_ERR_ARGUMENT);  /* all x equal */
    assert_int_equal(idm_fit_power(neg, y, 3, &p), IDM_ERR_ARGUMENT);
    idm_fit f;
    assert_int_equal(idm_fit_ols(x, y, 3, 5, &f), IDM_ERR_ARGUMENT);
    double r1[4] = {1, 1, 1, 1}, h[4] = {1, 2, 3, 4}, d[4] = {1, 2, 3, 4};
    idm_scaling_fit s;
    assert_int_equal(idm_fit_scaling(d, r1, h, 4, &s), IDM_ERR_ARGUMENT); /* one density: beta undetermined */
    idm_onset_fit o;
    const double two[4] = {1, 1, 2, 2}, pos[4] = {1, 2, 3, 4}, bad[4] = {1, 2, 0, 4};
    assert_int_equal(idm_fit_plateau_onset(two, pos, 4, &o), IDM_ERR_ARGUMENT); /* 2 distinct x */
    assert_int_equal(idm_fit_plateau_onset(pos, pos, 3, &o), IDM_ERR_ARGUMENT); /* no degree of freedom */
    assert_int_equal(idm_fit_plateau_onset(bad, pos, 4, &o), IDM_ERR_ARGUMENT); /* x = 0 */
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The hinge of fig. 7 written down: y = P for x >= x_on, P (x/x_on)^q below. */
static double hinge(double x, double P, double x_on, double q)
{
    return x >= x_on ? P : P * pow(x / x_on, q);
}

/* Exact data on 24 log-spaced x from 0.3 to 6: the scan finds x_on to its
 * resolution (a step of ln x is 3/4000) and c, s exactly there. */
static void plateau_onset_exact(void **state)
{
    (void)state;
    double x[24], y[24];
    for (int i = 0; i < 24; i++) {
        x[i] = 0.3 * pow(20.0, i / 23.0);
        y[i] = hinge(x[i], 1.7, 2.5, -0.8);
    }
    idm_onset_fit f;
    assert_int_equal(idm_fit_plateau_onset(x, y, 24, &f), IDM_OK);
    print_message("onset %.5f [%.5f, %.5f], plateau %.6f, slope %.6f\n", f.onset, f.onset_lo, f.onset_hi, f.plateau,
                  f.slope);
    assert_true(fabs(f.onset / 2.5 - 1) < 2e-3);
    assert_true(fabs(f.plateau / 1.7 - 1) < 1e-3);
    assert_true(fabs(f.slope + 0.8) < 5e-3);
    assert_int_equal(f.dof, 21);
}

/* The campaign's design (v_i/V = 0.3, 1, 2, 4, 6, twelve runs each) with an
 * onset between two of its values and 8 % log-normal noise: over 300 sets
 * the onset's median is within 5 % of the truth, and its profile interval
 * holds the truth about as often as a 68 % interval should. */
static void plateau_onset_coverage(void **state)
{
    (void)state;
    static const double grid[5] = {0.3, 1, 2, 4, 6};
    enum { PER = 12, N = 5 * PER, SETS = 300 };
    const double P = 1.7, X_ON = 2.8, Q = -0.7;
    double x[N], y[N], onset[SETS];
    int covered = 0;
    rng_state = 0x243F6A8885A308D3ULL;
    for (int k = 0; k < SETS; k++) {
        for (int i = 0; i < N; i++) {
            x[i] = grid[i % 5];
            y[i] = hinge(x[i], P, X_ON, Q) * exp(0.08 * gaussian());
        }
        idm_onset_fit f;
        assert_int_equal(idm_fit_plateau_onset(x, y, N, &f), IDM_OK);
        onset[k] = f.onset;
        covered += f.onset_lo <= X_ON && X_ON <= f.onset_hi;
    }
    qsort(onset, SETS, sizeof *onset, cmp_double);
    const double median = 0.5 * (onset[SETS / 2 - 1] + onset[SETS / 2]);
    print_message("onset median %.4f (truth %.2f), interval coverage %.3f\n", median, X_ON, (double)covered / SETS);
    assert_true(fabs(median / X_ON - 1) < 0.05);
    assert_true(covered > 0.55 * SETS && covered < 0.85 * SETS);
}

/* Runs planned at v_i/V = 1, 3, 6 realise them to a few 0.1 %: each
 * cluster is one value of the design, so with a true onset at 2 (between
 * the first two) the scan starts after the second cluster and the interval
 * is cut there, not carried down into the first cluster. */
static void plateau_onset_clusters(void **state)
{
    (void)state;
    static const double grid[3] = {1, 3, 6};
    double x[30], y[30];
    for (int i = 0; i < 30; i++) {
        x[i] = grid[i % 3] * (1 + 0.002 * ((i / 3) % 5 - 2));
        y[i] = hinge(x[i], 1.7, 2.0, -0.8) * (1 + 0.01 * ((i * 7) % 5 - 2));
    }
    idm_onset_fit f;
    assert_int_equal(idm_fit_plateau_onset(x, y, 30, &f), IDM_OK);
    print_message("onset %.4f [%.4f, %.4f]%s\n", f.onset, f.onset_lo, f.onset_hi, f.onset_at_edge ? " at the edge" : "");
    assert_true(f.onset_lo > 3 * 1.004 - 1e-9);
    assert_true(f.onset_at_edge);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(line_by_hand),
        cmocka_unit_test(line_through_origin),
        cmocka_unit_test(exact_four_parameters),
        cmocka_unit_test(exact_power_law),
        cmocka_unit_test(scaling_recovered_within_errors),
        cmocka_unit_test(stderr_matches_monte_carlo),
        cmocka_unit_test(refused_fits),
        cmocka_unit_test(plateau_onset_exact),
        cmocka_unit_test(plateau_onset_coverage),
        cmocka_unit_test(plateau_onset_clusters),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
