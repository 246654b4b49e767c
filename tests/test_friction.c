/* Friction and rotation against numbers worked out apart from the engine
 * (docs/model.md, "Friction"):
 *
 * - the tangential law by itself, on hand-worked numbers: the spring and
 *   dashpot sticking, Luding's reset on a slip, the mirror symmetry that
 *   makes the two sides of a pair agree bit for bit;
 * - oblique collisions (grain on the floor, two grains; disc and sphere
 *   inertia) in gross sliding: the tangential impulse is mu times the
 *   normal one and the slip after follows rigid-body theory,
 *   e_t = -1 + mu (1 + e_n) (1 + 1/kappa) / tan(theta), whose zero is the
 *   sliding threshold tan(theta) = 3 mu (1 + e_n) for a disc and
 *   3.5 mu (1 + e_n) for a sphere; below it the impulse ratio stays under
 *   mu; and the kinetic energy with rotation never grows, at any angle
 *   from 0 to 89 degrees, with or without spin; elastic collisions
 *   through the stick-slip regime against the continuum Hertz-Mindlin
 *   law integrated by GSL (Maw, Barber & Fawcett's problem); a sticking collision at
 *   the default time step within 4 % of its converged tangential
 *   restitution;
 * - a grain on an incline (gravity tilted): it rolls without slipping at
 *   a = g sin(theta) / (1 + kappa) while tan(theta) <= mu (1 + kappa) /
 *   kappa, and slides at a = g (sin(theta) - mu cos(theta)) beyond;
 * - a cloud of frictional grains colliding for 10^5 steps without gravity,
 *   away from the walls, through many rebuilds: linear and angular momentum
 *   (spins included) conserved to round-off, the kinetic energy at every
 *   contact-free instant no higher than at the one before, the two copies
 *   of each contact's history equal, and the run the same bits on 1 and 2
 *   threads. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include "core/lanes_scalar.h"
#include "core/lane_laws.h"
#include "core/neighbour.h"
#include "impactdem/collide.h"
#include "impactdem/contact.h"
#include "impactdem/world.h"
#include "util/rng.h"

/* ---- the law by itself (width 1) ---- */

static void law_sticks_and_slides_as_worked_by_hand(void **st)
{
    (void)st;
    /* ka = 2 N/m, eta = 0.5 kg/s, mu = 0.3, dt = 0.1 s, slip 1 m/s, history 0.2 m:
     * moved = 0.2 + 1 x 0.1 = 0.3, g = ka moved + eta slip = 0.6 + 0.5 = 1.1 */
    double next;
    for (int luding = 0; luding < 2; luding++) {
        double g = idm__tangential_law(true, 2.0, 0.5, 0.3, 0.1, 1.0, 10.0, 0.2, luding, &next);
        assert_true(fabs(g - 1.1) < 1e-15 && fabs(next - 0.3) < 1e-15); /* 1.1 < mu |F_n| = 3: sticks */
        /* |F_n| = 2: slides at the limit 0.6; the spring alone, 0.6, is
         * inside it and keeps its history; Luding's rule puts it where
         * spring and dashpot give the limit, (0.6 - 0.5) / 2 = 0.05 */
        g = idm__tangential_law(true, 2.0, 0.5, 0.3, 0.1, 1.0, 2.0, 0.2, luding, &next);
        assert_true(fabs(g - 0.6) < 1e-15 && fabs(next - (luding ? 0.05 : 0.3)) < 1e-15);
        /* |F_n| = 1: the limit 0.3 is passed by the spring alone, held at
         * 0.3 / 2 = 0.15; Luding's (0.3 - 0.5) / 2 = -0.1, against the slip */
        g = idm__tangential_law(true, 2.0, 0.5, 0.3, 0.1, 1.0, 1.0, 0.2, luding, &next);
        assert_true(fabs(g - 0.3) < 1e-15 && fabs(next - (luding ? -0.1 : 0.15)) < 1e-15);
        /* an attracting normal force limits by its magnitude */
        g = idm__tangential_law(true, 2.0, 0.5, 0.3, 0.1, 1.0, -2.0, 0.2, luding, &next);
        assert_true(fabs(g - 0.6) < 1e-15);
        /* a slip against the history: moved = 0.2 - 0.4 = -0.2, g = -0.4 - 2 = -2.4, limit 3 */
        g = idm__tangential_law(true, 2.0, 0.5, 0.3, 0.1, -4.0, 10.0, 0.2, luding, &next);
        assert_true(fabs(g + 2.4) < 1e-15 && fabs(next + 0.2) < 1e-15);
        /* ... and faster: moved = -0.3, g = -0.6 - 2.5 = -3.1 slides at -3; the
         * spring, -0.6, is inside; Luding's history (-3 + 2.5) / 2 = -0.25 */
        g = idm__tangential_law(true, 2.0, 0.5, 0.3, 0.1, -5.0, 10.0, 0.2, luding, &next);
        assert_true(fabs(g + 3.0) < 1e-15 && fabs(next - (luding ? -0.25 : -0.3)) < 1e-15);
    }
    /* the mirror: (slip, history) -> -(slip, history) gives exact negatives */
    idm_rng rng;
    idm_rng_seed(&rng, 5);
    for (int q = 0; q < 20000; q++) {
        const bool luding = q & 1;
        const double ka = idm_rng_range(&rng, 1, 1e6), eta = idm_rng_range(&rng, 0, 1), mu = idm_rng_range(&rng, 0, 1);
        const double slip = idm_rng_range(&rng, -1, 1), fn = idm_rng_range(&rng, -1, 10);
        const double xi = idm_rng_range(&rng, -1e-5, 1e-5);
        double n1, n2;
        const double g1 = idm__tangential_law(true, ka, eta, mu, 1e-7, slip, fn, xi, luding, &n1);
        const double g2 = idm__tangential_law(true, ka, eta, mu, 1e-7, -slip, fn, -xi, luding, &n2);
        assert_true(g1 == -g2 && n1 == -n2);
        /* sticks (the spring and dashpot as they are) or slides (at the limit) */
        const double unlimited = fma(ka, fma(slip, 1e-7, xi), eta * slip), limit = mu * fabs(fn);
        assert_true(g1 == unlimited ? fabs(g1) <= limit : fabs(fabs(g1) - limit) <= 1e-15 * limit);
        /* the held spring never passes the limit */
        assert_true(luding || g1 == unlimited || fabs(ka * n1) <= limit * (1 + 1e-15));
    }
    /* a lane that does not touch forgets */
    const double g = idm__tangential_law(false, 2.0, 0.5, 0.3, 0.1, 1.0, 10.0, 0.2, false, &next);
    assert_true(g == 0.0 && next == 0.0);
}

/* ---- oblique collisions ---- */

static idm_params frictional(double mu, idm_inertia_model inertia, bool clamp)
{
    idm_params p;
    idm_params_default(&p);
    p.friction.mu = mu;
    p.rotation.inertia = inertia;
    p.contact.clamp_attraction = clamp;
    return p;
}

static idm_oblique_result collide(const idm_params *p, double v_n, double v_t, double omega, bool wall)
{
    idm_oblique_result r;
    const idm_status st = idm_collide_oblique(p, &(idm_oblique){.v_n = v_n, .v_t = v_t, .omega1 = omega, .wall = wall}, &r);
    if (st != IDM_OK)
        print_message("%s\n", idm_last_error());
    assert_int_equal(st, IDM_OK);
    return r;
}

/* Gross sliding: the impulse ratio is mu (the normal force clamped at 0, so
 * that |F_n| and F_n integrate alike), e_t the rigid-body value; below the
 * threshold the ratio stays under mu. */
static void sliding_follows_rigid_body_theory(void **st)
{
    (void)st;
    const double mu = 0.3;
    const idm_inertia_model models[2] = {IDM_INERTIA_DISC, IDM_INERTIA_SPHERE};
    for (int m = 0; m < 2; m++)
        for (int wall = 0; wall < 2; wall++) {
            const idm_params p = frictional(mu, models[m], true);
            const double kappa = idm_params_inertia_factor(&p);
            const double e_n = collide(&p, 1.0, 0.0, 0.0, wall).e_n;
            const double threshold = mu * (1 + e_n) * (1 + 1 / kappa); /* tan(theta) */
            const double factors[] = {1.05, 1.5, 3.0, 10.0};
            /* between grains at 3 x and beyond the line of centres turns by 1-3 % during the contact: no
             * longer the rigid problem (e_t 1 % off at 3 x) */
            for (size_t q = 0; q < sizeof factors / sizeof *factors - (wall ? 0 : 2); q++) {
                const double tan_theta = factors[q] * threshold;
                const idm_oblique_result r = collide(&p, 1.0, tan_theta, 0.0, wall);
                /* with this collision's e_n: between grains the line of centres
                 * turns by ~v_t t_c / (R_1 + R_2) during the contact, which moves
                 * e_n by up to 2 % at 10 x the threshold, and e_t by a few 1e-3 */
                const double e_t = -1 + mu * (1 + r.e_n) * (1 + 1 / kappa) / tan_theta;
                print_message("%s, %s: tan(theta) = %.3f x %.4f: impulse ratio %.12f, e_t %.6f (rigid %.6f), e_n %.6f\n",
                              m ? "sphere" : "disc", wall ? "floor" : "grains", factors[q], threshold,
                              r.impulse_ratio, r.e_t, e_t, r.e_n);
                assert_true(fabs(r.impulse_ratio - mu) < 1e-9);
                if (wall) /* the normal law does not feel the tangential one */
                    assert_true(fabs(r.e_n - e_n) < 1e-12);
                assert_true(fabs(r.e_t - e_t) < (wall ? 1e-3 : 1e-2));
                if (!wall) { /* linear and angular momentum (spins included) through the contact */
                    if (!(r.momentum_drift < 1e-13 && r.angular_drift < 1e-11))
                        print_message("  drifts %.3g %.3g\n", r.momentum_drift, r.angular_drift);
                    assert_true(r.momentum_drift < 1e-13 && r.angular_drift < 1e-11);
                }
            }
            /* well below the threshold the contact does not slide throughout */
            const idm_oblique_result r = collide(&p, 1.0, 0.6 * threshold, 0.0, wall);
            print_message("  0.6 x threshold: impulse ratio %.6f\n", r.impulse_ratio);
            assert_true(r.impulse_ratio < 0.97 * mu);
            /* at a step 100 times smaller too: the first steps, where the
             * dashpot alone passes the small normal force's limit, slide
             * the right way (Luding's reset, which sets the history against
             * the slip there, gives 0.2959 between discs, 0.2984 on the floor) */
            idm_params fine = p;
            fine.integration.dt = p.integration.dt / 100;
            const idm_oblique_result rf = collide(&fine, 1.0, 1.5 * threshold, 0.0, wall);
            print_message("  1.5 x threshold at dt / 100: impulse ratio %.15f\n", rf.impulse_ratio);
            assert_true(fabs(rf.impulse_ratio - mu) < 1e-9);
        }
}

/* The kinetic energy with rotation after a collision never exceeds the one
 * before: every impact angle from 0 to 89 degrees, two grains and a grain
 * on the floor, without spin and with a spin that meets the slip or runs
 * ahead of it, both spring models, the normal force unclamped. */
static void energy_never_grows_at_any_angle(void **st)
{
    (void)st;
    double worst = 0.0;
    for (int model = 0; model < 2; model++) {
        idm_params p = frictional(0.5, IDM_INERTIA_AUTO, false);
        if (model == 1) {
            p.friction.model = IDM_FRICTION_LINEAR_HISTORY;
            p.friction.kt = 2e6; /* N/m: a contact period like Mindlin's at 1 m/s */
        }
        for (int wall = 0; wall < 2; wall++)
            for (int spin = -1; spin <= 1; spin++)
                for (int deg = 0; deg < 90; deg++) {
                    const double th = deg * M_PI / 180, v = 1.0;
                    const idm_oblique_result r = collide(&p, v * cos(th), v * sin(th), spin * 2000.0, wall);
                    if (r.energy_ratio > worst)
                        worst = r.energy_ratio;
                    if (!(r.energy_ratio <= 1.0))
                        print_message("%s, %s, spin %d, %d deg: energy ratio %.17g\n",
                                      idm_friction_model_name(p.friction.model), wall ? "floor" : "grains", spin, deg,
                                      r.energy_ratio);
                    assert_true(r.energy_ratio <= 1.0);
                }
    }
    print_message("largest energy ratio over 2 x 2 x 3 x 90 collisions: %.6f\n", worst);
}

/* A sticking oblique collision (tan(theta) = 0.1 and 0.05, well below the
 * sliding threshold, between grains and on the floor): the tangential
 * restitution at the default time step against the same collision at a
 * step 100 times smaller, where the law has converged (the brute-force
 * reference). A new contact's history grown from the moment the surfaces
 * met (friction.interpolate_start, the default) stays within 5 % of it; a
 * whole first step, LAMMPS's rule, is 15-19 % off (docs/model.md) and
 * must be at least twice as far. */
static void sticking_contact_converges_in_dt(void **st)
{
    (void)st;
    for (int wall = 0; wall < 2; wall++)
        for (int a = 0; a < 2; a++) {
            const double v_t = a ? 0.05 : 0.1;
            idm_params p = frictional(0.3, IDM_INERTIA_DISC, false);
            const double dt = p.integration.dt;
            p.integration.dt = dt / 100;
            const double reference = collide(&p, 1.0, v_t, 0.0, wall).e_t;
            p.integration.dt = dt;
            const double interpolated = collide(&p, 1.0, v_t, 0.0, wall).e_t;
            p.friction.interpolate_start = false;
            const double whole_step = collide(&p, 1.0, v_t, 0.0, wall).e_t;
            const double err = fabs(interpolated / reference - 1), err_whole = fabs(whole_step / reference - 1);
            print_message("%s, v_t/v_n = %.2f: e_t %.5f at dt/100, %.5f (%.1f %%) interpolated, %.5f (%.1f %%) a whole "
                          "step\n", wall ? "floor" : "grains", v_t, reference, interpolated, 100 * err, whole_step,
                          100 * err_whole);
            assert_true(err < 0.05);
            assert_true(err_whole > 2 * err);
        }
}

/* Against LAMMPS: two d_g discs, LAMMPS's `pair granular ... tangential
 * mindlin` (the line compare.sh writes), `fix nve/sphere disc`, placed to
 * touch mid-step, and impactdem with LAMMPS's rules; e_n and e_t taken as
 * collide takes them (bench/lammps/two_discs.sh printed LAMMPS's numbers,
 * Debian's 2022 build). Sticking (v_t/v_n = 0.1) the codes differ by the
 * slip's lever arms alone, R - xi/2 here and R in LAMMPS (docs/model.md),
 * 7.5-8.1e-4 in e_t at every step (with LAMMPS's levers impactdem meets
 * LAMMPS to 2.6e-6 at 5 ns); in gross sliding (v_t/v_n = 2) the rules'
 * differences go with the step, so the finest step is compared. */
static void agrees_with_lammps_two_discs(void **st)
{
    (void)st;
    static const struct {
        double v_t, dt, e_n, e_t, tol_n, tol_t;
    } lammps[] = {
        {0.1, 1e-7, 0.888880294, -0.635372424, 1e-5, 1e-3},
        {0.1, 2.5e-8, 0.892083214, -0.569814070, 1e-5, 1e-3},
        {0.1, 5e-9, 0.893114389, -0.549923967, 1e-5, 1e-3},
        {2.0, 5e-9, 0.892167030, -0.159492956, 1e-4, 1e-4},
    };
    for (size_t k = 0; k < sizeof lammps / sizeof *lammps; k++) {
        idm_params p = frictional(0.3, IDM_INERTIA_DISC, false);
        p.friction.interpolate_start = false;
        p.friction.reset_with_dashpot = true;
        p.integration.dt = lammps[k].dt;
        const idm_oblique_result r = collide(&p, 1.0, lammps[k].v_t, 0.0, false);
        print_message("v_t/v_n = %.1f, dt = %g: e_n %.9f (LAMMPS %.9f), e_t %.9f (LAMMPS %.9f)\n", lammps[k].v_t,
                      lammps[k].dt, r.e_n, lammps[k].e_n, r.e_t, lammps[k].e_t);
        assert_true(fabs(r.e_n - lammps[k].e_n) < lammps[k].tol_n);
        assert_true(fabs(r.e_t - lammps[k].e_t) < lammps[k].tol_t);
    }
}

/* ---- the stick-slip regime against the continuum law ---- */

/* An elastic oblique impact (gamma = eta_t = 0) written as the continuum
 * law the engine discretises, integrated by GSL's rk8pd to 1e-12: the
 * normal overlap xi_n and approach rate u, the spring's history xi_t and
 * the contact point's slip s,
 *   du/dt = -k xi_n^(3/2) / m_n,
 *   ds/dt = -F_t / m_t,  1/m_t = sum over bodies of 1/m + a^2/I, a = R - xi_n/2,
 *   F_t = k_a xi_t,  k_a = (k_t/k_n) k sqrt(xi_n),  |xi_t| <= L = mu (k_n/k_t) xi_n,
 *   dxi_t/dt = s, except on the limit while the slip pushes past it
 *   (sign(xi_t) s > dL/dt), where the history rides it: sigma dL/dt.
 * Maw, Barber & Fawcett's problem, here for discs; the engine's law in
 * the limit dt -> 0 is this one. */
typedef struct continuum {
    double k, ct, mu, m_n, m, inertia, r, wall;
} continuum;

static int continuum_rhs(double t, const double y[], double f[], void *params)
{
    (void)t;
    const continuum *c = params;
    const double xn = y[0] > 0 ? y[0] : 0.0, u = y[1], xt = y[2], slip = y[3];
    const double a = c->r - 0.5 * xn, bodies = c->wall ? 1.0 : 2.0;
    const double inv_mt = bodies * (1.0 / c->m + a * a / c->inertia);
    const double limit = c->mu / c->ct * xn, limit_rate = c->mu / c->ct * u;
    const double sigma = xt >= 0 ? 1.0 : -1.0;
    const double held = fabs(xt) < limit ? xt : sigma * limit;
    const double ft = c->ct * c->k * sqrt(xn) * held;
    f[0] = u;
    f[1] = -c->k * xn * sqrt(xn) / c->m_n;
    f[2] = (fabs(xt) >= limit && sigma * slip > limit_rate) ? sigma * limit_rate : slip;
    f[3] = -ft * inv_mt;
    return GSL_SUCCESS;
}

/* e_t = -s_after / s_before of the continuum law, the contact's end found
 * by bisection on the driver's steps */
static double continuum_e_t(const continuum *c, double v_n, double v_t)
{
    gsl_odeiv2_system sys = {continuum_rhs, NULL, 4, (void *)c};
    gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-12, 1e-13, 1e-13);
    double y[4] = {0, v_n, 0, v_t}, t = 0, next[4];
    const double h = 1e-9;
    for (;;) { /* steps of h until the surfaces part */
        double t1 = t;
        memcpy(next, y, sizeof next);
        assert_int_equal(gsl_odeiv2_driver_apply(d, &t1, t + h, next), GSL_SUCCESS);
        if (next[0] < 0)
            break;
        memcpy(y, next, sizeof y);
        t = t1;
        assert_true(t < 1e-4);
    }
    double lo = 0, hi = h; /* the parting in (t, t + h), by bisection from the state at t */
    for (int it = 0; it < 50; it++) {
        const double mid = 0.5 * (lo + hi);
        double tm = t;
        memcpy(next, y, sizeof next);
        gsl_odeiv2_driver_reset(d);
        assert_int_equal(gsl_odeiv2_driver_apply(d, &tm, t + mid, next), GSL_SUCCESS);
        if (next[0] < 0)
            hi = mid;
        else
            lo = mid;
    }
    gsl_odeiv2_driver_free(d);
    return -next[3] / v_t;
}

/* The engine at dt = 1 ns against the continuum law: elastic discs on the
 * floor and against each other, from deep in the stick regime to near the
 * sliding threshold (tan(theta) = 3 mu (1 + e_n) = 1.8 for discs on the
 * floor): e_t within 2e-3 (the engine's remaining first-order terms and
 * the turn of the line of centres between grains, ~2e-4). */
static void stick_slip_matches_the_continuum_law(void **st)
{
    (void)st;
    const double mu = 0.3, ratios[] = {0.05, 0.1, 0.3, 0.6, 1.2};
    for (int wall = 0; wall < 2; wall++)
        for (size_t q = 0; q < sizeof ratios / sizeof *ratios; q++) {
            idm_params p = frictional(mu, IDM_INERTIA_DISC, false);
            p.contact.gamma = 0.0;
            p.friction.damping_ratio = 0.0;
            p.integration.dt = 1e-9;
            const double d = p.material.grain_diameter, m = idm_params_grain_mass(&p, d), r = 0.5 * d;
            const continuum c = {.k = idm_params_k_ref(&p) * (wall ? sqrt(2.0) : 1.0), /* R_eff = R, R/2; R_ref = R/2 */
                                 .ct = idm_params_kt(&p) / idm_params_kn(&p), .mu = mu,
                                 .m_n = wall ? m : 0.5 * m, .m = m, .inertia = 0.5 * m * r * r, .r = r,
                                 .wall = wall};
            const double v_t = ratios[q], want = continuum_e_t(&c, 1.0, v_t);
            const idm_oblique_result got = collide(&p, 1.0, v_t, 0.0, wall);
            print_message("%s, tan(theta) = %.2f: e_t %.5f (continuum %.5f), e_n %.6f\n", wall ? "floor" : "grains",
                          v_t, got.e_t, want, got.e_n);
            assert_true(fabs(got.e_t - want) < 2e-3);
        }
}

/* ---- a grain on an incline ---- */

/* The grain's mean acceleration along the incline and its slip v + R w at
 * the end, gravity g tilted by theta, starting at rest on the floor. */
static void incline(const idm_params *p0, double theta, double *accel, double *slip_ratio)
{
    idm_params p = *p0;
    const double g = 9.8;
    p.integration.gravity = g * cos(theta);
    p.integration.threads = 1;
    idm_world *w;
    assert_int_equal(idm_world_create(&w, &p, 0.1, 0.1, 1), IDM_OK);
    w->gravity_x = g * sin(theta); /* the incline descends towards -x */
    const double r = 0.5e-3;
    assert_int_equal(idm_world_add_grain(w, 0.05, r, 0, 0, r, 0), IDM_OK);
    /* settle into the floor and start, then measure over 15 ms */
    assert_int_equal(idm_world_advance(w, 50000), IDM_OK);
    idm_world_sync(w);
    const double t1 = w->time, v1 = w->vx[0];
    assert_int_equal(idm_world_advance(w, 150000), IDM_OK);
    idm_world_sync(w);
    *accel = -(w->vx[0] - v1) / (w->time - t1);
    *slip_ratio = (w->vx[0] + r * w->omega[0]) / w->vx[0]; /* the contact point's speed / the centre's */
    assert_true(fabs(w->y[0] - r) < 1e-8); /* on the floor */
    idm_world_destroy(w);
}

static void incline_rolls_below_the_threshold_and_slides_above(void **st)
{
    (void)st;
    const double mu = 0.3, g = 9.8;
    const idm_inertia_model models[2] = {IDM_INERTIA_DISC, IDM_INERTIA_SPHERE};
    for (int m = 0; m < 2; m++) {
        const idm_params p = frictional(mu, models[m], false);
        const double kappa = idm_params_inertia_factor(&p), tan_c = mu * (1 + kappa) / kappa;
        const double factors[] = {0.5, 0.95, 1.05, 2.0};
        for (size_t q = 0; q < sizeof factors / sizeof *factors; q++) {
            const double th = atan(factors[q] * tan_c);
            const bool rolls = factors[q] < 1;
            const double expect = rolls ? g * sin(th) / (1 + kappa) : g * (sin(th) - mu * cos(th));
            double a, slip;
            incline(&p, th, &a, &slip);
            print_message("%s: tan(theta) = %.2f x %.3f: a = %.6f m/s^2, expected %.6f (%s), slip/speed %.2e\n",
                          m ? "sphere" : "disc", factors[q], tan_c, a, expect, rolls ? "rolls" : "slides", slip);
            assert_true(fabs(a / expect - 1) < 1e-3);
            if (rolls)
                assert_true(fabs(slip) < 1e-3);
            else
                assert_true(fabs(slip) > 0.05);
        }
    }
}

/* ---- a cloud of colliding grains ---- */

typedef struct cloud {
    int n;
    double *x, *y, *vx, *vy, *omega;
    double p_drift, l_drift; /* largest |P - P0| / sum m|v|, |L - L0| / sum |l| over the run */
    double ke_first, ke_last;
    int quiet_samples, collisions_seen;
    uint64_t rebuilds;
} cloud;

/* Each touching pair's two copies of its history are equal (owner
 * computes: each side advances its own with mirrored inputs). */
static int check_history_copies(const idm_world *w)
{
    const idm__neighbour *nb = w->nb;
    int pairs = 0;
    for (int i = 0; i < w->n; i++) {
        const uint32_t s = (uint32_t)i / IDM__LANES, l = (uint32_t)i % IDM__LANES;
        for (uint32_t row = nb->slice_row[s]; row < nb->slice_row[s] + nb->deg[i]; row++) {
            const size_t c = (size_t)row * IDM__LANES + l;
            const uint32_t j = idm__rec_grain(nb->ell_rec[c]);
            if ((int)j == i || nb->hist.slot[c] == 0.0)
                continue;
            const uint32_t sj = j / IDM__LANES, lj = j % IDM__LANES;
            bool found = false;
            for (uint32_t rj = nb->slice_row[sj]; rj < nb->slice_row[sj] + nb->deg[j]; rj++) {
                const size_t cj = (size_t)rj * IDM__LANES + lj;
                if (idm__rec_grain(nb->ell_rec[cj]) == (uint32_t)i) {
                    assert_memory_equal(&nb->hist.slot[cj], &nb->hist.slot[c], sizeof(double));
                    if (nb->hist.rolling)
                        assert_true(nb->hist.slot_roll[cj] == -nb->hist.slot_roll[c]);
                    found = true;
                }
            }
            assert_true(found);
            pairs++;
        }
    }
    return pairs;
}

enum { N = 60 };

/* three rings of grains about the centre of a large box, falling in on it, spinning */
static idm_world *make_cloud(int threads, double mu_roll)
{
    idm_params p = frictional(0.5, IDM_INERTIA_AUTO, false);
    p.friction.mu_roll = mu_roll;
    p.integration.gravity = 0.0;
    p.integration.threads = threads;
    const double box = 0.3, c = 0.5 * box, dg = 1e-3;
    idm_world *w;
    assert_int_equal(idm_world_create(&w, &p, box, box, N), IDM_OK);
    idm_rng rng;
    idm_rng_seed(&rng, 11);
    /* three rings about the centre, falling in on it, spinning */
    for (int i = 0; i < N; i++) {
        const int ring = i / 20;
        const double a = 2 * M_PI * (i % 20) / 20 + 0.1 * ring, rad = (5.0 + 1.5 * ring) * dg;
        const double r = 0.5 * dg * idm_rng_range(&rng, 0.8, 1.2);
        const double speed = 0.6 + idm_rng_range(&rng, -0.2, 0.2), side = idm_rng_range(&rng, -0.3, 0.3);
        const double x = c + rad * cos(a), y = c + rad * sin(a);
        const double vx = -speed * cos(a) - side * sin(a), vy = -speed * sin(a) + side * cos(a);
        assert_int_equal(idm_world_add_grain(w, x, y, vx, vy, r, (uint32_t)i), IDM_OK);
        assert_int_equal(idm_world_set_grain_spin(w, i, 0.0, idm_rng_range(&rng, -2000, 2000)), IDM_OK);
    }
    return w;
}

static cloud run_cloud(int threads, double mu_roll)
{
    idm_world *w = make_cloud(threads, mu_roll);
    const double box = 0.3, c = 0.5 * box, dg = 1e-3;
    cloud o = {.n = N};
    double m[N], inertia[N];
    for (int i = 0; i < N; i++) {
        m[i] = 1.0 / w->inv_m[i];
        inertia[i] = 1.0 / w->inv_inertia[i];
    }
    double p0x = 0, p0y = 0, l0 = 0, p_scale = 0, l_scale = 0;
    for (int i = 0; i < N; i++) {
        p0x += m[i] * w->vx[i];
        p0y += m[i] * w->vy[i];
        l0 += m[i] * ((w->x[i] - c) * w->vy[i] - (w->y[i] - c) * w->vx[i]) + inertia[i] * w->omega[i];
        p_scale += m[i] * hypot(w->vx[i], w->vy[i]);
        l_scale += m[i] * hypot(w->x[i] - c, w->y[i] - c) * hypot(w->vx[i], w->vy[i]) + inertia[i] * fabs(w->omega[i]);
    }
    double ke_quiet = INFINITY;
    bool touched_since = false;
    for (int s = 0; s < 1000; s++) {
        assert_int_equal(idm_world_advance(w, 100), IDM_OK);
        idm_world_sync(w);
        /* masses and inertias by grain (the world re-sorts): from inv_m, inv_inertia at the same index */
        double px = 0, py = 0, l = 0;
        for (int i = 0; i < N; i++) {
            const double mi = 1.0 / w->inv_m[i], ii = 1.0 / w->inv_inertia[i];
            px += mi * w->vx[i];
            py += mi * w->vy[i];
            l += mi * ((w->x[i] - c) * w->vy[i] - (w->y[i] - c) * w->vx[i]) + ii * w->omega[i];
        }
        o.p_drift = fmax(o.p_drift, hypot(px - p0x, py - p0y) / p_scale);
        o.l_drift = fmax(o.l_drift, fabs(l - l0) / l_scale);
        long contacts;
        double mean, most;
        idm_world_contact_stats(w, &contacts, &mean, &most);
        const double ke = idm_world_kinetic_energy(w);
        if (s == 0)
            o.ke_first = ke;
        if (contacts == 0) {
            /* no higher, to the round-off of the sum (and of a contact of a step or two, ~1e-16) */
            if (!(ke <= ke_quiet * (1 + 1e-13)))
                print_message("step %llu: kinetic energy %.17g after %.17g\n", (unsigned long long)w->step, ke,
                              ke_quiet);
            assert_true(ke <= ke_quiet * (1 + 1e-13));
            o.collisions_seen += touched_since && ke < ke_quiet;
            ke_quiet = ke;
            o.quiet_samples++;
            touched_since = false;
        } else {
            touched_since = true;
        }
        if (s % 100 == 99)
            check_history_copies(w);
        for (int i = 0; i < N; i++) /* away from the walls */
            if (!(w->x[i] > 5 * dg && w->x[i] < box - 5 * dg && w->y[i] > 5 * dg && w->y[i] < box - 5 * dg))
                print_message("step %llu: grain %u at %g %g, v %g %g, omega %g\n", (unsigned long long)w->step,
                              w->id[i], w->x[i], w->y[i], w->vx[i], w->vy[i], w->omega[i]);
        for (int i = 0; i < N; i++)
            assert_true(w->x[i] > 5 * dg && w->x[i] < box - 5 * dg && w->y[i] > 5 * dg && w->y[i] < box - 5 * dg);
    }
    o.ke_last = idm_world_kinetic_energy(w);
    o.rebuilds = w->rebuilds;
    /* by id, for the thread comparison */
    o.x = malloc(N * sizeof(double)), o.y = malloc(N * sizeof(double)), o.vx = malloc(N * sizeof(double));
    o.vy = malloc(N * sizeof(double)), o.omega = malloc(N * sizeof(double));
    for (int i = 0; i < N; i++) {
        const uint32_t id = w->id[i];
        o.x[id] = w->x[i], o.y[id] = w->y[i], o.vx[id] = w->vx[i], o.vy[id] = w->vy[i], o.omega[id] = w->omega[i];
    }
    idm_world_destroy(w);
    return o;
}

static void cloud_conserves_momentum_and_never_gains_energy(void **st)
{
    (void)st;
    for (int roll = 0; roll < 2; roll++) {
        cloud a = run_cloud(1, roll ? 0.1 : 0.0), b = run_cloud(2, roll ? 0.1 : 0.0);
        print_message("cloud%s: %llu rebuilds, momentum drift %.2e, angular %.2e, kinetic energy %.4g -> %.4g J, "
                      "%d contact-free samples, %d with collisions between\n", roll ? " (rolling resistance)" : "",
                      (unsigned long long)a.rebuilds, a.p_drift, a.l_drift, a.ke_first, a.ke_last, a.quiet_samples,
                      a.collisions_seen);
        /* round-off: positions of ~0.15 m move by 1e-17 m a step; the same cloud at mu = 1e-12 drifts 6.7e-12 */
        assert_true(a.p_drift < 1e-14 && a.l_drift < 3e-11);
        assert_true(a.ke_last < 0.9 * a.ke_first); /* friction and damping worked */
        assert_true(a.collisions_seen >= 2 && a.rebuilds >= 10);
        assert_memory_equal(a.x, b.x, (size_t)a.n * sizeof(double));
        assert_memory_equal(a.y, b.y, (size_t)a.n * sizeof(double));
        assert_memory_equal(a.vx, b.vx, (size_t)a.n * sizeof(double));
        assert_memory_equal(a.vy, b.vy, (size_t)a.n * sizeof(double));
        assert_memory_equal(a.omega, b.omega, (size_t)a.n * sizeof(double));
        cloud *cs[2] = {&a, &b};
        for (int k = 0; k < 2; k++) {
            free(cs[k]->x), free(cs[k]->y), free(cs[k]->vx), free(cs[k]->vy), free(cs[k]->omega);
        }
    }
}

/* A sync between calls (which closes the kick for the caller) changes no
 * bit of a frictional run: 2000 steps in one call, and in calls of 100,
 * 7 and 1 with a sync after each. */
static void sync_changes_no_bit(void **st)
{
    (void)st;
    idm_world *ref = make_cloud(1, 0.1);
    assert_int_equal(idm_world_advance(ref, 2000), IDM_OK);
    idm_world_sync(ref);
    const int calls[3] = {100, 7, 1};
    for (int k = 0; k < 3; k++) {
        idm_world *w = make_cloud(1, 0.1);
        for (int s = 0; s < 2000;) {
            const int m = s + calls[k] > 2000 ? 2000 - s : calls[k];
            assert_int_equal(idm_world_advance(w, (uint64_t)m), IDM_OK);
            idm_world_sync(w);
            s += m;
        }
        assert_memory_equal(w->x, ref->x, N * sizeof(double));
        assert_memory_equal(w->vx, ref->vx, N * sizeof(double));
        assert_memory_equal(w->vy, ref->vy, N * sizeof(double));
        assert_memory_equal(w->omega, ref->omega, N * sizeof(double));
        assert_memory_equal(w->theta, ref->theta, N * sizeof(double));
        idm_world_destroy(w);
    }
    idm_world_destroy(ref);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(law_sticks_and_slides_as_worked_by_hand),
        cmocka_unit_test(sliding_follows_rigid_body_theory),
        cmocka_unit_test(energy_never_grows_at_any_angle),
        cmocka_unit_test(sticking_contact_converges_in_dt),
        cmocka_unit_test(agrees_with_lammps_two_discs),
        cmocka_unit_test(stick_slip_matches_the_continuum_law),
        cmocka_unit_test(incline_rolls_below_the_threshold_and_slides_above),
        cmocka_unit_test(cloud_conserves_momentum_and_never_gains_energy),
        cmocka_unit_test(sync_changes_no_bit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
