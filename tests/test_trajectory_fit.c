/* The trajectory fit against trajectories made here, independently of the
 * code under test:
 *  - the Katsuragi-Durian law m z'' = m g - k z - m z'^2/d_1 has v^2(z) in
 *    closed form (d(v^2)/dz = 2g - 2 (k/m) z - 2 v^2/d_1 is linear in v^2):
 *    v^2 = (v_i^2 - A) e^{-2z/d_1} + A - (k/m) d_1 z, A = g d_1 + (k/m) d_1^2/2;
 *    delta is its root (bisection), and t(z) = int_0^z dz/v by composite
 *    Gauss-Legendre in s = (delta - z)^(1/2), where the integrand 2s/v is
 *    smooth; z(t) by bisection on t(z). Before the contact, free fall.
 *  - five (k, d_1) pairs over the paper's range (a_z 0.5-2, a_v 0.4-1.6,
 *    d = 10-50 mm, rho/rho_g = 0.5-4, v_i/V 0.5-6), 300 rows at irregular
 *    times from before the contact to after the stop, Gaussian noise of
 *    1e-4 m: k, d_1, v_i, t_0, delta and t_s within 3 standard errors of
 *    the truth, k and d_1 to better than 20 %, and the bootstrap's errors
 *    within a factor 2 of the Jacobian's (white noise: they should agree);
 *  - exact data: the truth to 1e-7; the Jacobian's errors against the
 *    spread of 100 noisy fits (within 25 %);
 *  - the law's variational equations against central differences;
 *  - the CSV reader's refusals, each naming the file and line. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "model/kd_ode.h"
#include "impactdem/trajectory_fit.h"

static const double G = 9.8;

/* ----------------------------------------------------- the exact law */

typedef struct truth {
    double kappa, d_1, v_i; /* k/m, m, m/s */
    double delta, t_s;
} truth;

static double v2_of_z(const truth *L, double z)
{
    const double A = G * L->d_1 + 0.5 * L->kappa * L->d_1 * L->d_1;
    return (L->v_i * L->v_i - A) * exp(-2 * z / L->d_1) + A - L->kappa * L->d_1 * z;
}

/* 2 s / v at z = delta - s^2, for s > 0 */
static double integrand(const truth *L, double s)
{
    return 2 * s / sqrt(v2_of_z(L, L->delta - s * s));
}

/* Composite 16-point Gauss-Legendre over [a, b] in 32 panels. */
static double gauss_legendre(const truth *L, double a, double b)
{
    static const double x[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274, 0.6178762444026438,
                                0.7554044083550030, 0.8656312023878318, 0.9445750230732326, 0.9894009349916499};
    static const double w[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025, 0.1495959888165767,
                                0.1246289712555339, 0.0951585116824928, 0.0622535239386479, 0.0271524594117541};
    const int panels = 32;
    const double h = (b - a) / panels;
    double sum = 0;
    for (int p = 0; p < panels; p++) {
        const double c = a + (p + 0.5) * h, r = 0.5 * h;
        for (int k = 0; k < 8; k++)
            sum += w[k] * r * (integrand(L, c - r * x[k]) + integrand(L, c + r * x[k]));
    }
    return sum;
}

static void truth_stop(truth *L)
{
    /* v^2 > 0 from 0 to delta; bracket by doubling, then bisection */
    double lo = 0, hi = 1e-3;
    while (v2_of_z(L, hi) > 0)
        hi *= 2;
    for (int i = 0; i < 200; i++) {
        const double mid = 0.5 * (lo + hi);
        if (v2_of_z(L, mid) > 0)
            lo = mid;
        else
            hi = mid;
    }
    L->delta = 0.5 * (lo + hi);
    L->t_s = gauss_legendre(L, 0, sqrt(L->delta));
}

/* z at time tau after the contact */
static double truth_z(const truth *L, double tau)
{
    if (tau <= 0)
        return L->v_i * tau + 0.5 * G * tau * tau;
    if (tau >= L->t_s)
        return L->delta;
    double lo = 0, hi = sqrt(L->delta); /* the time to depth delta - s^2 falls as s grows */
    for (int i = 0; i < 100; i++) {
        const double mid = 0.5 * (lo + hi);
        if (L->t_s - gauss_legendre(L, 0, mid) > tau)
            lo = mid;
        else
            hi = mid;
    }
    const double s = 0.5 * (lo + hi);
    return L->delta - s * s;
}

#include "test_rng.h"

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* A paper-like case: d, rho/rho_g, a_z, a_v, v_i */
typedef struct paper_case {
    double d, R, a_z, a_v, v_i;
} paper_case;

static truth truth_of(const paper_case *pc)
{
    truth L = {pc->a_z * G / (pc->R * pc->d), pc->R * pc->d / pc->a_v, pc->v_i, 0, 0};
    truth_stop(&L);
    return L;
}

enum { ROWS = 300 };
static const double T0 = 0.0123, NOISE = 1e-4;

/* ROWS rows at uniform random times over [t_0 - 0.1 t_s, t_0 + 1.3 t_s] */
static void make_rows(const truth *L, double noise, idm_trajectory *tr, double *t, double *z, int *line)
{
    for (int i = 0; i < ROWS; i++)
        t[i] = T0 + L->t_s * (-0.1 + 1.4 * uniform01());
    qsort(t, ROWS, sizeof *t, cmp_double);
    for (int i = 0; i < ROWS; i++) {
        z[i] = truth_z(L, t[i] - T0) + noise * gaussian();
        line[i] = i + 2;
    }
    memset(tr, 0, sizeof *tr);
    snprintf(tr->source, sizeof tr->source, "synthetic.csv");
    tr->n = ROWS;
    tr->t = t;
    tr->z = z;
    tr->line = line;
}

static void within(const char *what, const idm_trajectory_estimate *e, double want, double nsigma)
{
    const double got = e->value, se = e->se;
    print_message("  %-6s %.6g +- %.3g (bootstrap %.3g; truth %.6g, %+.2f se)\n", what, got, se, e->se_bootstrap, want,
                  (got - want) / se);
    if (!(fabs(got - want) <= nsigma * se))
        fail_msg("%s = %.9g +- %.3g is %.2f standard errors from the truth %.9g", what, got, se, (got - want) / se,
                 want);
}

static const paper_case CASES[] = {
    {0.020, 1.0, 1.0, 0.8, 1.0}, /* the paper's coefficients, fig. 4's projectile */
    {0.050, 0.5, 0.5, 1.6, 2.0}, /* light, strong drag */
    {0.010, 4.0, 2.0, 0.4, 0.5}, /* heavy, weak drag, slow */
    {0.030, 2.0, 1.5, 1.2, 3.0}, /* fast */
    {0.040, 1.0, 0.7, 0.5, 0.3}, /* slow, v_i/V = 0.5 */
};
enum { N_CASES = sizeof CASES / sizeof CASES[0] };

static void recovered_within_errors(void **state)
{
    (void)state;
    rng_state = 0x9E3779B97F4A7C15ULL;
    double t[ROWS], z[ROWS];
    int line[ROWS];
    for (int c = 0; c < N_CASES; c++) {
        const paper_case *pc = &CASES[c];
        const truth L = truth_of(pc);
        const double mass = 0.05;
        idm_trajectory tr;
        make_rows(&L, NOISE, &tr, t, z, line);
        idm_trajectory_fit_options o;
        idm_trajectory_fit_options_default(&o);
        o.d = pc->d;
        o.mass = mass;
        o.rho_ratio = pc->R;
        o.gravity = G;
        o.bootstrap = 200;
        idm_trajectory_fit_result r;
        assert_int_equal(idm_trajectory_fit(&tr, &o, &r), IDM_OK);
        print_message("case %d: d = %g m, R = %g, a_z = %g, a_v = %g, v_i = %g m/s (v_i/V = %.2f): %d rows in the "
                      "window, %d iterations, rms %.3g m, block %d, %d replicates\n",
                      c, pc->d, pc->R, pc->a_z, pc->a_v, pc->v_i, pc->v_i / sqrt(pc->R * G * pc->d), r.points,
                      r.iterations, r.rms, r.block, r.replicates);
        within("k", &r.k, mass * L.kappa, 3);
        within("d_1", &r.d_1, L.d_1, 3);
        within("v_i", &r.v_i, L.v_i, 3);
        within("t_0", &r.t_0, T0, 3);
        within("a_z", &r.a_z, pc->a_z, 3);
        within("a_v", &r.a_v, pc->a_v, 3);
        within("delta", &r.delta, L.delta, 3);
        within("t_s", &r.t_s, L.t_s, 3);
        assert_true(r.k.se < 0.2 * r.k.value);
        assert_true(r.d_1.se < 0.2 * r.d_1.value);
        /* white noise: the bootstrap and the Jacobian should agree */
        const idm_trajectory_estimate *e[4] = {&r.k, &r.d_1, &r.v_i, &r.t_0};
        for (int k = 0; k < 4; k++) {
            const double ratio = e[k]->se_bootstrap / e[k]->se;
            if (!(ratio > 0.5 && ratio < 2))
                fail_msg("case %d: bootstrap se / Jacobian se = %.3f for parameter %d", c, ratio, k);
        }
        assert_true(fabs(r.rms / NOISE - 1) < 0.2);
        assert_true(r.replicates >= 190);
    }
}

static void exact_data_recovered(void **state)
{
    (void)state;
    rng_state = 12345;
    double t[ROWS], z[ROWS];
    int line[ROWS];
    for (int c = 0; c < N_CASES; c++) {
        const truth L = truth_of(&CASES[c]);
        idm_trajectory tr;
        make_rows(&L, 0, &tr, t, z, line);
        idm_trajectory_fit_options o;
        idm_trajectory_fit_options_default(&o);
        o.d = CASES[c].d;
        o.mass = 1;
        o.gravity = G;
        o.bootstrap = 0;
        idm_trajectory_fit_result r;
        assert_int_equal(idm_trajectory_fit(&tr, &o, &r), IDM_OK);
        print_message("case %d exact: k/m %.3e, d_1 %.3e, v_i %.3e, t_0 %.3e relative errors; rms %.2g m\n", c,
                      r.k.value / L.kappa - 1, r.d_1.value / L.d_1 - 1, r.v_i.value / L.v_i - 1,
                      (r.t_0.value - T0) / L.t_s, r.rms);
        assert_true(fabs(r.k.value / L.kappa - 1) < 1e-7);
        assert_true(fabs(r.d_1.value / L.d_1 - 1) < 1e-7);
        assert_true(fabs(r.v_i.value / L.v_i - 1) < 1e-7);
        assert_true(fabs(r.t_0.value - T0) < 1e-7 * L.t_s);
        assert_true(isnan(r.a_z.value) && isnan(r.a_v.value)); /* no rho/rho_g given */
        /* the fitted law's stop: the closed form's delta, the quadrature's t_s */
        assert_true(fabs(r.delta.value / L.delta - 1) < 1e-7);
        assert_true(fabs(r.t_s.value / L.t_s - 1) < 1e-6);
    }
}

/* Over 100 noisy data sets of case 0 the Jacobian's standard errors match
 * the spread of the estimates; given v_i and t_0 the same holds for k, d_1. */
static void stderr_matches_spread(void **state)
{
    (void)state;
    enum { SETS = 100 };
    const truth L = truth_of(&CASES[0]);
    double t[ROWS], z[ROWS], exact[ROWS];
    int line[ROWS];
    rng_state = 0xC0FFEEULL;
    idm_trajectory tr;
    make_rows(&L, 0, &tr, t, exact, line); /* one set of times; the noise changes */
    tr.z = z;
    for (int fixed = 0; fixed < 2; fixed++) {
        double s[2] = {0}, s2[2] = {0}, se[2] = {0};
        for (int k = 0; k < SETS; k++) {
            for (int i = 0; i < ROWS; i++)
                z[i] = exact[i] + NOISE * gaussian();
            idm_trajectory_fit_options o;
            idm_trajectory_fit_options_default(&o);
            o.d = CASES[0].d;
            o.mass = 1;
            o.gravity = G;
            o.bootstrap = 0;
            if (fixed) {
                o.v_i = L.v_i;
                o.t0 = T0;
            }
            idm_trajectory_fit_result r;
            if (idm_trajectory_fit(&tr, &o, &r) != IDM_OK)
                fail_msg("set %d%s: %s", k, fixed ? " (v_i, t_0 given)" : "", idm_last_error());
            assert_int_equal(r.parameters, fixed ? 2 : 4);
            const double v[2] = {r.k.value, r.d_1.value}, e[2] = {r.k.se, r.d_1.se};
            for (int j = 0; j < 2; j++) {
                s[j] += v[j];
                s2[j] += v[j] * v[j];
                se[j] += e[j];
            }
        }
        for (int j = 0; j < 2; j++) {
            const double mean = s[j] / SETS, sd = sqrt((s2[j] - SETS * mean * mean) / (SETS - 1)), mse = se[j] / SETS;
            const double want = j ? L.d_1 : L.kappa;
            print_message("%s%s: mean %.5g (truth %.5g), spread %.3g, mean se %.3g (ratio %.3f)\n", j ? "d_1" : "k/m",
                          fixed ? " (v_i, t_0 given)" : "", mean, want, sd, mse, mse / sd);
            assert_true(fabs(mse / sd - 1) < 0.25);
            assert_true(fabs(mean - want) < 3 * sd / sqrt(SETS));
        }
    }
}

/* The law's variational equations (the fit's Jacobian) against central
 * differences of the law itself, at times before and after the stop. */
static void sensitivities_match_differences(void **state)
{
    (void)state;
    const idm__kd_law base = {.gravity = G, .c_z = 490, .c_v = 40, .v_i = 1.0};
    idm__kd_stop stop;
    assert_int_equal(idm__kd_solve(&base, false, NULL, 0, NULL, &stop), IDM_OK);
    const double times[4] = {0.1 * stop.t_s, 0.5 * stop.t_s, 0.95 * stop.t_s, 2 * stop.t_s};
    double y[4 * IDM__KD_STATE_SENS];
    assert_int_equal(idm__kd_solve(&base, true, times, 4, y, &stop), IDM_OK);
    for (int q = 0; q < 3; q++) {
        idm__kd_law up = base, down = base;
        double *pu = q == 0 ? &up.c_z : q == 1 ? &up.c_v : &up.v_i;
        double *pd = q == 0 ? &down.c_z : q == 1 ? &down.c_v : &down.v_i;
        const double h = 1e-5 * *pu;
        *pu += h;
        *pd -= h;
        double yu[4 * IDM__KD_STATE], yd[4 * IDM__KD_STATE];
        assert_int_equal(idm__kd_solve(&up, false, times, 4, yu, NULL), IDM_OK);
        assert_int_equal(idm__kd_solve(&down, false, times, 4, yd, NULL), IDM_OK);
        for (int i = 0; i < 4; i++) {
            const double fd = (yu[2 * i] - yd[2 * i]) / (2 * h), an = y[8 * i + 2 + 2 * q];
            print_message("q %d, t = %.2f t_s: dz/dq %.9g, differences %.9g\n", q, times[i] / stop.t_s, an, fd);
            assert_true(fabs(an - fd) <= 1e-6 * fabs(an) + 1e-12);
        }
    }
}

/* ------------------------------------------------------ refusals */

static char tmpdir[64];

static const char *write_file(const char *name, const char *text)
{
    static char path[128];
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    return path;
}

/* The loader refuses `text` with a message holding `want` (after the file name). */
static void refused(const char *name, const char *text, const char *want)
{
    const char *path = write_file(name, text);
    idm_trajectory tr;
    idm_status st = idm_trajectory_load_csv(path, &tr);
    char expect[256];
    snprintf(expect, sizeof expect, "%s%s", path, want);
    if (st != IDM_ERR_FORMAT || !strstr(idm_last_error(), expect))
        fail_msg("%s: status %d, message '%s' (wanted '%s')", name, st, idm_last_error(), expect);
    assert_int_equal(tr.n, 0);
    assert_null(tr.t);
}

/* 12 rows of a fall into a bed, for the fit's own refusals */
static void some_rows(char *buf, size_t size, double scale_t, double scale_z)
{
    size_t k = (size_t)snprintf(buf, size, "# a comment\nt,z,v\n");
    for (int i = 0; i < 12; i++) {
        const double tt = 1e-3 * i, zz = tt * (1.0 - 10 * tt);
        k += (size_t)snprintf(buf + k, size - k, "%.6g,%.9g,%g\n", scale_t * tt, scale_z * zz, 1.0 - 20 * tt);
    }
}

static void csv_refusals(void **state)
{
    (void)state;
    refused("empty.csv", "# nothing\n\n", ": no header line");
    refused("nocol.csv", "time,x\n0,1\n", ":1: the header has no column z");
    refused("mm.csv", "t (s),z (mm)\n0,1\n", ":1: column 'z (mm)' is in 'mm'");
    refused("twice.csv", "t,time,z\n0,0,0\n", ":1: two columns for time");
    refused("fields.csv", "t,z\n0,0\n0.001,0.001,5\n", ":3: 3 fields where the header has 2");
    refused("nan.csv", "t,z\n0,0\n0.001,nan\n", ":3: z = 'nan' is not a finite number");
    refused("text.csv", "t,z\n0,0\nabc,0.001\n", ":3: t = 'abc' is not a finite number");
    refused("order.csv", "t,z\n0,0\n0.002,0.001\n0.001,0.002\n", ":4: t = 0.001 s is not after t = 0.002 s on line 3");
    refused("same.csv", "t,z\n0,0\n0,0.001\n", ":3: t = 0 s is not after");
    refused("km.csv", "t,z\n0,0\n0.001,1500\n", ":3: z = 1500 m: a depth beyond 10 m");
    refused("span.csv", "t,z\n0,0\n150,0.01\n", ":3: t = 150 s is 150 s after the first row");
    refused("rows.csv", "# header only\nt,z\n", ":2: no data row");
    /* the accepted forms: units in brackets, aliases, other columns, semicolons, spaces */
    const char *ok[] = {"time [s];depth (m);f\n0;0;x\n0.001;0.001;y\n", "  t   z  \n0 0\n0.001 0.001\n",
                        "\"t\",\"z\",\"a\"\r\n0,0,9.8\r\n0.001,0.001,9.8\r\n"};
    for (int i = 0; i < 3; i++) {
        idm_trajectory tr;
        assert_int_equal(idm_trajectory_load_csv(write_file("ok.csv", ok[i]), &tr), IDM_OK);
        assert_int_equal(tr.n, 2);
        assert_float_equal(tr.z[1], 0.001, 0);
        assert_int_equal(tr.line[1], 3);
        assert_true((tr.a != NULL) == (i == 2));
        idm_trajectory_free(&tr);
    }
    idm_trajectory tr;
    assert_int_equal(idm_trajectory_load_csv("/nonexistent/x.csv", &tr), IDM_ERR_IO);

    /* the fit's refusals: too few rows, never below the surface, units */
    char buf[4096];
    idm_trajectory_fit_options o;
    idm_trajectory_fit_options_default(&o);
    o.d = 0.02;
    o.mass = 0.01;
    idm_trajectory_fit_result r;
    const struct { const char *name; double st, sz; const char *text, *want; } fits[] = {
        {"few.csv", 1, 1, "t,z\n0,0\n0.001,0.001\n0.002,0.0015\n0.003,0.001\n", ":?: only 3 rows"},
        {"above.csv", 1, 1, "t,z\n0,-0.01\n0.001,-0.005\n0.002,0\n", ":?: the sphere never goes below"},
        {"deep.csv", 1, 1000, NULL, ":14: z = "},
        {"slow.csv", 1000, 1, NULL, ":14: the maximum depth comes 11 s after the first row"},
    };
    for (size_t i = 0; i < sizeof fits / sizeof fits[0]; i++) {
        const char *text = fits[i].text;
        if (!text) {
            some_rows(buf, sizeof buf, fits[i].st, fits[i].sz);
            text = buf;
        }
        const char *path = write_file(fits[i].name, text);
        assert_int_equal(idm_trajectory_load_csv(path, &tr), IDM_OK);
        assert_int_equal(idm_trajectory_fit(&tr, &o, &r), IDM_ERR_ARGUMENT);
        char expect[256];
        const char *w = fits[i].want;
        if (strncmp(w, ":?", 2) == 0) /* no line: the file as a whole */
            snprintf(expect, sizeof expect, "%s%s", path, w + 2);
        else
            snprintf(expect, sizeof expect, "%s%s", path, w);
        if (!strstr(idm_last_error(), expect))
            fail_msg("%s: message '%s' (wanted '%s')", fits[i].name, idm_last_error(), expect);
        idm_trajectory_free(&tr);
    }
}

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/idm-test-fit-XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sensitivities_match_differences),
        cmocka_unit_test(exact_data_recovered),
        cmocka_unit_test(recovered_within_errors),
        cmocka_unit_test(stderr_matches_spread),
        cmocka_unit_test(csv_refusals),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
