/* `impactdem inspect`: what a bed file holds, its properties recomputed from
 * the grains (idm_bed_measure), and its provenance. */
#include <cJSON.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>

#include "cli.h"
#include "impactdem/bed.h"

static const char *HELP =
    "usage: impactdem inspect BED.h5 [--json]\n"
    "Print a bed file's grains and box, its properties measured from the grains (packing fraction,\n"
    "surface height and roughness, coordination, overlaps, kinetic energy) and its provenance.\n"
    "  --json               machine-readable output on stdout\n"
    "  --help               this text\n";

/* A frictional bed's: the coefficient, the contacts holding a history
 * (grain pairs counted once) and the largest spin */
typedef struct friction_summary {
    double mu, max_spin;
    size_t pairs, walls;
} friction_summary;

static friction_summary friction_of(const idm_bed *b)
{
    friction_summary f = {b->params.friction.mu, 0.0, 0, 0};
    for (int i = 0; b->omega && i < b->n; i++)
        f.max_spin = fmax(f.max_spin, fabs(b->omega[i]));
    for (size_t k = 0; k < b->n_contacts; k++)
        if (b->contacts[IDM_CONTACT_RECORD * k] == 0)
            f.pairs++;
        else
            f.walls++;
    f.pairs /= 2; /* each pair's history is kept from both sides */
    return f;
}

static void print_json(const char *path, const idm_bed *b)
{
    const idm_bed_properties *pr = &b->props;
    const idm_bed_provenance *pv = &b->prov;
    char seed[32];
    snprintf(seed, sizeof seed, "%" PRIu64, pv->seed); /* exact: a double holds 53 bits only */
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "file", path);
    cJSON_AddNumberToObject(o, "grains", b->n);
    cJSON_AddNumberToObject(o, "width", b->width);
    cJSON_AddNumberToObject(o, "box_height", b->box_height);
    cJSON_AddNumberToObject(o, "packing_fraction", pr->packing_fraction); /* null when undefined */
    cJSON_AddNumberToObject(o, "surface_y", pr->surface_y);
    cJSON_AddNumberToObject(o, "surface_roughness", pr->surface_roughness);
    cJSON_AddNumberToObject(o, "coordination", pr->coordination);
    cJSON_AddNumberToObject(o, "mean_overlap", pr->mean_overlap);
    cJSON_AddNumberToObject(o, "max_overlap", pr->max_overlap);
    cJSON_AddNumberToObject(o, "kinetic_energy", pr->kinetic_energy);
    cJSON_AddNumberToObject(o, "max_speed", pr->max_speed);
    if (b->omega) {
        const friction_summary f = friction_of(b);
        cJSON_AddNumberToObject(o, "friction_mu", f.mu);
        cJSON_AddNumberToObject(o, "contacts_with_history", (double)(f.pairs + f.walls));
        cJSON_AddNumberToObject(o, "max_spin", f.max_spin);
    }
    cJSON_AddRawToObject(o, "seed", seed);
    cJSON_AddStringToObject(o, "protocol", pv->protocol);
    cJSON_AddStringToObject(o, "program_version", pv->program_version);
    cJSON_AddNumberToObject(o, "format_version", IDM_BED_FORMAT_VERSION);
    cJSON_AddStringToObject(o, "created", pv->created);
    cJSON_AddNumberToObject(o, "wall_seconds", pv->wall_seconds);
    cJSON_AddNumberToObject(o, "sim_time", pv->sim_time);
    cJSON_AddNumberToObject(o, "steps", (double)pv->steps);
    cli_print_json(o);
}

static void print_text(const char *path, const idm_bed *b)
{
    const idm_bed_properties *pr = &b->props;
    const idm_bed_provenance *pv = &b->prov;
    const double dg = b->params.material.grain_diameter;
    double dmin = INFINITY, dmax = 0;
    for (int i = 0; i < b->n; i++) {
        dmin = fmin(dmin, 2 * b->r[i]);
        dmax = fmax(dmax, 2 * b->r[i]);
    }
    printf("bed file '%s' (format %d)\n", path, IDM_BED_FORMAT_VERSION);
    printf("  grains             %d", b->n);
    if (b->n > 0)
        printf(", diameters %.4g to %.4g m (d_g = %.4g m)", dmin, dmax, dg);
    printf("\n  box                %.6g m wide, %.6g m high (walls at x = 0 and x = width, floor y = 0)\n", b->width,
           b->box_height);
    printf("  packing fraction   %.4f (window y = %.4g .. %.4g m)\n", pr->packing_fraction, pr->bulk_y_min,
           pr->bulk_y_max);
    printf("  surface            y = %.6g m, roughness %.4g m (%.3g d_g)\n", pr->surface_y, pr->surface_roughness,
           pr->surface_roughness / dg);
    printf("  coordination       %.4f contacts per grain\n", pr->coordination);
    printf("  overlap            mean %.4g m, max %.4g m (%.3g d_g)\n", pr->mean_overlap, pr->max_overlap,
           pr->max_overlap / dg);
    printf("  kinetic energy     %.4g J (%.4g J per grain), max speed %.4g m/s\n", pr->kinetic_energy,
           b->n ? pr->kinetic_energy / b->n : 0.0, pr->max_speed);
    if (b->omega) {
        const friction_summary f = friction_of(b);
        printf("  friction           mu = %g: %zu grain contacts and %zu wall contacts hold a history, largest "
               "spin %.4g rad/s\n", f.mu, f.pairs, f.walls, f.max_spin);
    }
    printf("  provenance         impactdem %s, created %s, seed %" PRIu64 "\n", pv->program_version[0] ? pv->program_version : "?",
           pv->created[0] ? pv->created : "?", pv->seed);
    printf("  preparation        %.6g s simulated in %" PRIu64 " steps, %.1f s wall\n", pv->sim_time, pv->steps,
           pv->wall_seconds);
    if (pv->protocol[0])
        printf("  protocol           %s\n", pv->protocol);
}

int cmd_inspect(int argc, char **argv)
{
    static const struct option opts[] = {CLI_COMMON_OPTIONS, {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 1) continue;
        return cli_usage_error("inspect", argv, HELP);
    }
    const char *path;
    int rc = cli_bed_arguments("inspect", &c, argc, argv, optind, &path, HELP);
    if (rc)
        return rc;
    idm_bed bed;
    if ((rc = cli_load_bed("inspect", path, &bed)) != 0)
        return rc;
    idm_status st = idm_bed_measure(&bed);
    if (st != IDM_OK) {
        idm_bed_free(&bed);
        return cli_report("inspect", st);
    }
    if (c.json)
        print_json(path, &bed);
    else
        print_text(path, &bed);
    idm_bed_free(&bed);
    return 0;
}
