/* Fuzz the bed-file loader: the input as a bed file (idm_bed_load), as
 * given (the seal must refuse every damaged file before HDF5 sees it) and,
 * with IDM_FUZZ_RESEAL=1, resealed (fuzz_seal.h: past the seal, to HDF5 and
 * to the loader's checks of every value).
 *
 * Oracles beyond the sanitizers: a refused file leaves the bed empty and
 * reports IDM_ERR_FORMAT (or IDM_ERR_IO for an unreadable file) with a
 * message naming the file; an accepted one satisfies every documented
 * invariant (so that the code using a loaded bed can rely on them). */
#define _GNU_SOURCE
#include <hdf5.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"
#include "fuzz_seal.h"
#include "impactdem/bed.h"

static void fail(const char *what)
{
    fprintf(stderr, "fuzz_bed_load: %s (%s)\n", what, idm_last_error());
    abort();
}

/* Everything the loader opened is closed again, on every path. */
static void check_nothing_open(void)
{
    ssize_t open_objects = H5Fget_obj_count((hid_t)H5F_OBJ_ALL, H5F_OBJ_ALL);
    if (open_objects != 0) {
        fprintf(stderr, "%zd HDF5 objects left open\n", open_objects);
        fail("HDF5 objects left open");
    }
}

static void check_accepted(const idm_bed *b)
{
    if (b->n < 0 || !(b->width > 0) || !isfinite(b->width) || !(b->box_height >= 0) || !isfinite(b->box_height))
        fail("accepted a bed with a bad size");
    unsigned char *seen = calloc((size_t)b->n + 1, 1);
    if (!seen)
        return;
    for (int i = 0; i < b->n; i++) {
        if (!(b->r[i] > 0) || !(b->m[i] > 0) || !isfinite(b->r[i]) || !isfinite(b->m[i]) || !isfinite(b->vx[i]) ||
            !isfinite(b->vy[i]) || !(b->x[i] >= 0 && b->x[i] <= b->width) || !(b->y[i] >= 0) || !isfinite(b->y[i]))
            fail("accepted a bed with a bad grain");
        if (b->id[i] >= (uint32_t)b->n || seen[b->id[i]]++)
            fail("accepted a bed with bad ids");
    }
    free(seen);
    if (idm_params_validate(&b->params) != IDM_OK)
        fail("accepted a bed with invalid parameters");
    if (!memchr(b->prov.protocol, '\0', sizeof b->prov.protocol) ||
        !memchr(b->prov.created, '\0', sizeof b->prov.created) ||
        !memchr(b->prov.program_version, '\0', sizeof b->prov.program_version))
        fail("accepted a bed with an unterminated string");
}

static void load_one(const uint8_t *data, size_t size)
{
    const char *path = idm__fuzz_file("fuzz-bed.h5", data, size);
    idm_bed bed;
    idm_status st = idm_bed_load(&bed, path);
    if (getenv("IDM_FUZZ_VERBOSE"))
        fprintf(stderr, "status %d: %s\n", (int)st, st == IDM_OK ? "accepted" : idm_last_error());
    check_nothing_open();
    if (st == IDM_OK) {
        check_accepted(&bed);
        idm_bed_free(&bed);
        return;
    }
    if (st != IDM_ERR_FORMAT && st != IDM_ERR_IO && st != IDM_ERR_MEMORY)
        fail("unexpected status");
    if (!strstr(idm_last_error(), path))
        fail("the message does not name the file");
    if (bed.n != 0 || bed.x || bed.id)
        fail("a refused file left a half-loaded bed");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int once;
    if (!once) {
        H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
        once = 1;
    }
    load_one(data, size);
    uint8_t *sealed;
    if (idm__fuzz_reseal(data, size, IDM__BED_MAGIC, &sealed)) {
        load_one(sealed, size);
        free(sealed);
    }
    return 0;
}
