/* `impactdem import`: a LAMMPS data file (atom_style sphere, 2D) as a bed
 * file, so that a packing made elsewhere can be impacted. */
#include <cJSON.h>
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_output.h"
#include "impactdem/bed.h"

static const char *HELP =
    "usage: impactdem import --lammps FILE.data --out BED.h5 [--ignore-density] [--config FILE] [--set S.K=V]\n"
    "Reads a LAMMPS data file of atom_style sphere in 2D (id type diameter density x y z; Velocities\n"
    "optional) as a bed file. What the file does not hold, the mass model and the material (and the\n"
    "contact law, for the overlap check), comes from --config/--set (the defaults otherwise) and is\n"
    "recorded in the bed's provenance; the grains' sizes must lie within bed.diameter_min..diameter_max\n"
    "of material.grain_diameter. `impactdem export BED --lammps F` then `import --lammps F` gives the\n"
    "same bed bit for bit. A file that is not such a bed is refused (FILE:LINE: why), exit 2, and\n"
    "nothing is written.\n"
    "  --lammps FILE        the data file (required)\n"
    "  --out BED.h5         the bed file to write (required)\n"
    "  --ignore-density     masses from the mass model even where the file's densities give others\n"
    "  --config FILE        INI file of parameters (see `impactdem config`)\n"
    "  --set SEC.KEY=VALUE  override one parameter (repeatable)\n"
    "  --json               machine-readable output on stdout\n"
    "  --quiet              no output on success\n"
    "  --help               this text\n";

int cmd_import(int argc, char **argv)
{
    enum { OPT_LAMMPS = 1300, OPT_OUT, OPT_IGNORE_DENSITY };
    static const struct option opts[] = {{"lammps", required_argument, 0, OPT_LAMMPS},
                                         {"out", required_argument, 0, OPT_OUT},
                                         {"ignore-density", no_argument, 0, OPT_IGNORE_DENSITY},
                                         CLI_COMMON_OPTIONS,
                                         {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    const char *in = NULL, *out = NULL;
    bool ignore_density = false;
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 1) continue;
        switch (opt) {
        case OPT_LAMMPS: in = optarg; break;
        case OPT_OUT: out = optarg; break;
        case OPT_IGNORE_DENSITY: ignore_density = true; break;
        default: return cli_usage_error("import", argv, HELP);
        }
    }
    if (optind < argc) {
        cli_error("import", "unexpected argument '%s'", argv[optind]);
        return 2;
    }
    if (!in || !out) {
        cli_error("import", "--lammps FILE and --out BED.h5 are required");
        fputs(HELP, stderr);
        return 2;
    }
    const idm__input_ref inputs[] = {{"--lammps", in}, {"--config", c.config}, {NULL, NULL}};
    if (!cli_output_ok("import", "--out", out, false, inputs))
        return 2;
    idm_params p;
    int rc = cli_load_params(&c, &p);
    if (rc)
        return rc;
    idm_bed bed;
    idm_status st = idm_bed_import_lammps(in, &p, ignore_density, &bed);
    if (st != IDM_OK)
        return cli_report_input("import", st);
    st = idm_bed_save(&bed, out);
    if (st != IDM_OK) {
        idm_bed_free(&bed);
        return cli_report("import", st);
    }
    if (c.json) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "lammps", in);
        cJSON_AddStringToObject(o, "out", out);
        cJSON_AddNumberToObject(o, "grains", bed.n);
        cJSON_AddNumberToObject(o, "width", bed.width);
        cJSON_AddNumberToObject(o, "box_height", bed.box_height);
        cJSON_AddNumberToObject(o, "packing_fraction", bed.props.packing_fraction);
        cJSON_AddNumberToObject(o, "surface_y", bed.props.surface_y);
        cJSON_AddNumberToObject(o, "max_overlap", bed.props.max_overlap);
        cJSON_AddStringToObject(o, "protocol", bed.prov.protocol);
        cli_print_json(o);
    } else if (!c.quiet) {
        printf("bed written to %s from %s\n  grains %d, box width %.6g m, height %.6g m\n  packing fraction %.4f, "
               "surface y %.5g m, coordination %.3f, max overlap %.3g m\n  provenance: %s\n",
               out, in, bed.n, bed.width, bed.box_height, bed.props.packing_fraction, bed.props.surface_y,
               bed.props.coordination, bed.props.max_overlap, bed.prov.protocol);
    }
    idm_bed_free(&bed);
    return 0;
}
