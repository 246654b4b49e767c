/* `impactdem config`: the full effective configuration, with units. */
#include <getopt.h>

#include "cli.h"

static const char *HELP = "usage: impactdem config [--config F] [--set S.K=V ...]\n"
                          "Prints every parameter with its default or overridden value, unit and meaning,\n"
                          "as an INI file that --config accepts.\n" CLI_COMMON_HELP;

int cmd_config(int argc, char **argv)
{
    static const struct option opts[] = {CLI_COMMON_OPTIONS, {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h != 1) return 2;
    }
    if (optind < argc) {
        fprintf(stderr, "impactdem config: error: unexpected argument '%s'\n", argv[optind]);
        return 2;
    }
    idm_params p;
    int rc = cli_load_params(&c, &p);
    if (rc)
        return rc;
    idm_params_print_ini(&p, stdout);
    return 0;
}
