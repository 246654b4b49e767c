/* `impactdem export`: a bed file as a LAMMPS data file and/or a VTK file. */
#include <cJSON.h>
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_output.h"
#include "impactdem/bed.h"

static const char *HELP =
    "usage: impactdem export BED.h5 [--lammps FILE] [--vtk FILE]\n"
    "Write the grains of a bed file for other programs (at least one of the two):\n"
    "  --lammps FILE        LAMMPS data file for atom_style sphere in 2D (read_data), SI units;\n"
    "                       densities are chosen so that LAMMPS's masses equal the bed's\n"
    "  --vtk FILE           VTK XML PolyData (.vtp): points with radius, velocity, id, speed, mass\n"
    "  --json               machine-readable output on stdout\n"
    "  --quiet              no output on success\n"
    "  --help               this text\n";

int cmd_export(int argc, char **argv)
{
    static const struct option opts[] = {{"lammps", required_argument, 0, 'l'}, {"vtk", required_argument, 0, 'v'},
                                         CLI_COMMON_OPTIONS, {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    const char *lammps = NULL, *vtk = NULL;
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 1) continue;
        switch (opt) {
        case 'l': lammps = optarg; break;
        case 'v': vtk = optarg; break;
        default: return cli_usage_error("export", argv, HELP);
        }
    }
    const char *path;
    int rc = cli_bed_arguments("export", &c, argc, argv, optind, &path, HELP);
    if (rc)
        return rc;
    if (!lammps && !vtk) {
        cli_error("export", "nothing to do: give --lammps FILE and/or --vtk FILE");
        return 2;
    }
    const idm__input_ref lammps_inputs[] = {{"the bed file", path}, {"--vtk", vtk}, {NULL, NULL}};
    const idm__input_ref vtk_inputs[] = {{"the bed file", path}, {NULL, NULL}};
    if ((lammps && !cli_output_ok("export", "--lammps", lammps, false, lammps_inputs)) ||
        (vtk && !cli_output_ok("export", "--vtk", vtk, false, vtk_inputs)))
        return 2;
    idm_bed bed;
    if ((rc = cli_load_bed("export", path, &bed)) != 0)
        return rc;
    idm_status st = IDM_OK;
    if (lammps)
        st = idm_bed_export_lammps(&bed, lammps);
    if (st == IDM_OK && vtk)
        st = idm_bed_export_vtk(&bed, vtk);
    int n = bed.n;
    idm_bed_free(&bed);
    if (st != IDM_OK)
        return cli_report("export", st);
    if (c.json) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "file", path);
        cJSON_AddNumberToObject(o, "grains", n);
        if (lammps)
            cJSON_AddStringToObject(o, "lammps", lammps);
        if (vtk)
            cJSON_AddStringToObject(o, "vtk", vtk);
        cli_print_json(o);
    } else if (!c.quiet) {
        if (lammps)
            printf("wrote %s: LAMMPS data file, %d grains (atom_style sphere)\n", lammps, n);
        if (vtk)
            printf("wrote %s: VTK PolyData, %d grains\n", vtk, n);
    }
    return 0;
}
