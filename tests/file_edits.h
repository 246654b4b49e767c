/* Shared by the suites that damage files (test_bed_file, test_refusals):
 * whole-file reads and writes, and resealing a bed file or checkpoint after
 * an edit. Include after <cmocka.h>. */
#ifndef IMPACTDEM_TESTS_FILE_EDITS_H
#define IMPACTDEM_TESTS_FILE_EDITS_H

#include <stdio.h>
#include <stdlib.h>

#include "io/io_internal.h"

/* The whole file (malloc'd, one spare byte), its size in *size. */
static inline unsigned char *read_all(const char *path, long *size)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    *size = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)*size + 1);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)*size, f), (size_t)*size);
    fclose(f);
    return b;
}

static inline void write_all(const char *path, const void *b, long size)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(b, 1, (size_t)size, f), (size_t)size);
    assert_int_equal(fclose(f), 0);
}

/* Make the seal of a bed file or checkpoint match its bytes again after an
 * edit (through HDF5, or of the bytes): size and checksum recomputed, magic
 * and version kept, as if the damage had been there when it was sealed. */
static inline void reseal(const char *path)
{
    long size;
    unsigned char *b = read_all(path, &size);
    assert_true(size >= IDM__SEAL_HEADER_SIZE);
    idm__seal_update(b, (size_t)size);
    write_all(path, b, size);
    free(b);
}

#endif
