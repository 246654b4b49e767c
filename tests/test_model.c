/* Eq. (4.2) against independent answers:
 *  - a_v = 0: a harmonic oscillator, omega^2 = a_z g / (R d), z_eq = R d / a_z,
 *    z(t) = z_eq (1 - cos wt) + (v_i / w) sin wt, so
 *    t_s = (pi - atan(v_i / (z_eq w))) / w, delta = z_eq + sqrt(z_eq^2 + (v_i/w)^2),
 *    and z = z_eq + A sin(wt - phi), A = sqrt(z_eq^2 + (v_i/w)^2), phi = atan2(z_eq, v_i/w),
 *    reaches f delta at t = (phi + asin((f delta - z_eq) / A)) / w;
 *  - full equation: a brute-force semi-implicit Euler written here, 1e-7 tau_z steps;
 *  - the scales tau_z, V, tau_v by hand, the collapse t_s/tau_z = f(v_i/V),
 *    the trajectory sampler, and refused inputs. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "impactdem/model.h"

static void rel_close(double got, double want, double tol, const char *what)
{
    double err = fabs(got / want - 1.0);
    if (!(err <= tol))
        fail_msg("%s: got %.12g, want %.12g (relative error %.3g > %.3g)", what, got, want, err, tol);
}

static void scales_by_hand(void **state)
{
    (void)state;
    idm_model m = idm_model_paper(0.03, 2.0, 9.8);
    assert_float_equal(m.a_z, 1.0, 0);
    assert_float_equal(m.a_v, 0.8, 0);
    rel_close(idm_model_tau_z(&m), sqrt(0.06 / 9.8), 1e-15, "tau_z");
    rel_close(idm_model_velocity_scale(&m), sqrt(2.0 * 9.8 * 0.03), 1e-15, "V");
    rel_close(idm_model_tau_v(&m, 1.5), 0.06 / 1.5, 1e-15, "tau_v");
    assert_true(isinf(idm_model_tau_v(&m, 0)));
    /* tau_z / tau_v = v_i / V */
    rel_close(idm_model_tau_z(&m) / idm_model_tau_v(&m, 1.5), 1.5 / idm_model_velocity_scale(&m), 1e-14,
              "tau_z/tau_v");
}

static void harmonic_oscillator_exact(void **state)
{
    (void)state;
    const struct { double d, R, vi, az; } cases[] = {
        {0.02, 1.0, 1.0, 1.0}, {0.03, 1.0, 0.0, 1.0}, {0.07, 4.0, 3.0, 1.3}, {0.01, 0.5, 10.0, 0.7},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        idm_model m = {cases[c].d, cases[c].R, 9.81, cases[c].az, 0.0};
        idm_model_result r;
        assert_int_equal(idm_model_solve(&m, cases[c].vi, &r), IDM_OK);
        double w = sqrt(m.a_z * m.gravity / (m.rho_ratio * m.d)), zeq = m.rho_ratio * m.d / m.a_z;
        double ts = (M_PI - atan(cases[c].vi / (zeq * w))) / w;
        double delta = zeq + sqrt(zeq * zeq + pow(cases[c].vi / w, 2));
        rel_close(r.t_s, ts, 1e-6, "harmonic t_s");
        rel_close(r.delta, delta, 1e-6, "harmonic delta");
        print_message("case %zu: t_s err %.2e, delta err %.2e, %ld steps\n", c, r.t_s / ts - 1,
                      r.delta / delta - 1, r.steps);
    }
}

static void harmonic_time_to_depth_exact(void **state)
{
    (void)state;
    const struct { double d, R, vi, az; } cases[] = {
        {0.02, 1.0, 1.0, 1.0}, {0.03, 1.0, 0.0, 1.0}, {0.07, 4.0, 3.0, 1.3}, {0.01, 0.5, 10.0, 0.7},
    };
    const double fractions[] = {0.1, 0.5, 0.95, 0.99, 1.0};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        idm_model m = {cases[c].d, cases[c].R, 9.81, cases[c].az, 0.0};
        const double w = sqrt(m.a_z * m.gravity / (m.rho_ratio * m.d)), zeq = m.rho_ratio * m.d / m.a_z;
        const double amp = sqrt(zeq * zeq + pow(cases[c].vi / w, 2)), phi = atan2(zeq, cases[c].vi / w);
        const double delta = zeq + amp;
        for (size_t k = 0; k < sizeof fractions / sizeof fractions[0]; k++) {
            const double want = (phi + asin((fractions[k] * delta - zeq) / amp)) / w;
            double t = -1;
            assert_int_equal(idm_model_time_to_depth(&m, cases[c].vi, fractions[k] * delta * (1 - 1e-12), &t),
                             IDM_OK);
            /* at f = 1 the depth is flat in t: a 1e-12 depth error moves t by ~1e-6 of t_s */
            rel_close(t, want, fractions[k] < 1 ? 1e-6 : 1e-5, "harmonic time to depth");
        }
        double t;
        assert_int_equal(idm_model_time_to_depth(&m, cases[c].vi, 1.001 * delta, &t), IDM_ERR_ARGUMENT);
        assert_int_equal(idm_model_time_to_depth(&m, cases[c].vi, 0, &t), IDM_OK);
        assert_float_equal(t, 0, 0);
    }
}

/* Semi-implicit Euler, h = 1e-7 tau_z, stop by linear interpolation of v. */
static void brute_force(const idm_model *m, double vi, double *t_s, double *delta)
{
    const double L = m->rho_ratio * m->d, h = 1e-7 * sqrt(L / m->gravity);
    double t = 0, z = 0, v = vi;
    for (long k = 0;; k++) {
        double a = m->gravity - m->a_z * m->gravity * z / L - m->a_v * v * v / L;
        double vn = v + h * a;
        double zn = z + h * vn;
        if (vn <= 0 && k > 0) {
            double f = v / (v - vn);
            *t_s = t + f * h;
            *delta = z + f * (zn - z);
            return;
        }
        t += h;
        z = zn;
        v = vn;
    }
}

static void full_equation_vs_brute_force(void **state)
{
    (void)state;
    const struct { double d, R, vi, az, av; } cases[] = {
        {0.02, 1.0, 1.0, 1.0, 0.8}, {0.03, 2.0, 5.0, 1.0, 0.8}, {0.05, 0.5, 0.2, 1.2, 1.5},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        idm_model m = {cases[c].d, cases[c].R, 9.8, cases[c].az, cases[c].av};
        idm_model_result r;
        assert_int_equal(idm_model_solve(&m, cases[c].vi, &r), IDM_OK);
        double ts, delta;
        brute_force(&m, cases[c].vi, &ts, &delta);
        rel_close(r.t_s, ts, 1e-4, "t_s vs brute force");
        rel_close(r.delta, delta, 1e-4, "delta vs brute force");
        print_message("case %zu: t_s/tau_z = %.6f, delta/d = %.6f (brute force errors %.1e, %.1e)\n", c,
                      r.t_s / idm_model_tau_z(&m), r.delta / m.d, r.t_s / ts - 1, r.delta / delta - 1);
    }
}

static void master_curve_collapse(void **state)
{
    (void)state;
    /* same v_i / V, different d and R: same t_s / tau_z and delta / (R d) */
    idm_model a = idm_model_paper(0.02, 1.0, 9.8), b = idm_model_paper(0.08, 6.0, 9.8);
    double ua = 3.0 * idm_model_velocity_scale(&a), ub = 3.0 * idm_model_velocity_scale(&b);
    idm_model_result ra, rb;
    assert_int_equal(idm_model_solve(&a, ua, &ra), IDM_OK);
    assert_int_equal(idm_model_solve(&b, ub, &rb), IDM_OK);
    rel_close(ra.t_s / idm_model_tau_z(&a), rb.t_s / idm_model_tau_z(&b), 1e-8, "t_s/tau_z collapse");
    rel_close(ra.delta / (a.rho_ratio * a.d), rb.delta / (b.rho_ratio * b.d), 1e-8, "delta/(R d) collapse");
    /* the paper's plateau: t_s/tau_z of order 1.7 at v_i/V > 2 (the model is within 20 %) */
    double p = ra.t_s / idm_model_tau_z(&a);
    assert_true(p > 1.2 && p < 2.2);
}

static void trajectory_samples(void **state)
{
    (void)state;
    idm_model m = {0.03, 1.0, 9.8, 1.0, 0.0};
    const double vi = 1.0, w = sqrt(9.8 / 0.03), zeq = 0.03;
    double t[6] = {0.05, 0.0, 0.01, 0.02, 10.0, 0.005}; /* unsorted, one past the stop */
    double z[6], v[6];
    idm_model_result r, r2;
    assert_int_equal(idm_model_trajectory(&m, vi, t, 6, z, v, &r), IDM_OK);
    assert_int_equal(idm_model_solve(&m, vi, &r2), IDM_OK);
    assert_float_equal(r.t_s, r2.t_s, 1e-15);
    for (int i = 0; i < 6; i++) {
        if (t[i] < r.t_s) {
            double ze = zeq * (1 - cos(w * t[i])) + vi / w * sin(w * t[i]);
            double ve = zeq * w * sin(w * t[i]) + vi * cos(w * t[i]);
            assert_float_equal(z[i], ze, 1e-9);
            assert_float_equal(v[i], ve, 1e-8);
        } else {
            assert_float_equal(z[i], r.delta, 0);
            assert_float_equal(v[i], 0, 0);
        }
    }
    assert_float_equal(z[1], 0, 0);
    assert_float_equal(v[1], vi, 0);
}

static void refused_inputs(void **state)
{
    (void)state;
    idm_model_result r;
    idm_model m = idm_model_paper(0.02, 1.0, 9.8);
    assert_int_equal(idm_model_solve(&m, -1.0, &r), IDM_ERR_ARGUMENT);
    assert_int_equal(idm_model_solve(&m, NAN, &r), IDM_ERR_ARGUMENT);
    m.a_z = 0;
    assert_int_equal(idm_model_solve(&m, 1.0, &r), IDM_ERR_ARGUMENT);
    m = idm_model_paper(0.0, 1.0, 9.8);
    assert_int_equal(idm_model_solve(&m, 1.0, &r), IDM_ERR_ARGUMENT);
    m = idm_model_paper(0.02, 1.0, 9.8);
    m.a_v = -1;
    assert_int_equal(idm_model_solve(&m, 1.0, &r), IDM_ERR_ARGUMENT);
    m.a_v = 0.8;
    double t = -1;
    assert_int_equal(idm_model_trajectory(&m, 1.0, &t, 1, &t, NULL, NULL), IDM_ERR_ARGUMENT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(scales_by_hand),
        cmocka_unit_test(harmonic_oscillator_exact),
        cmocka_unit_test(harmonic_time_to_depth_exact),
        cmocka_unit_test(full_equation_vs_brute_force),
        cmocka_unit_test(master_curve_collapse),
        cmocka_unit_test(trajectory_samples),
        cmocka_unit_test(refused_inputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
