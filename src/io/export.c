/* Exports of a bed for other tools: a LAMMPS data file (atom_style sphere,
 * 2D) and a VTK XML PolyData file (.vtp) for ParaView. Both are written to a
 * temporary file and renamed when complete. Numbers are written with %.17g,
 * so they read back to the same doubles. */
#include "impactdem/bed.h"

#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>

#include "core/fail.h"
#include "impactdem/version.h"
#include "io/io_internal.h"

static idm_status check_bed(const idm_bed *bed, const char *what, const char *path)
{
    if (bed->n < 0 || (bed->n > 0 && (!bed->x || !bed->y || !bed->vx || !bed->vy || !bed->r || !bed->m || !bed->id)))
        return idm_fail(IDM_ERR_ARGUMENT, "cannot write %s '%s': the bed has no grain arrays", what, path);
    if (!(isfinite(bed->width) && bed->width > 0))
        return idm_fail(IDM_ERR_ARGUMENT, "cannot write %s '%s': box width %g is not positive", what, path,
                        bed->width);
    for (int i = 0; i < bed->n; i++)
        if (!(bed->r[i] > 0) || !(bed->m[i] > 0))
            return idm_fail(IDM_ERR_ARGUMENT, "cannot write %s '%s': grain %d has radius %g and mass %g", what,
                            path, i, bed->r[i], bed->m[i]);
    return IDM_OK;
}

idm_status idm_bed_export_lammps(const idm_bed *bed, const char *path)
{
    const char *what = "LAMMPS data file";
    idm_status st = check_bed(bed, what, path);
    if (st != IDM_OK)
        return st;
    const double dg = bed->params.material.grain_diameter;
    /* y range: from the floor to above the highest grain, with one grain
     * diameter of margin, and at least the nominal box height */
    double top = 0.0;
    for (int i = 0; i < bed->n; i++)
        top = fmax(top, bed->y[i] + bed->r[i]);
    top = fmax(top + dg, bed->box_height);

    char tmp[PATH_MAX + 32];
    FILE *f;
    if ((st = idm__temp_fopen(path, what, tmp, sizeof tmp, &f)) != IDM_OK)
        return st;
    /* The first line is free text for LAMMPS. */
    fprintf(f, "LAMMPS data file, atom_style sphere, dimension 2, units si: impactdem %s bed of %d grains "
               "(density = m / (pi d^3 / 6) so that LAMMPS masses equal the bed's)\n\n",
            IDM_VERSION_STRING, bed->n);
    fprintf(f, "%d atoms\n1 atom types\n\n", bed->n);
    fprintf(f, "%.17g %.17g xlo xhi\n", 0.0, bed->width);
    fprintf(f, "%.17g %.17g ylo yhi\n", 0.0, top);
    fprintf(f, "%.17g %.17g zlo zhi\n", -0.5 * dg, 0.5 * dg);
    /* Atoms of atom_style sphere: id type diameter density x y z. LAMMPS
     * sets the mass of a sphere from its density, m = density * pi d^3 / 6,
     * whatever the dimension; our masses come from our own mass model (a
     * slab by default), so the density written is the one that gives LAMMPS
     * exactly the bed's mass m: density = m / (pi d^3 / 6). LAMMPS ids are
     * 1-based: id + 1. */
    fprintf(f, "\nAtoms # sphere\n\n");
    for (int i = 0; i < bed->n; i++) {
        double d = 2.0 * bed->r[i];
        double density = bed->m[i] / (M_PI * d * d * d / 6.0);
        fprintf(f, "%" PRIu64 " 1 %.17g %.17g %.17g %.17g 0\n", (uint64_t)bed->id[i] + 1, d, density, bed->x[i],
                bed->y[i]);
    }
    /* Velocities of atom_style sphere: id vx vy vz wx wy wz (the spin about
     * z a frictional bed's, 0 for frictionless grains, which never turn;
     * the contacts' history has no place in a data file) */
    fprintf(f, "\nVelocities\n\n");
    for (int i = 0; i < bed->n; i++)
        fprintf(f, "%" PRIu64 " %.17g %.17g 0 0 0 %.17g\n", (uint64_t)bed->id[i] + 1, bed->vx[i], bed->vy[i],
                bed->omega ? bed->omega[i] : 0.0);
    return idm__temp_fclose_commit(f, tmp, path, what);
}

static void vtk_array_begin(FILE *f, const char *type, const char *name, int components)
{
    fprintf(f, "        <DataArray type=\"%s\"", type);
    if (name)
        fprintf(f, " Name=\"%s\"", name);
    if (components > 1)
        fprintf(f, " NumberOfComponents=\"%d\"", components);
    fprintf(f, " format=\"ascii\">\n");
}

static void vtk_array_end(FILE *f)
{
    fprintf(f, "        </DataArray>\n");
}

idm_status idm_bed_export_vtk(const idm_bed *bed, const char *path)
{
    const char *what = "VTK file";
    idm_status st = check_bed(bed, what, path);
    if (st != IDM_OK)
        return st;
    char tmp[PATH_MAX + 32];
    FILE *f;
    if ((st = idm__temp_fopen(path, what, tmp, sizeof tmp, &f)) != IDM_OK)
        return st;
    const int n = bed->n;
    fprintf(f, "<?xml version=\"1.0\"?>\n<!-- impactdem %s bed, SI units -->\n", IDM_VERSION_STRING);
    fprintf(f, "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <PolyData>\n");
    fprintf(f, "    <Piece NumberOfPoints=\"%d\" NumberOfVerts=\"%d\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
               "NumberOfPolys=\"0\">\n",
            n, n);
    fprintf(f, "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    vtk_array_begin(f, "Float64", "radius", 1);
    for (int i = 0; i < n; i++)
        fprintf(f, "          %.17g\n", bed->r[i]);
    vtk_array_end(f);
    vtk_array_begin(f, "Float64", "velocity", 3);
    for (int i = 0; i < n; i++)
        fprintf(f, "          %.17g %.17g 0\n", bed->vx[i], bed->vy[i]);
    vtk_array_end(f);
    vtk_array_begin(f, "UInt32", "id", 1);
    for (int i = 0; i < n; i++)
        fprintf(f, "          %" PRIu32 "\n", bed->id[i]);
    vtk_array_end(f);
    vtk_array_begin(f, "Float64", "speed", 1);
    for (int i = 0; i < n; i++)
        fprintf(f, "          %.17g\n", hypot(bed->vx[i], bed->vy[i]));
    vtk_array_end(f);
    vtk_array_begin(f, "Float64", "mass", 1);
    for (int i = 0; i < n; i++)
        fprintf(f, "          %.17g\n", bed->m[i]);
    vtk_array_end(f);
    fprintf(f, "      </PointData>\n      <Points>\n");
    vtk_array_begin(f, "Float64", "points", 3);
    for (int i = 0; i < n; i++)
        fprintf(f, "          %.17g %.17g 0\n", bed->x[i], bed->y[i]);
    vtk_array_end(f);
    fprintf(f, "      </Points>\n      <Verts>\n");
    vtk_array_begin(f, "Int64", "connectivity", 1);
    for (int i = 0; i < n; i++)
        fprintf(f, "          %d\n", i);
    vtk_array_end(f);
    vtk_array_begin(f, "Int64", "offsets", 1);
    for (int i = 0; i < n; i++)
        fprintf(f, "          %d\n", i + 1);
    vtk_array_end(f);
    fprintf(f, "      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
    return idm__temp_fclose_commit(f, tmp, path, what);
}
