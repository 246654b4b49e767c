/* Internal to src/io: atomic replacement of output files, the dataset
 * checksums of bed files, and the seal of bed files and checkpoints. */
#ifndef IMPACTDEM_SRC_IO_INTERNAL_H
#define IMPACTDEM_SRC_IO_INTERNAL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <hdf5.h>

#include "impactdem/status.h"
#include "io/file_rules.h"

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

/* ---------------------------------------------------------------- sealed files
 *
 * Bed files and checkpoints are sealed (src/io/sealed_file.c): a 512-byte
 * header, then the HDF5 file (HDF5 finds its superblock at offset 512 and
 * takes the header for a user block, so h5dump and h5py still read it):
 *   bytes  0..23  magic (NUL padded): IDM__BED_MAGIC or IDM__CHECKPOINT_MAGIC
 *   bytes 24..31  format version (u64, little endian)
 *   bytes 32..39  size of the whole file in bytes (u64 LE)
 *   bytes 40..47  FNV-1a 64 of the whole file with these 8 bytes zeroed
 *   the rest      zero
 * A loader checks all of it, streaming the file, before HDF5 reads a byte:
 * HDF5 1.10 is not robust against corrupt metadata (docs/reliability.md). */
#define IDM__SEAL_HEADER_SIZE 512
#define IDM__BED_MAGIC "IMPACTDEM-BED\n"
#define IDM__CHECKPOINT_MAGIC "impactdem-checkpoint\n"

/* Write the header in front of `file` (`size` bytes in all: the header's
 * room, then the HDF5 image). */
void idm__seal_header(unsigned char *file, size_t size, const char *magic, uint64_t version);
/* Recompute the size and checksum fields of a sealed file of `size` bytes,
 * keeping its magic and version (tests and fuzzers: reseal after an edit). */
void idm__seal_update(unsigned char *file, size_t size);
/* The sealed file of the open HDF5 file `h5` (built in memory with the core
 * driver and flushed) in *out, malloc'd: 0, -1 if HDF5 does not give its
 * image, -2 out of memory. */
int idm__seal_h5_image(hid_t h5, const char *magic, uint64_t version, unsigned char **out, size_t *out_size);

typedef enum idm__seal_problem {
    IDM__SEAL_OK,
    IDM__SEAL_OPEN,        /* cannot open: err */
    IDM__SEAL_NOT_REGULAR, /* a folder, a device, ... */
    IDM__SEAL_NO_MAGIC,    /* empty, or does not start with the magic: head[] has its first bytes */
    IDM__SEAL_SHORT,       /* starts like the magic but ends inside the header */
    IDM__SEAL_VERSION,     /* another format version: version */
    IDM__SEAL_SIZE,        /* file_size differs from the size in the header */
    IDM__SEAL_READ,        /* a read error: read of size bytes */
    IDM__SEAL_CHECKSUM,    /* stored differs from computed */
} idm__seal_problem;

typedef struct idm__seal_info {
    idm__seal_problem problem;
    int err;
    unsigned mode; /* the st_mode of a file that is not regular */
    unsigned char head[64]; /* the file's first head_len bytes */
    size_t head_len;
    uint64_t version, size, file_size, read, stored, computed;
} idm__seal_info;

/* Check the seal of `path` (magic, version, size, checksum); true if it
 * holds. Nothing is reported: the caller words the problem in `s`, or
 * leaves it to idm__seal_refuse. */
bool idm__seal_check(const char *path, const char *magic, uint64_t version, idm__seal_info *s);
/* Report problem `s` of `path` through idm_fail, naming it as `what`
 * ("bed file", "checkpoint") of format `version`; returns its status. */
idm_status idm__seal_refuse(const char *path, const char *what, uint64_t version, const idm__seal_info *s);

/* Write a cJSON object (pretty-printed) through the temporary-name path
 * above; `what` names the file in messages. */
struct cJSON;
idm_status idm__write_json(const char *path, const struct cJSON *obj, const char *what);

/* Sealed JSON records (a run's summary.json and failed.json): the member
 * "checksum", last, holds "fnv1a64:<16 hex digits>" of the record's
 * compact text without it (cJSON_PrintUnformatted). Printing a parsed
 * record gives back the text it was parsed from, so the seal sees any
 * change of a value, a key or their order, and not a change of layout.
 * idm__write_json_sealed adds the member to `obj` and writes it. */
#define IDM__JSON_SEAL_KEY "checksum"
idm_status idm__write_json_sealed(const char *path, struct cJSON *obj, const char *what);
/* 1: the seal holds; 0: no seal (a record written before seals); -1: the
 * seal does not hold (or is not a seal). `obj` is left as it was. */
int idm__json_seal_verify(struct cJSON *obj);

#endif
