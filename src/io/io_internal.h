/* Internal to src/io: atomic replacement of output files, and the dataset
 * checksums of bed files. */
#ifndef IMPACTDEM_SRC_IO_INTERNAL_H
#define IMPACTDEM_SRC_IO_INTERNAL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "impactdem/status.h"

/* 64-bit FNV-1a over the little-endian bytes of each value, so that the
 * checksum of a dataset does not depend on the byte order of the host. */
uint64_t idm__fnv1a64_f64(const double *v, size_t n);
/* Continue an FNV-1a 64 hash `h` (start: IDM__FNV_OFFSET) over raw bytes. */
#define IDM__FNV_OFFSET 0xcbf29ce484222325ULL
uint64_t idm__fnv1a64_bytes(uint64_t h, const void *data, size_t n);
uint64_t idm__fnv1a64_u32(const uint32_t *v, size_t n);

/* The temporary name of an output: "PATH.tmp.<pid>", in the same folder as
 * PATH so that the final rename() is atomic. False if it does not fit. */
bool idm__temp_path(const char *path, char *out, size_t size);

/* Make a finished temporary file durable and give it its final name: fsync
 * it, rename() it over `path`, fsync the folder. On failure the temporary
 * file is removed and IDM_ERR_IO returned with a message naming `path`
 * (`what` says what kind of file: "bed file", "LAMMPS data file", ...). */
idm_status idm__temp_commit(const char *tmp, const char *path, const char *what);

/* Write `size` bytes as the whole new content of `path`, atomically: temp
 * file, write, fsync, rename (e.g. an HDF5 file built in memory). */
idm_status idm__temp_write_bytes(const char *path, const char *what, const void *data, size_t size);

/* Text writers: create the temporary file of `path` for writing (its name
 * goes to `tmp`), and close + commit it, checking every write. Both remove
 * the temporary file on failure and report IDM_ERR_IO naming `path`. */
idm_status idm__temp_fopen(const char *path, const char *what, char *tmp, size_t tmp_size, FILE **out);
idm_status idm__temp_fclose_commit(FILE *f, const char *tmp, const char *path, const char *what);
/* Abandon a temporary file after an error of the caller's own. */
void idm__temp_abandon(FILE *f, const char *tmp);

/* Write a cJSON object (pretty-printed) through the temporary-name path
 * above; `what` names the file in messages. */
struct cJSON;
idm_status idm__write_json(const char *path, const struct cJSON *obj, const char *what);

#endif
