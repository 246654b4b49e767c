/* `impactdem collide`: a two-grain head-on collision with the configured law. */
#include <cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>

#include "cli.h"
#include "impactdem/collide.h"

static const char *HELP =
    "usage: impactdem collide --vn V [--d1 D] [--d2 D] [options]\n"
    "Two grains collide head-on at relative normal speed V (m/s), gravity off.\n"
    "Prints the restitution coefficient e_n and the contact time t_c (s).\n"
    "  --vn V               relative normal speed at contact, m/s (required)\n"
    "  --d1 D, --d2 D       grain diameters, m (default: material.grain_diameter)\n" CLI_COMMON_HELP;

int cmd_collide(int argc, char **argv)
{
    static const struct option opts[] = {{"vn", required_argument, 0, 'v'}, {"d1", required_argument, 0, '1'},
                                         {"d2", required_argument, 0, '2'}, CLI_COMMON_OPTIONS, {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    double vn = NAN, d1 = 0, d2 = 0;
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 1) continue;
        switch (opt) {
        case 'v': if (!cli_parse_double("--vn", optarg, &vn)) return 2; break;
        case '1': if (!cli_parse_double("--d1", optarg, &d1)) return 2; break;
        case '2': if (!cli_parse_double("--d2", optarg, &d2)) return 2; break;
        default: return cli_usage_error("collide", argv, HELP);
        }
    }
    if (optind < argc) {
        cli_error("collide", "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    if (isnan(vn)) {
        cli_error("collide", "--vn is required");
        fputs(HELP, stderr);
        return 2;
    }
    if (!(vn > 0) || d1 < 0 || d2 < 0) {
        cli_error("collide", "--vn must be > 0 and diameters > 0");
        return 2;
    }
    idm_params p;
    int rc = cli_load_params(&c, &p);
    if (rc)
        return rc;
    if (d1 == 0) d1 = p.material.grain_diameter;
    if (d2 == 0) d2 = p.material.grain_diameter;
    idm_collision r;
    idm_status st = idm_collide(&p, vn, d1, d2, &r);
    if (st == IDM_ERR_UNSTABLE || st == IDM_ERR_ESCAPED) {
        /* two grains and the arguments: nothing but the arguments can be the cause */
        cli_error("collide", "--vn %g m/s cannot be integrated with these parameters: %s", vn, idm_last_error());
        return 2;
    }
    if (st != IDM_OK)
        return cli_report("collide", st);
    if (c.json) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddNumberToObject(o, "v_n", vn);
        cJSON_AddNumberToObject(o, "e_n", r.e_n);
        cJSON_AddNumberToObject(o, "t_c", r.t_c);
        cJSON_AddNumberToObject(o, "max_overlap", r.max_overlap);
        cJSON_AddNumberToObject(o, "energy_ratio", r.energy_ratio);
        cJSON_AddNumberToObject(o, "k_ref", idm_params_k_ref(&p));
        cJSON_AddNumberToObject(o, "gamma", p.contact.gamma);
        cJSON_AddNumberToObject(o, "dt", p.integration.dt);
        cJSON_AddStringToObject(o, "mass_model", idm_mass_model_name(p.mass.model));
        cJSON_AddStringToObject(o, "stiffness", idm_stiffness_model_name(p.contact.stiffness));
        cJSON_AddNumberToObject(o, "grain_mass_1", idm_params_grain_mass(&p, d1));
        cli_print_json(o);
    } else {
        printf("two-grain collision at v_n = %g m/s (d1 = %g m, d2 = %g m, mass model %s, stiffness %s)\n", vn, d1,
               d2, idm_mass_model_name(p.mass.model), idm_stiffness_model_name(p.contact.stiffness));
        printf("  restitution e_n   = %.6f\n", r.e_n);
        printf("  contact time t_c  = %.6g s\n", r.t_c);
        printf("  largest overlap   = %.6g m\n", r.max_overlap);
        printf("  energy after/before = %.6f\n", r.energy_ratio);
    }
    return 0;
}
