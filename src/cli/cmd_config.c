/* `impactdem config`: the full effective configuration, with units. */
#include <cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char *HELP = "usage: impactdem config [--config F] [--set S.K=V ...]\n"
                          "Prints every parameter with its default or overridden value, unit and meaning,\n"
                          "as an INI file that --config accepts (with --json: as one JSON object).\n" CLI_COMMON_HELP;

int cmd_config(int argc, char **argv)
{
    static const struct option opts[] = {CLI_COMMON_OPTIONS, {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 0) return cli_usage_error("config", argv, HELP);
    }
    if (optind < argc) {
        cli_error("config", "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    idm_params p;
    int rc = cli_load_params(&c, &p);
    if (rc)
        return rc;
    if (!c.json) {
        idm_params_print_ini(&p, stdout);
        return 0;
    }
    /* {"section": {"key": value, ...}, ...}: numbers and booleans as JSON's own, exactly as printed to INI */
    cJSON *o = cJSON_CreateObject(), *sec = NULL;
    const char *section, *key, *current = "";
    char value[64];
    for (int i = 0; o && idm_params_entry(&p, i, &section, &key, value, sizeof value); i++) {
        if (strcmp(section, current) != 0) {
            sec = cJSON_AddObjectToObject(o, section);
            current = section;
        }
        char *end;
        const double v = strtod(value, &end);
        if (strcmp(value, "true") == 0 || strcmp(value, "false") == 0)
            cJSON_AddBoolToObject(sec, key, value[0] == 't');
        else if (end != value && *end == '\0' && isfinite(v))
            cJSON_AddRawToObject(sec, key, value); /* the exact digits (a 64-bit seed is no double) */
        else
            cJSON_AddStringToObject(sec, key, value);
    }
    cJSON *derived = cJSON_AddObjectToObject(o, "derived");
    cJSON_AddNumberToObject(derived, "k_ref", idm_params_k_ref(&p));
    cJSON_AddNumberToObject(derived, "grain_mass", idm_params_grain_mass(&p, p.material.grain_diameter));
    cli_print_json(o);
    return 0;
}
