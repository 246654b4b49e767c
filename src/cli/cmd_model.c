/* `impactdem model`: the paper's eq. (4.2) solved from first contact to the stop. */
#include <cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>

#include "cli.h"
#include "impactdem/analyze.h"
#include "impactdem/model.h"

static const char *HELP =
    "usage: impactdem model [--d D] [--rho-ratio R] [--vi V] [--az A] [--av B] [--samples N] [options]\n"
    "Solves eq. (4.2) of Seguin et al. (EPL 2009),\n"
    "  dv/dt = g - a_z (rho_g g/(rho d)) z - a_v (rho_g/(rho d)) v^2,\n"
    "from z = 0, v = v_i until v = 0; prints the penetration depth delta and the\n"
    "stopping time t_s with the scales tau_z = sqrt(rho d/(rho_g g)), V = sqrt(rho g d/rho_g),\n"
    "and the settling time t_99, when the depth first reaches 0.99 delta (docs/analysis.md).\n"
    "g is integration.gravity and rho_g material.grain_density of the configuration.\n"
    "  --d D                projectile diameter, m (default: impact.diameter)\n"
    "  --rho-ratio R        rho / rho_g (default: impact.density_ratio)\n"
    "  --vi V               impact speed, m/s (default: impact.impact_speed)\n"
    "  --az A               depth-force prefactor a_z (default 1, the paper's)\n"
    "  --av B               velocity-force prefactor a_v (default 0.8, the paper's)\n"
    "  --samples N          also print z(t), v(t) at N times from 0 to 1.2 t_s\n" CLI_COMMON_HELP;

int cmd_model(int argc, char **argv)
{
    enum { O_D = 1, O_R, O_VI, O_AZ, O_AV, O_SAMPLES };
    static const struct option opts[] = {{"d", required_argument, 0, O_D},
                                         {"rho-ratio", required_argument, 0, O_R},
                                         {"vi", required_argument, 0, O_VI},
                                         {"az", required_argument, 0, O_AZ},
                                         {"av", required_argument, 0, O_AV},
                                         {"samples", required_argument, 0, O_SAMPLES},
                                         CLI_COMMON_OPTIONS,
                                         {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    double d = NAN, R = NAN, vi = NAN, az = IDM_MODEL_A_Z_PAPER, av = IDM_MODEL_A_V_PAPER;
    long samples = 0;
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 1) continue;
        switch (opt) {
        case O_D: if (!cli_parse_double("--d", optarg, &d)) return 2; break;
        case O_R: if (!cli_parse_double("--rho-ratio", optarg, &R)) return 2; break;
        case O_VI: if (!cli_parse_double("--vi", optarg, &vi)) return 2; break;
        case O_AZ: if (!cli_parse_double("--az", optarg, &az)) return 2; break;
        case O_AV: if (!cli_parse_double("--av", optarg, &av)) return 2; break;
        case O_SAMPLES: if (!cli_parse_int("--samples", optarg, &samples)) return 2; break;
        default: return cli_usage_error("model", argv, HELP);
        }
    }
    if (optind < argc) {
        cli_error("model", "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    if (samples < 0 || samples > 1000000) {
        cli_error("model", "--samples %ld: must be between 0 and 1000000", samples);
        return 2;
    }
    idm_params p;
    int rc = cli_load_params(&c, &p);
    if (rc)
        return rc;
    if (isnan(d)) d = p.impact.diameter;
    if (isnan(R)) R = p.impact.density_ratio;
    if (isnan(vi)) vi = p.impact.impact_speed;
    if (!(d > 0)) {
        cli_error("model", "--d %g: the projectile diameter must be > 0 (in metres)", d);
        return 2;
    }
    if (!(R > 0)) {
        cli_error("model", "--rho-ratio %g: must be > 0", R);
        return 2;
    }
    if (!(vi >= 0)) {
        cli_error("model", "--vi %g: the impact speed must be >= 0 (downward, m/s)", vi);
        return 2;
    }
    if (!(az > 0) || !(av >= 0)) {
        cli_error("model", "--az %g --av %g: need a_z > 0 and a_v >= 0", az, av);
        return 2;
    }
    const double g = p.integration.gravity, rho_g = p.material.grain_density;
    idm_model m = {.d = d, .rho_ratio = R, .gravity = g, .a_z = az, .a_v = av};
    idm_model_result r;
    idm_status st = idm_model_solve(&m, vi, &r);
    if (st != IDM_OK)
        return cli_report("model", st);
    double t99 = NAN; /* the settling time of docs/analysis.md */
    if ((st = idm_model_time_to_depth(&m, vi, IDM_ANALYSIS_SETTLE_FRACTION * r.delta, &t99)) != IDM_OK)
        return cli_report("model", st);
    double *ts = NULL, *zs = NULL, *vs = NULL;
    if (samples > 0) {
        ts = malloc((size_t)samples * 3 * sizeof *ts);
        if (!ts) {
            cli_error("model", "no memory for %ld samples", samples);
            return 1;
        }
        zs = ts + samples;
        vs = zs + samples;
        for (long i = 0; i < samples; i++)
            ts[i] = samples > 1 ? 1.2 * r.t_s * (double)i / (double)(samples - 1) : 0.0;
        st = idm_model_trajectory(&m, vi, ts, (int)samples, zs, vs, NULL);
        if (st != IDM_OK) {
            free(ts);
            return cli_report("model", st);
        }
    }
    const double tau_z = idm_model_tau_z(&m), V = idm_model_velocity_scale(&m);
    const double h = vi * vi / (2 * g), H = h + r.delta;
    if (c.json) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddNumberToObject(o, "d", d);
        cJSON_AddNumberToObject(o, "rho_ratio", R);
        cJSON_AddNumberToObject(o, "v_i", vi);
        cJSON_AddNumberToObject(o, "a_z", az);
        cJSON_AddNumberToObject(o, "a_v", av);
        cJSON_AddNumberToObject(o, "rho_g", rho_g);
        cJSON_AddNumberToObject(o, "rho", R * rho_g);
        cJSON_AddNumberToObject(o, "g", g);
        cJSON_AddNumberToObject(o, "delta", r.delta);
        cJSON_AddNumberToObject(o, "t_s", r.t_s);
        cJSON_AddNumberToObject(o, "t_99", t99);
        cJSON_AddNumberToObject(o, "tau_z", tau_z);
        if (vi > 0)
            cJSON_AddNumberToObject(o, "tau_v", idm_model_tau_v(&m, vi));
        else
            cJSON_AddNullToObject(o, "tau_v"); /* infinite */
        cJSON_AddNumberToObject(o, "V", V);
        cJSON_AddNumberToObject(o, "v_i_over_V", vi / V);
        cJSON_AddNumberToObject(o, "t_s_over_tau_z", r.t_s / tau_z);
        cJSON_AddNumberToObject(o, "delta_over_d", r.delta / d);
        cJSON_AddNumberToObject(o, "h", h);
        cJSON_AddNumberToObject(o, "H", H);
        cJSON_AddNumberToObject(o, "steps", (double)r.steps);
        if (samples > 0) {
            cJSON *a = cJSON_AddArrayToObject(o, "trajectory");
            for (long i = 0; i < samples; i++) {
                cJSON *row = cJSON_CreateObject();
                cJSON_AddNumberToObject(row, "t", ts[i]);
                cJSON_AddNumberToObject(row, "z", zs[i]);
                cJSON_AddNumberToObject(row, "v", vs[i]);
                cJSON_AddItemToArray(a, row);
            }
        }
        cli_print_json(o);
    } else {
        printf("eq. (4.2): d = %g m, rho/rho_g = %g (rho_g = %g kg/m^3), v_i = %g m/s, g = %g m/s^2, "
               "a_z = %g, a_v = %g\n", d, R, rho_g, vi, g, az, av);
        printf("  penetration depth delta = %.6g m  (delta/d = %.4f)\n", r.delta, r.delta / d);
        printf("  stopping time     t_s   = %.6g s  (t_s/tau_z = %.4f)\n", r.t_s, r.t_s / tau_z);
        printf("  settling time     t_99  = %.6g s  (depth at %g delta; t_99/tau_z = %.4f)\n", t99,
               IDM_ANALYSIS_SETTLE_FRACTION, t99 / tau_z);
        printf("  tau_z = %.6g s, V = %.6g m/s, v_i/V = %.4f\n", tau_z, V, vi / V);
        printf("  fall height h = v_i^2/2g = %.6g m, H = h + delta = %.6g m (H/d = %.4f)\n", h, H, H / d);
        if (samples > 0) {
            printf("\n  t (s)         z (m)         v (m/s)\n");
            for (long i = 0; i < samples; i++)
                printf("  %-13.6g %-13.6g %-13.6g\n", ts[i], zs[i], vs[i]);
        }
    }
    free(ts);
    return 0;
}
