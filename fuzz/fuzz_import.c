/* Fuzz the LAMMPS import: the input as a data file (idm_bed_import_lammps),
 * with the file's densities checked and, on odd-sized inputs, ignored.
 *
 * Oracles beyond the sanitizers: a refusal is IDM_ERR_FORMAT (IDM_ERR_IO,
 * IDM_ERR_MEMORY) with a message that starts with the file's name and
 * leaves the bed empty; an accepted bed meets the invariants of a loaded
 * one, is accepted by idm_bed_save, and exported and imported again gives
 * the same grains bit for bit (the round trip docs/bed-format.md promises). */
#define _GNU_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fuzz_common.h"
#include "impactdem/bed.h"

static void fail(const char *what)
{
    fprintf(stderr, "fuzz_import: %s (%s)\n", what, idm_last_error());
    abort();
}

static void check_accepted(const idm_bed *b, const char *path, const idm_params *p, bool ignore_density)
{
    if (b->n < 1 || !(b->width > 0) || !isfinite(b->width) || !(b->box_height > 0) || !isfinite(b->box_height))
        fail("accepted a bed with a bad size");
    for (int i = 0; i < b->n; i++) {
        if (!(b->r[i] > 0) || !(b->m[i] > 0) || !isfinite(b->r[i]) || !isfinite(b->m[i]) || !isfinite(b->vx[i]) ||
            !isfinite(b->vy[i]) || !(b->x[i] >= 0 && b->x[i] <= b->width) || !(b->y[i] >= 0) || !isfinite(b->y[i]))
            fail("accepted a bed with a bad grain");
        if (b->id[i] != (uint32_t)i)
            fail("accepted a bed whose ids are not its rows");
    }
    if (!memchr(b->prov.protocol, '\0', sizeof b->prov.protocol))
        fail("accepted a bed with an unterminated protocol");
    char out[600], back[600];
    snprintf(out, sizeof out, "%s.h5", path);
    snprintf(back, sizeof back, "%s.back", path);
    if (idm_bed_save(b, out) != IDM_OK)
        fail("an accepted bed is refused by idm_bed_save");
    unlink(out);
    if (idm_bed_export_lammps(b, back) != IDM_OK)
        fail("an accepted bed cannot be exported");
    idm_bed again;
    if (idm_bed_import_lammps(back, p, ignore_density, &again) != IDM_OK)
        fail("the export of an accepted bed is refused");
    unlink(back);
    const size_t n = (size_t)b->n;
    if (again.n != b->n || again.width != b->width || memcmp(again.x, b->x, n * 8) || memcmp(again.y, b->y, n * 8) ||
        memcmp(again.vx, b->vx, n * 8) || memcmp(again.vy, b->vy, n * 8) || memcmp(again.r, b->r, n * 8) ||
        memcmp(again.m, b->m, n * 8))
        fail("export and import changed the bed");
    idm_bed_free(&again);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = idm__fuzz_file("fuzz-import.data", data, size);
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = 1;
    const bool ignore_density = size % 2 == 1;
    idm_bed bed;
    idm_status st = idm_bed_import_lammps(path, &p, ignore_density, &bed);
    if (getenv("IDM_FUZZ_VERBOSE"))
        fprintf(stderr, "status %d: %s\n", (int)st, st == IDM_OK ? "accepted" : idm_last_error());
    if (st == IDM_OK) {
        check_accepted(&bed, path, &p, ignore_density);
        idm_bed_free(&bed);
        return 0;
    }
    if (st != IDM_ERR_FORMAT && st != IDM_ERR_IO && st != IDM_ERR_MEMORY)
        fail("unexpected status");
    if (strncmp(idm_last_error(), path, strlen(path)) != 0)
        fail("the message does not start with the file");
    if (bed.n != 0 || bed.x || bed.id)
        fail("a refused file left a half-built bed");
    return 0;
}
