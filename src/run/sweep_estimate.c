/* What a sweep's run will take: the depth it will reach (eq. (2.1) and the
 * kappa law), the bed it needs, its simulated time and particle-steps
 * (sweep.h, docs/sweeps.md). */
#include "impactdem/sweep.h"

#include <math.h>
#include <string.h>

#include "core/fail.h"
#include "impactdem/model.h"
#include "impactdem/prepare.h"
#include "run/sweep_internal.h"

/* ----------------------------------------------------------- estimates */

/* delta = d c ((h + delta)/d)^alpha by fixed-point iteration from delta = d
 * (a contraction for alpha < 1) */
static double solve_depth_law(double d, double c, double alpha, double vi, double gravity)
{
    const double h = vi * vi / (2.0 * gravity);
    double delta = d;
    for (int it = 0; it < 10000; it++) {
        double next = d * c * pow((h + delta) / d, alpha);
        if (fabs(next - delta) <= 1e-13 * next) {
            delta = next;
            break;
        }
        delta = next;
    }
    return delta;
}

double idm_sweep_depth_estimate(double d, double rho_ratio, double vi, double gravity)
{
    if (!(d > 0) || !(rho_ratio > 0) || !(vi >= 0) || !(gravity > 0) || !isfinite(d + rho_ratio + vi + gravity))
        return NAN;
    return solve_depth_law(d, IDM_SWEEP_EQ21_A * pow(rho_ratio, IDM_SWEEP_EQ21_BETA), IDM_SWEEP_EQ21_ALPHA, vi, gravity);
}

double idm_sweep_depth_estimate_kappa(double d, double d_over_dg, double rho_ratio, double vi, double gravity)
{
    if (!(d > 0) || !(d_over_dg > 0) || !(rho_ratio > 0) || !(vi >= 0) || !(gravity > 0) ||
        !isfinite(d + d_over_dg + rho_ratio + vi + gravity))
        return NAN;
    const double c = IDM_SWEEP_KAPPA_A * pow(rho_ratio, IDM_SWEEP_KAPPA_BETA) * pow(d_over_dg, IDM_SWEEP_KAPPA_KAPPA);
    return solve_depth_law(d, c, IDM_SWEEP_KAPPA_ALPHA, vi, gravity);
}

double idm_sweep_effective_ratio(const idm_params *p, double d, double rho_ratio)
{
    const double dg = p->material.grain_diameter, rho_g = p->material.grain_density;
    double areal = idm_params_body_mass(p, d, rho_ratio * rho_g) / (d * d);
    double areal_g = idm_params_grain_mass(p, dg) / (dg * dg);
    return areal / areal_g;
}

/* Simulated time of one run: the model's stop plus the hold of the stop
 * rule, at least 2.5 tau_z, at most impact.max_time. */
double idm__sweep_sim_time(const idm_params *p, double d, double r_eff, double vi)
{
    const double g = p->integration.gravity;
    if (!(g > 0))
        return p->impact.max_time;
    double t = 2.5 * sqrt(r_eff * d / g);
    idm_model m = idm_model_paper(d, r_eff, g);
    idm_model_result res;
    if (idm_model_solve(&m, vi, &res) == IDM_OK && isfinite(res.t_s))
        t = fmax(t, res.t_s + p->impact.stop_hold);
    return fmin(t, p->impact.max_time);
}

/* Bed preparation: measured ~3.2e5 steps for a 14.5 mm bed; the fall and
 * the settling times grow like the square root of the height. Rough. */
double idm__sweep_bed_prep_steps(double height)
{
    return 3.2e5 * sqrt(fmax(height, 1e-3) / 0.0145);
}

void idm_sweep_plan_cost(const idm_sweep_plan *plan, double *run_steps, double *bed_steps)
{
    double r = 0, b = 0;
    for (int i = 0; i < plan->n_runs; i++)
        r += plan->runs[i].cost;
    for (int i = 0; i < plan->n_beds; i++)
        b += plan->beds[i].cost;
    if (run_steps)
        *run_steps = r;
    if (bed_steps)
        *bed_steps = b;
}

double idm_sweep_run_weight(const idm_sweep_plan *plan, int k)
{
    const double mu = plan->runs[k].mu;
    const bool friction = isnan(mu) ? idm_params_friction_on(&plan->params) : mu > 0;
    return friction ? idm_sweep_friction_cost(2) : 1.0;
}

double idm_sweep_bed_weight(const idm_sweep_plan *plan, int k)
{
    const idm_sweep_bed *b = &plan->beds[k];
    const bool friction = isnan(b->mu) ? !plan->rules.frictionless_beds && idm_params_friction_on(&plan->params)
                                       : b->mu > 0;
    return friction ? idm_sweep_friction_cost(2) : 1.0;
}

void idm_sweep_plan_cost_weighted(const idm_sweep_plan *plan, double *run_steps, double *bed_steps)
{
    double r = 0, b = 0;
    for (int i = 0; i < plan->n_runs; i++)
        r += plan->runs[i].cost * idm_sweep_run_weight(plan, i);
    for (int i = 0; i < plan->n_beds; i++)
        b += plan->beds[i].cost * idm_sweep_bed_weight(plan, i);
    if (run_steps)
        *run_steps = r;
    if (bed_steps)
        *bed_steps = b;
}

void idm_sweep_run_bed(const idm_params *p, const idm_sweep_rules *rules, double d, double rho_ratio, double vi,
                       double *width, double *need, double *delta_estimate)
{
    const double g = p->integration.gravity, T = p->impact.max_time;
    const double r_eff = idm_sweep_effective_ratio(p, d, rho_ratio);
    double delta = fmax(idm_sweep_depth_estimate(d, r_eff, vi, g),
                        idm_sweep_depth_estimate_kappa(d, d / p->material.grain_diameter, r_eff, vi, g));
    const double reach = vi * T + 0.5 * g * T * T; /* free fall from v_i for impact.max_time */
    if (!isfinite(delta) || delta > reach)
        delta = reach;
    *width = floor(fmax(rules->width_factor * d, rules->min_width) * 1e4 + 0.5) / 1e4; /* 0.1 mm */
    *need = fmax(delta + rules->margin_factor * d, rules->min_height_factor * d);
    if (delta_estimate)
        *delta_estimate = delta;
}

double idm_sweep_ns_per_particle_step(int threads)
{
    static const double one = 6.5, two = 3.9;
    if (threads <= 1)
        return one;
    return one / (1.0 + (threads - 1) * (one / two - 1.0));
}

double idm_sweep_friction_cost(int threads)
{
    return threads <= 1 ? 1.87 : 1.65;
}

idm_status idm_sweep_estimate_run(const idm_params *p, const idm_sweep_rules *rules, double d, double rho_ratio,
                                  double vi, int threads, idm_run_estimate *out)
{
    memset(out, 0, sizeof *out);
    const double g = p->integration.gravity;
    if (!(d > 0) || !(rho_ratio > 0) || !(vi >= 0) || !(g > 0) || !isfinite(d + rho_ratio + vi))
        return idm_fail(IDM_ERR_ARGUMENT, "estimate: d = %g m, rho/rho_g = %g, v_i = %g m/s, g = %g out of range", d,
                        rho_ratio, vi, g);
    const double r_eff = idm_sweep_effective_ratio(p, d, rho_ratio);
    out->vi = vi;
    out->h = vi * vi / (2 * g);
    out->delta_eq21 = idm_sweep_depth_estimate(d, r_eff, vi, g);
    out->delta_kappa = idm_sweep_depth_estimate_kappa(d, d / p->material.grain_diameter, r_eff, vi, g);
    double need;
    idm_sweep_run_bed(p, rules, d, rho_ratio, vi, &out->width, &need, &out->delta_estimate);
    out->height = idm_sweep_bed_height(need);
    out->grains = idm_prepare_grains_for_height(p, out->width, out->height, IDM_SWEEP_PACKING);
    const idm_model m = idm_model_paper(d, r_eff, g);
    idm_model_result res;
    out->t_s_model = idm_model_solve(&m, vi, &res) == IDM_OK ? res.t_s : NAN;
    out->sim_time = idm__sweep_sim_time(p, d, r_eff, vi);
    out->run_particle_steps = (double)out->grains * ceil(out->sim_time / p->integration.dt);
    out->bed_particle_steps = (double)out->grains * idm__sweep_bed_prep_steps(out->height);
    out->ns_per_particle_step = idm_sweep_ns_per_particle_step(threads);
    if (idm_params_friction_on(p))
        out->ns_per_particle_step *= idm_sweep_friction_cost(threads);
    out->run_seconds = out->run_particle_steps * out->ns_per_particle_step * 1e-9;
    out->bed_seconds = out->bed_particle_steps * out->ns_per_particle_step * 1e-9;
    return IDM_OK;
}

double idm_sweep_bed_height(double need)
{
    return ceil(need * 2000.0 - 1e-6) / 2000.0; /* up to 0.5 mm */
}
