/* The contact law through the engine, against numbers worked out by hand:
 *  - e_n at 1 m/s: the paper's 0.9 (gamma = 0.065 kg/s, m_g = 1.32 mg);
 *  - 1 - e_n ~ v^{-1/5} (Schafer et al. 1996): log-log slope -0.2;
 *  - contact time 3.21 (m_eff/k)^{2/5} v^{-1/5} (Hertz, gamma = 0);
 *  - gamma = 0: kinetic energy returns to its initial value, momentum is
 *    conserved to round-off throughout;
 *  - e_n and t_c against the contact ODE solved by RK4 in this file. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "impactdem/collide.h"
#include "impactdem/contact.h"

static void pure_law_values(void **state)
{
    (void)state;
    /* k xi^1.5 + gamma rate: 2e9 * (1e-6)^1.5 + 0.065 * 0.5 = 2 + 0.0325 */
    assert_float_equal(idm_contact_force(2e9, 0.065, 1e-6, 0.5, false), 2.0325, 1e-12);
    /* pulling end of contact: 2e9 * 1e-12^1.5 - 0.065 = -0.065 + 2e-9 */
    assert_true(idm_contact_force(2e9, 0.065, 1e-12, -1.0, false) < 0);
    assert_float_equal(idm_contact_force(2e9, 0.065, 1e-12, -1.0, true), 0.0, 0.0);
    /* Hertz scaling: equal grains of d_g give k_ref; a wall gives sqrt(2 R/ (R/2)) = 2x for r = d_g/2 */
    double dg = 1e-3, rref = dg / 4;
    assert_float_equal(idm_pair_stiffness(2e9, rref, IDM_STIFFNESS_HERTZ, dg / 2, dg / 2), 2e9, 1e-3);
    assert_float_equal(idm_pair_stiffness(2e9, rref, IDM_STIFFNESS_HERTZ, dg / 2, INFINITY), 2e9 * sqrt(2.0), 1e-3);
    assert_float_equal(idm_pair_stiffness(2e9, rref, IDM_STIFFNESS_CONSTANT, dg / 2, INFINITY), 2e9, 0);
}

static void reference_stiffness_and_mass(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    /* (2/3) * 69e9 * sqrt(2e-3) = 2.0572e9, the paper's "2e9" */
    assert_float_equal(idm_params_k_ref(&p), 2.0 / 3.0 * 69e9 * sqrt(2e-3), 1.0);
    /* slab: 2520 * pi/4 * 1e-6 * (2/3) 1e-3 = 1.3195e-6 kg = sphere mass pi/6 d^3 rho */
    assert_float_equal(idm_params_grain_mass(&p, 1e-3), 2520 * M_PI / 6 * 1e-9, 1e-15);
    p.mass.model = IDM_MASS_SPHERE;
    assert_float_equal(idm_params_body_mass(&p, 30e-3, 2520), 2520 * M_PI / 6 * 27e-6, 1e-12);
}

static void restitution_at_one_metre_per_second(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    idm_collision c;
    assert_int_equal(idm_collide(&p, 1.0, 1e-3, 1e-3, &c), IDM_OK);
    assert_true(c.e_n > 0.885 && c.e_n < 0.905);
}

static void restitution_power_law(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    /* least-squares slope of log(1-e) against log(v) over 0.1 .. 3 m/s */
    const int n = 8;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; i++) {
        double v = 0.1 * pow(30.0, (double)i / (n - 1));
        idm_collision c;
        assert_int_equal(idm_collide(&p, v, 1e-3, 1e-3, &c), IDM_OK);
        double lx = log(v), ly = log(1.0 - c.e_n);
        sx += lx; sy += ly; sxx += lx * lx; sxy += lx * ly;
    }
    double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    print_message("1 - e_n slope = %.4f\n", slope);
    assert_true(fabs(slope + 0.2) < 0.03);
}

static void hertz_contact_time(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.contact.gamma = 0.0;
    const double k = idm_params_k_ref(&p), m_eff = 0.5 * 2520 * M_PI / 6 * 1e-9;
    for (double v = 0.1; v < 4.0; v *= 3.0) {
        idm_collision c;
        assert_int_equal(idm_collide(&p, v, 1e-3, 1e-3, &c), IDM_OK);
        double expect = 3.21 * pow(m_eff / k, 0.4) * pow(v, -0.2);
        assert_true(fabs(c.t_c / expect - 1.0) < 0.05);
    }
}

/* Velocity Verlet is second order: the energy error through a Hertz contact
 * falls as dt^2 (6e-4 at dt = 1e-7 s = t_c/20, measured). Conservation to
 * 1e-6 is asserted at dt = 2e-9 s (t_c/1000; at 1e-8 the phase of the contact start between steps still leaves up to 5e-6), and the convergence order in between. */
static void elastic_energy_and_momentum(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.contact.gamma = 0.0;
    p.integration.dt = 2e-9;
    idm_collision c;
    assert_int_equal(idm_collide(&p, 1.0, 1e-3, 1e-3, &c), IDM_OK);
    assert_true(fabs(c.energy_ratio - 1.0) < 1e-6);
    assert_true(c.momentum_drift < 1e-13);
    /* unequal grains: momentum still to round-off */
    assert_int_equal(idm_collide(&p, 2.0, 0.8e-3, 1.2e-3, &c), IDM_OK);
    assert_true(c.momentum_drift < 1e-13);
    assert_true(fabs(c.energy_ratio - 1.0) < 1e-6);
}

static void verlet_energy_error_is_second_order(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.contact.gamma = 0.0;
    idm_collision a, b;
    p.integration.dt = 1e-7;
    assert_int_equal(idm_collide(&p, 1.0, 1e-3, 1e-3, &a), IDM_OK);
    p.integration.dt = 5e-8;
    assert_int_equal(idm_collide(&p, 1.0, 1e-3, 1e-3, &b), IDM_OK);
    double ratio = fabs(a.energy_ratio - 1.0) / fabs(b.energy_ratio - 1.0);
    print_message("energy error %.3g at dt = 1e-7, %.3g at 5e-8 (ratio %.2f, 4 for second order)\n",
                  a.energy_ratio - 1, b.energy_ratio - 1, ratio);
    assert_true(fabs(a.energy_ratio - 1.0) < 2e-3);
    assert_true(ratio > 3.0 && ratio < 6.0);
}

/* The two-grain dashpot contact solved on its own, with no engine code: the
 * overlap xi obeys m_eff xi'' = -k xi^{3/2} - gamma xi' from xi = 0 at the
 * speed v until it returns to 0 (the damping may pull at the end, as in the
 * engine). Classical RK4 with t_c/40000 steps (its own error < 1e-10 here);
 * the speed at the crossing by linear interpolation in the last step. */
static double dashpot_accel(double k, double gamma, double m_eff, double xi, double rate)
{
    return (-k * pow(fmax(xi, 0.0), 1.5) - gamma * rate) / m_eff;
}

static void exact_dashpot_contact(double k, double gamma, double m_eff, double v, double *e_n, double *t_c)
{
    const double h = 3.21 * pow(m_eff / k, 0.4) * pow(v, -0.2) / 40000.0;
    double x = 0.0, u = v, t = 0.0;
    for (;;) {
        /* classical RK4 on (xi, xi'): stages k_i = (u_i, a_i) */
        double u1 = u, a1 = dashpot_accel(k, gamma, m_eff, x, u1);
        double u2 = u + 0.5 * h * a1, a2 = dashpot_accel(k, gamma, m_eff, x + 0.5 * h * u1, u2);
        double u3 = u + 0.5 * h * a2, a3 = dashpot_accel(k, gamma, m_eff, x + 0.5 * h * u2, u3);
        double u4 = u + h * a3, a4 = dashpot_accel(k, gamma, m_eff, x + h * u3, u4);
        double xn = x + h / 6.0 * (u1 + 2.0 * u2 + 2.0 * u3 + u4);
        double un = u + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        if (xn < 0.0 && t > 0.0) {
            double s = x / (x - xn);
            *e_n = -(u + s * (un - u)) / v;
            *t_c = t + s * h;
            return;
        }
        x = xn, u = un, t += h;
    }
}

/* The engine's e_n and t_c converge to the exact contact: at dt = 2e-9 s the
 * dashpot's jump at the contact's start and end (0 to gamma v) is resolved to
 * gamma dt / m_eff = 2e-4 of the speed each, so within 5e-4 (measured:
 * 1.7e-4 and 3e-5 at 1 and 3 m/s). A 1 % error in gamma moves e_n by 1e-3. At
 * the run's dt = 1e-7 s the same comparison gives -0.37 % at 1 m/s and
 * +0.45 % at 3 m/s (docs/model.md). */
static void restitution_against_the_exact_contact(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.integration.dt = 2e-9;
    const double m_eff = 0.5 * idm_params_grain_mass(&p, 1e-3);
    const double speeds[] = {1.0, 3.0};
    for (int i = 0; i < 2; i++) {
        double e_exact, t_exact;
        exact_dashpot_contact(idm_params_k_ref(&p), p.contact.gamma, m_eff, speeds[i], &e_exact, &t_exact);
        idm_collision c;
        assert_int_equal(idm_collide(&p, speeds[i], 1e-3, 1e-3, &c), IDM_OK);
        print_message("v = %g m/s: e_n %.6f (exact %.6f), t_c %.6g s (exact %.6g)\n", speeds[i], c.e_n, e_exact,
                      c.t_c, t_exact);
        assert_true(fabs(c.e_n / e_exact - 1.0) < 5e-4);
        assert_true(fabs(c.t_c / t_exact - 1.0) < 5e-4);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(pure_law_values),
        cmocka_unit_test(reference_stiffness_and_mass),
        cmocka_unit_test(restitution_at_one_metre_per_second),
        cmocka_unit_test(restitution_power_law),
        cmocka_unit_test(hertz_contact_time),
        cmocka_unit_test(elastic_energy_and_momentum),
        cmocka_unit_test(verlet_energy_error_is_second_order),
        cmocka_unit_test(restitution_against_the_exact_contact),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
