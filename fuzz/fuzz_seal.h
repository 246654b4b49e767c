/* Shared by the bed and checkpoint harnesses: the "resealed" pass.
 *
 * Bed files and checkpoints are sealed (src/io/sealed_file.c): a mutated
 * input fails the whole-file checksum and is refused before HDF5 reads a
 * byte, which is what the harnesses test by default. With IDM_FUZZ_RESEAL=1
 * each input that starts with the right magic is loaded a second time with
 * its header's size and checksum recomputed, as if the damage had been there
 * when the file was sealed: that takes the mutations past the seal to HDF5's
 * parser and to the loaders' value checks (for hunting: HDF5 1.10 itself
 * faults on some corrupt files, see docs/reliability.md). */
#ifndef IMPACTDEM_FUZZ_SEAL_H
#define IMPACTDEM_FUZZ_SEAL_H

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "io/io_internal.h"

/* A resealed copy of `data` in *out (malloc'd), or 0 if the pass is off or
 * the input does not start with `magic` and a whole header. */
static int idm__fuzz_reseal(const uint8_t *data, size_t size, const char *magic, uint8_t **out)
{
    static int enabled = -1;
    if (enabled < 0) {
        const char *e = getenv("IDM_FUZZ_RESEAL");
        enabled = e && strcmp(e, "1") == 0;
    }
    if (!enabled || size < IDM__SEAL_HEADER_SIZE || memcmp(data, magic, strlen(magic)) != 0)
        return 0;
    uint8_t *b = malloc(size);
    if (!b)
        return 0;
    memcpy(b, data, size);
    idm__seal_update(b, size);
    *out = b;
    return 1;
}

#endif
