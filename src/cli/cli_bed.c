/* Shared by the commands that read a bed file (inspect, export, render). */
#include <stdio.h>

#include "cli.h"
#include "impactdem/bed.h"

int cli_load_bed(const char *command, const char *path, idm_bed *bed)
{
    idm_status st = idm_bed_load(bed, path);
    if (st == IDM_OK)
        return 0;
    return cli_report_input(command, st);
}

int cli_bed_arguments(const char *command, const cli_common *c, int argc, char **argv, int first,
                      const char **path, const char *help)
{
    if (c->config || c->nsets > 0) {
        cli_error(command, "--config and --set do not apply: a bed file carries its own parameters");
        return 2;
    }
    if (first >= argc) {
        cli_error(command, "a bed file (BED.h5) is required");
        fputs(help, stderr);
        return 2;
    }
    if (first + 1 < argc) {
        cli_error(command, "unexpected argument '%s'", argv[first + 1]);
        return 2;
    }
    *path = argv[first];
    return 0;
}
