/* impactdem: granular beds: the grain state that one sedimentation produces
 * and many impacts reuse, with its measured properties and provenance.
 *
 * A bed is plain data (caller-owned arrays), convertible to and from a
 * world. Files are HDF5 (src/io/bed_file.c); see docs/bed-format.md.
 */
#ifndef IMPACTDEM_BED_H
#define IMPACTDEM_BED_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "impactdem/params.h"
#include "impactdem/status.h"
#include "impactdem/world.h"

#define IDM_BED_FORMAT_VERSION 2

/* Measured properties; definitions in idm_bed_measure() and docs/bed.md. */
typedef struct idm_bed_properties {
    double packing_fraction;   /* bulk phi, away from walls and surface       */
    double surface_y;          /* mean surface height (m): z = 0 of impacts   */
    double surface_roughness;  /* rms of the surface profile about its mean (m) */
    double coordination;       /* mean contacts per grain (walls excluded)    */
    double mean_overlap;       /* over grain-grain contacts (m)               */
    double max_overlap;        /* m                                           */
    double kinetic_energy;     /* total, J                                    */
    double max_speed;          /* m/s                                         */
    double bulk_y_min, bulk_y_max; /* window used for phi (m)                 */
} idm_bed_properties;

typedef struct idm_bed_provenance {
    char program_version[32];
    char created[32];          /* UTC, ISO 8601                               */
    char protocol[1024];       /* what the preparation did, human-readable    */
    uint64_t seed;
    double sim_time;           /* simulated seconds of preparation            */
    uint64_t steps;
    double wall_seconds;
} idm_bed_provenance;

typedef struct idm_bed {
    int n;
    double width;              /* box width (m): walls at x = 0 and x = width */
    double box_height;         /* nominal box height (m), open top            */
    double *x, *y, *vx, *vy, *r, *m;
    uint32_t *id;
    /* a frictional bed's (NULL and 0 for a frictionless one): the angle
     * (rad) and spin (rad/s) of each grain, and the history of its touching
     * contacts, records of IDM_CONTACT_RECORD doubles {kind, a, b, xi,
     * roll} by grain ids (kind 0: grains a and b, a's copy; 1: grain a and
     * wall b, 0 left, 1 right, 2 floor), so that an impact with friction
     * starts from the static state the preparation ended in */
    double *theta, *omega;
    double *contacts;
    size_t n_contacts;
    idm_params params;         /* every parameter the bed was prepared with   */
    idm_bed_properties props;
    idm_bed_provenance prov;
} idm_bed;

/* Allocate arrays for n grains (zeroed). */
idm_status idm_bed_alloc(idm_bed *bed, int n);
void idm_bed_free(idm_bed *bed);

/* Give a bed of n grains the rotation and contact arrays (zeroed) of a
 * frictional bed, for `contacts` records. */
idm_status idm_bed_alloc_friction(idm_bed *bed, size_t contacts);

/* Copy the grains of a synchronised world (in id order) into a bed; its
 * parameters are the world's engine parameters, the bed's and the
 * impact's sections at their defaults (the caller sets them). With
 * friction, their spins and the contacts' history too (the world's lists
 * must be built: after idm_world_advance or idm_world_compute_forces). */
idm_status idm_bed_from_world(idm_bed *bed, const idm_world *w);
/* Create a world holding the bed's grains, with the given parameters (the
 * contact and integration parameters of an impact may differ from the
 * bed's). Extra capacity is not needed: the projectile is separate. With
 * friction in p, a frictional bed's spins and contact history are the
 * world's; a frictionless bed's grains start without either (friction
 * switched on over a frictionless packing). */
idm_status idm_bed_to_world(const idm_bed *bed, const idm_params *p, idm_world **out);

/* The parameters that describe a bed rather than an impact on it: the
 * material, the contact law, the mass model, gravity and the [bed]
 * section. An impact runs on its bed's own (docs/reliability.md):
 * idm_bed_inherit_params copies them from the bed into p (before a
 * configuration file and --set are applied; the [friction] and [rotation]
 * values too, which an impact may change), idm_bed_check_params refuses
 * (IDM_ERR_CONFIG, naming every difference) parameters that contradict
 * them. idm_impact_run and a sweep reusing a bed go through the same check;
 * only an explicit idm_impact_options.bed_may_differ (a sensitivity study
 * on one packing) lets an impact differ, and its summary then lists every
 * difference. */
bool idm_params_describe_bed(const char *section, const char *key);
void idm_bed_inherit_params(const idm_bed *bed, idm_params *p);
idm_status idm_bed_check_params(const idm_bed *bed, const idm_params *p);
/* The differences idm_bed_check_params refuses, as "section.key = V in the
 * bed, W here; ..." in `out` (empty if none); returns their number. */
int idm_bed_params_differences(const idm_bed *bed, const idm_params *p, char *out, size_t size);

/* Measure the properties (fills bed->props):
 *  - surface profile: the box is cut into columns 2 d_g wide; in each, the
 *    height of the highest grain top (y + r); surface_y is the mean of the
 *    profile over the middle 80 % of the width, roughness its rms deviation;
 *  - packing fraction: area of disks (clipped to the window) over window area,
 *    window = 3 d_g from the walls, from 3 d_g above the floor to 3 d_g below
 *    the surface;
 *  - coordination: grain-grain contacts x 2 / grains (rattlers included);
 *  - overlaps over grain-grain contacts; kinetic energy and largest speed. */
idm_status idm_bed_measure(idm_bed *bed);

/* Surface profile: the top (y + r) of the highest grain in each of `ncol`
 * equal columns across the width; empty columns get NAN. */
void idm_bed_surface_profile(const idm_bed *bed, int ncol, double *top);

/* HDF5 files behind a sealed header (src/io/bed_file.c, docs/bed-format.md).
 * Saving writes a temporary file in the same folder and renames it when
 * complete, so a crash or a full disk never leaves a half file under the
 * final name. Loading checks the seal (size and whole-file checksum) before
 * HDF5 reads the file, then the format version, the dataset sizes,
 * checksums and ranges, and refuses a bad file whole with a message that
 * names the file and what is wrong. */
idm_status idm_bed_save(const idm_bed *bed, const char *path);
idm_status idm_bed_load(idm_bed *bed, const char *path);

/* Exports (src/io/export.c): a LAMMPS data file for atom_style sphere, and a
 * VTK PolyData (.vtp) with radius, velocity and id as point data. */
idm_status idm_bed_export_lammps(const idm_bed *bed, const char *path);
idm_status idm_bed_export_vtk(const idm_bed *bed, const char *path);

/* Import (src/io/import.c): a LAMMPS data file of atom_style sphere in 2D
 * (as idm_bed_export_lammps writes it, or LAMMPS's write_data, or LIGGGHTS)
 * read as a bed with parameters `p`. What the file does not hold comes from
 * `p` and is written into the provenance: the masses are the mass model's,
 * and the file's densities must give the same masses unless
 * `ignore_density`. Refuses (IDM_ERR_FORMAT, "FILE:LINE: ...") anything
 * else: header counts, box, atom style, ids other than 1..N each once,
 * non-finite numbers, z or vz not 0, atoms outside the box, diameters
 * outside p's grain sizes, overlaps no bed at rest has. The bed exported
 * and imported with its own parameters is the same bed bit for bit (its
 * provenance aside). */
idm_status idm_bed_import_lammps(const char *path, const idm_params *p, bool ignore_density, idm_bed *out);

#endif
