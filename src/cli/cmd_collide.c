/* `impactdem collide`: two grains (or a grain and the floor) collide with the
 * configured law, head-on or obliquely, with spin and friction. */
#include <cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "cli.h"
#include "impactdem/collide.h"

static const char *HELP =
    "usage: impactdem collide --vn V [--vt U] [--omega W] [--omega2 W2] [--mu M] [--wall] [--d1 D] [--d2 D] [options]\n"
    "Two grains (or, with --wall, a grain and the floor) collide, gravity off: the relative velocity of\n"
    "grain 1's centre is V along the contact normal and U along the tangent. Prints the restitution e_n,\n"
    "the tangential restitution of the contact point e_t, the ratio of the centres' tangential velocities\n"
    "after/before, the spins after, the ratio of the tangential to the normal impulse and the contact time.\n"
    "  --vn V               relative normal speed at contact, m/s (required)\n"
    "  --vt U               relative tangential speed of the centres, m/s (default 0)\n"
    "  --omega W            grain 1's spin before, rad/s counter-clockwise (default 0)\n"
    "  --omega2 W2          grain 2's spin before (default 0)\n"
    "  --mu M               friction coefficient of the contact: sets friction.mu (and so mu_wall,\n"
    "                       unless set apart)\n"
    "  --wall               grain 1 against the floor\n"
    "  --d1 D, --d2 D       grain diameters, m (default: material.grain_diameter)\n" CLI_COMMON_HELP;

int cmd_collide(int argc, char **argv)
{
    enum { OPT_VT = 1, OPT_OMEGA, OPT_OMEGA2, OPT_MU, OPT_WALL };
    static const struct option opts[] = {{"vn", required_argument, 0, 'v'},      {"vt", required_argument, 0, OPT_VT},
                                         {"omega", required_argument, 0, OPT_OMEGA},
                                         {"omega2", required_argument, 0, OPT_OMEGA2},
                                         {"mu", required_argument, 0, OPT_MU},    {"wall", no_argument, 0, OPT_WALL},
                                         {"d1", required_argument, 0, '1'},      {"d2", required_argument, 0, '2'},
                                         CLI_COMMON_OPTIONS,                     {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    idm_oblique o = {.v_n = NAN};
    double mu = NAN;
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 1) continue;
        switch (opt) {
        case 'v': if (!cli_parse_double("--vn", optarg, &o.v_n)) return 2; break;
        case OPT_VT: if (!cli_parse_double("--vt", optarg, &o.v_t)) return 2; break;
        case OPT_OMEGA: if (!cli_parse_double("--omega", optarg, &o.omega1)) return 2; break;
        case OPT_OMEGA2: if (!cli_parse_double("--omega2", optarg, &o.omega2)) return 2; break;
        case OPT_MU: if (!cli_parse_double("--mu", optarg, &mu)) return 2; break;
        case OPT_WALL: o.wall = true; break;
        case '1': if (!cli_parse_double("--d1", optarg, &o.d1)) return 2; break;
        case '2': if (!cli_parse_double("--d2", optarg, &o.d2)) return 2; break;
        default: return cli_usage_error("collide", argv, HELP);
        }
    }
    if (optind < argc) {
        cli_error("collide", "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    if (isnan(o.v_n)) {
        cli_error("collide", "--vn is required");
        fputs(HELP, stderr);
        return 2;
    }
    if (!(o.v_n > 0) || o.d1 < 0 || o.d2 < 0) {
        cli_error("collide", "--vn must be > 0 and diameters > 0");
        return 2;
    }
    if (!isnan(mu) && !(mu >= 0 && mu <= 10)) {
        cli_error("collide", "--mu must be in [0, 10] (got %g)", mu);
        return 2;
    }
    idm_params p;
    int rc = cli_load_params(&c, &p);
    if (rc)
        return rc;
    if (!isnan(mu))
        p.friction.mu = mu;
    if (o.d1 == 0) o.d1 = p.material.grain_diameter;
    if (o.d2 == 0) o.d2 = p.material.grain_diameter;
    if (idm_params_validate(&p) != IDM_OK)
        return cli_report("collide", IDM_ERR_CONFIG);
    idm_oblique_result r;
    idm_status st = idm_collide_oblique(&p, &o, &r);
    if (st == IDM_ERR_UNSTABLE || st == IDM_ERR_ESCAPED) {
        /* two grains and the arguments: nothing but the arguments can be the cause */
        cli_error("collide", "--vn %g m/s cannot be integrated with these parameters: %s", o.v_n, idm_last_error());
        return 2;
    }
    if (st != IDM_OK)
        return cli_report("collide", st);
    const double mu_c = o.wall ? idm_params_mu_wall(&p) : p.friction.mu;
    if (c.json) {
        cJSON *j = cJSON_CreateObject();
        cJSON_AddNumberToObject(j, "v_n", o.v_n);
        cJSON_AddNumberToObject(j, "v_t", o.v_t);
        cJSON_AddNumberToObject(j, "omega_before", o.omega1);
        cJSON_AddNumberToObject(j, "omega2_before", o.wall ? 0.0 : o.omega2);
        cJSON_AddBoolToObject(j, "wall", o.wall);
        cJSON_AddNumberToObject(j, "mu", mu_c);
        cJSON_AddNumberToObject(j, "e_n", r.e_n);
        cJSON_AddNumberToObject(j, "e_t", r.e_t);
        cJSON_AddNumberToObject(j, "vt_ratio", r.vt_ratio);
        cJSON_AddNumberToObject(j, "omega_after", r.omega1);
        cJSON_AddNumberToObject(j, "omega2_after", r.omega2);
        cJSON_AddNumberToObject(j, "impulse_ratio", r.impulse_ratio);
        cJSON_AddNumberToObject(j, "t_c", r.t_c);
        cJSON_AddNumberToObject(j, "max_overlap", r.max_overlap);
        cJSON_AddNumberToObject(j, "energy_ratio", r.energy_ratio);
        cJSON_AddNumberToObject(j, "k_ref", idm_params_k_ref(&p));
        cJSON_AddNumberToObject(j, "kt", idm_params_kt(&p));
        cJSON_AddNumberToObject(j, "gamma", p.contact.gamma);
        cJSON_AddNumberToObject(j, "dt", p.integration.dt);
        cJSON_AddStringToObject(j, "mass_model", idm_mass_model_name(p.mass.model));
        cJSON_AddNumberToObject(j, "inertia_factor", idm_params_inertia_factor(&p));
        cJSON_AddStringToObject(j, "stiffness", idm_stiffness_model_name(p.contact.stiffness));
        cJSON_AddStringToObject(j, "friction_model", idm_friction_model_name(p.friction.model));
        cJSON_AddNumberToObject(j, "grain_mass_1", idm_params_grain_mass(&p, o.d1));
        cli_print_json(j);
    } else {
        printf("%s collision at v_n = %g m/s, v_t = %g m/s, omega = %g rad/s (d1 = %g m%s, mu = %g, mass model %s, "
               "I = %g m R^2)\n", o.wall ? "grain-floor" : "two-grain", o.v_n, o.v_t, o.omega1, o.d1,
               o.wall ? "" : ", grain 2 as set", mu_c, idm_mass_model_name(p.mass.model), idm_params_inertia_factor(&p));
        printf("  restitution e_n          = %.6f\n", r.e_n);
        if (o.v_t != 0 || o.omega1 != 0 || o.omega2 != 0) {
            printf("  tangential e_t           = %.6f (contact point)\n", r.e_t);
            printf("  tangential v after/before = %.6f (centres)\n", r.vt_ratio);
            printf("  impulse J_t / J_n        = %.6f\n", r.impulse_ratio);
        }
        printf("  spin after               = %.6g rad/s%s\n", r.omega1, o.wall ? "" : " (grain 1)");
        if (!o.wall)
            printf("  spin after, grain 2      = %.6g rad/s\n", r.omega2);
        printf("  contact time t_c         = %.6g s\n", r.t_c);
        printf("  largest overlap          = %.6g m\n", r.max_overlap);
        printf("  energy after/before      = %.6f (with rotation)\n", r.energy_ratio);
    }
    return 0;
}
