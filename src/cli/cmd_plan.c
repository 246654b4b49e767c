/* `impactdem plan`: what one experiment will take, before running it: its
 * expected depth, the bed a sweep would make for it, the simulated time and
 * the cost, from the same rules the sweep applies (src/run/sweep_plan.c). */
#include <cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>

#include "cli.h"
#include "cli_experiment.h"
#include "core/fail.h"
#include "impactdem/sweep.h"

static const char *HELP =
    "usage: impactdem plan --d D (--rho-ratio R | --density RHO) (--vi V | --drop-height H) [options]\n"
    "What an impact will take before it runs: the expected depth by eq. (2.1) of the paper and by\n"
    "the kappa law this reproduction measured, eq. (4.2)'s stopping time, the bed a sweep (and\n"
    "`impact --bed auto`) makes for it (width, height, grains), the simulated time and the cost at\n"
    "--threads on this project's 2-core machine (docs/sweeps.md). Nothing is run.\n" CLI_EXPERIMENT_HELP
    "  --threads N          threads the run would use (default 1; the cost assumes this many cores)\n"
    "  --config FILE, --set SEC.KEY=VALUE: the engine and bed rules ([bed] width_factor, margin_factor, ...\n"
    "                       as a sweep plan takes them: docs/sweeps.md)\n"
    "  --json               machine-readable output\n"
    "  --help               this text\n";

static void hours(char *out, size_t n, double s)
{
    if (s < 120)
        snprintf(out, n, "%.0f s", s);
    else if (s < 7200)
        snprintf(out, n, "%.1f min", s / 60);
    else
        snprintf(out, n, "%.2f h", s / 3600);
}

int cmd_plan(int argc, char **argv)
{
    static const struct option opts[] = {CLI_EXPERIMENT_OPTIONS, CLI_COMMON_OPTIONS, {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    cli_experiment e;
    cli_experiment_init(&e);
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) {
            fputs(HELP, stdout);
            return 0;
        }
        if (h < 0)
            return 2;
        if (h == 1)
            continue;
        h = cli_experiment_option(&e, "plan", opt, optarg);
        if (h < 0)
            return 2;
        if (h == 0)
            return cli_usage_error("plan", argv, HELP);
    }
    if (optind < argc) {
        cli_error("plan", "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    idm_params p;
    int rc = cli_load_params(&c, &p);
    if (rc)
        return rc;
    if ((rc = cli_experiment_apply(&e, "plan", false, &p)) != 0)
        return rc;
    const int threads = c.threads > 0 ? c.threads : 1;
    idm_sweep_rules rules;
    idm_sweep_rules_default(&rules);
    idm_run_estimate est;
    idm_status st = idm_sweep_estimate_run(&p, &rules, p.impact.diameter, p.impact.density_ratio,
                                           p.impact.impact_speed, threads, &est);
    if (st != IDM_OK)
        return cli_report("plan", st);
    const double d = p.impact.diameter, R = p.impact.density_ratio, g = p.integration.gravity;
    const double V = sqrt(R * g * d), tau_z = sqrt(R * d / g);
    if (c.json) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddNumberToObject(o, "d", d);
        cJSON_AddNumberToObject(o, "rho_ratio", R);
        cJSON_AddNumberToObject(o, "v_i", est.vi);
        cJSON_AddNumberToObject(o, "h", est.h);
        cJSON_AddNumberToObject(o, "v_i_over_V", est.vi / V);
        cJSON_AddNumberToObject(o, "delta_eq21", est.delta_eq21);
        cJSON_AddNumberToObject(o, "delta_kappa", est.delta_kappa);
        cJSON_AddNumberToObject(o, "t_s_eq42", est.t_s_model);
        cJSON_AddNumberToObject(o, "bed_width", est.width);
        cJSON_AddNumberToObject(o, "bed_height", est.height);
        cJSON_AddNumberToObject(o, "grains", est.grains);
        cJSON_AddNumberToObject(o, "sim_time", est.sim_time);
        cJSON_AddNumberToObject(o, "particle_steps", est.run_particle_steps);
        cJSON_AddNumberToObject(o, "bed_particle_steps", est.bed_particle_steps);
        cJSON_AddNumberToObject(o, "threads", threads);
        cJSON_AddNumberToObject(o, "ns_per_particle_step", est.ns_per_particle_step);
        cJSON_AddNumberToObject(o, "friction_mu", idm_params_friction_on(&p) ? p.friction.mu : 0.0);
        cJSON_AddNumberToObject(o, "run_seconds", est.run_seconds);
        cJSON_AddNumberToObject(o, "bed_seconds", est.bed_seconds);
        cli_print_json(o);
        return 0;
    }
    char run_t[32], bed_t[32];
    hours(run_t, sizeof run_t, est.run_seconds);
    hours(bed_t, sizeof bed_t, est.bed_seconds);
    printf("impact: d = %g mm, rho/rho_g = %g, v_i = %.4g m/s (fall height %.4g m), v_i/V = %.3g\n", 1e3 * d, R, est.vi,
           est.h, est.vi / V);
    printf("expected depth: delta = %.4g mm (eq. (2.1), the paper's A = 0.92, alpha = 0.31, beta = 0.74)\n"
           "                delta = %.4g mm (with the grain scale, kappa = %.3g: docs/results.md)\n",
           1e3 * est.delta_eq21, 1e3 * est.delta_kappa, IDM_SWEEP_KAPPA_KAPPA);
    printf("stopping time:  t_s = %.4g ms (eq. (4.2), a_z = 1, a_v = 0.8), tau_z = %.4g ms\n", 1e3 * est.t_s_model,
           1e3 * tau_z);
    printf("bed:            %.1f x %.1f mm, %d grains (width %g d; depth %g d below the deeper estimate)\n",
           1e3 * est.width, 1e3 * est.height, est.grains, rules.width_factor, rules.margin_factor);
    if (idm_params_friction_on(&p))
        printf("friction:       mu = %g (wall %g, projectile %g): the depths above are frictionless estimates and a\n"
               "                frictional impact stops shallower (docs/friction/), so the bed is on the safe side\n",
               p.friction.mu, idm_params_mu_wall(&p), idm_params_mu_projectile(&p));
    printf("simulated time: %.4g s (%.3g steps of %g s)\n", est.sim_time, ceil(est.sim_time / p.integration.dt),
           p.integration.dt);
    printf("cost:           the run %.3g particle-steps, ~%s; preparing its bed ~%s (at %.2g ns per particle-step\n"
           "                on %d thread%s of this project's 2-core machine; yours may differ)\n",
           est.run_particle_steps, run_t, bed_t, est.ns_per_particle_step, threads, threads == 1 ? "" : "s");
    return 0;
}
