/* Internal to src/io: what the bed file's writer (bed_file_write.c) and
 * reader (bed_file_read.c) share (bed_file.c): the names and the layout of
 * docs/bed-format.md, the metadata checksum, HDF5's quiet mode and its
 * error text, and the checks of a bed's grains and parameters. */
#ifndef IMPACTDEM_SRC_IO_BED_FILE_PARTS_H
#define IMPACTDEM_SRC_IO_BED_FILE_PARTS_H

#include <hdf5.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "impactdem/bed.h"

#define FORMAT_NAME "impactdem-bed"
#define CHECKSUM_ATTR "fnv1a64"
#define META_ATTR "metadata_fnv1a64"
#define DETAIL_SIZE 256
#define MESSAGE_SIZE 768

/* The seven per-grain arrays, in file order. */
enum { N_ARRAYS = 7, ARRAY_ID = 6 };
extern const char *const idm__bed_array_names[N_ARRAYS];

typedef struct h5_quiet {
    H5E_auto2_t func;
    void *data;
} h5_quiet;

typedef struct prop_field {
    const char *name;
    size_t offset;
} prop_field;
extern const prop_field idm__bed_props[];
enum { IDM__BED_N_PROPS = 10 };

double *idm__bed_double_array(const idm_bed *b, int k);
uint64_t idm__bed_meta_term(const char *where, const char *name, const void *bytes, size_t len);
uint64_t idm__bed_meta_u64(const char *where, const char *name, uint64_t v);
uint64_t idm__bed_meta_f64(const char *where, const char *name, double v);
void idm__bed_quiet_begin(h5_quiet *q);
void idm__bed_quiet_end(const h5_quiet *q);
void idm__bed_h5_detail(char *out, size_t size);
bool idm__bed_grains_valid(const idm_bed *b, char *msg, size_t size);
/* A frictional bed's spins and contact records (save and load alike). */
bool idm__bed_friction_valid(const idm_bed *b, char *msg, size_t size);
idm_status idm__bed_param_apply(idm_params *p, const char *section, const char *key, const char *value, const char *where);
idm_status idm__bed_params_storable(const idm_params *p);

#endif
