/* Bed files: HDF5, layout and refusals described in docs/bed-format.md.
 *
 * A bed file is sealed like a checkpoint (src/io/sealed_file.c): a 512-byte
 * header (magic "IMPACTDEM-BED\n", format version, file size, whole-file
 * FNV-1a 64) in front of the HDF5 file. Loading checks the seal, streaming
 * the file, before HDF5 reads a byte, so a truncated or damaged file is
 * refused by us and never reaches HDF5 1.10's parser, which can crash on
 * corrupt metadata (docs/reliability.md).
 *
 * Saving builds the whole file in memory (HDF5's core driver), seals it,
 * then writes its bytes to PATH.tmp.<pid> next to PATH, fsyncs it and
 * renames it over PATH: a crash or a full disk leaves either the old file
 * or the new one under PATH, never a half file, and HDF5 itself never meets
 * a disk error. Loading reads into a private bed and hands it over only
 * when every check has passed, so a refused file never leaves a half-loaded
 * bed behind.
 *
 * Files use the oldest HDF5 format that holds them (superblock 0: readable
 * by any HDF5 and h5py), which has no checksums of its own: the grain
 * arrays carry ours (FNV-1a 64 of the little-endian bytes, attribute
 * "fnv1a64" of each dataset), and the root attribute "metadata_fnv1a64"
 * covers every other attribute. No modification times are recorded, so the
 * same bed always gives the same bytes.
 *
 * Not thread-safe: the serial HDF5 library is not.
 */
#include "impactdem/bed.h"

#include <errno.h>
#include <fcntl.h>
#include <hdf5.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/fail.h"
#include "impactdem/version.h"
#include "io/bed_file_parts.h"
#include "io/io_internal.h"

const char *const idm__bed_array_names[N_ARRAYS] = {"x", "y", "vx", "vy", "r", "m", "id"};



double *idm__bed_double_array(const idm_bed *b, int k)
{
    double *const a[6] = {b->x, b->y, b->vx, b->vy, b->r, b->m};
    return a[k];
}

/* The metadata checksum: every attribute of the file (but itself) adds the
 * FNV-1a 64 of "PATH\0" and its value's bytes: a string's characters, a
 * number's 8 little-endian bytes (doubles as IEEE bits, integers as 64-bit).
 * A sum, so that the order in which attributes are written or read does not
 * matter. */
uint64_t idm__bed_meta_term(const char *where, const char *name, const void *bytes, size_t len)
{
    uint64_t h = IDM__FNV_OFFSET;
    h = idm__fnv1a64_bytes(h, where, strlen(where));
    h = idm__fnv1a64_bytes(h, "/", 1);
    h = idm__fnv1a64_bytes(h, name, strlen(name) + 1);
    return idm__fnv1a64_bytes(h, bytes, len);
}

uint64_t idm__bed_meta_u64(const char *where, const char *name, uint64_t v)
{
    unsigned char b[8];
    for (int k = 0; k < 8; k++)
        b[k] = (unsigned char)(v >> (8 * k));
    return idm__bed_meta_term(where, name, b, sizeof b);
}

uint64_t idm__bed_meta_f64(const char *where, const char *name, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    return idm__bed_meta_u64(where, name, bits);
}

/* ---------------------------------------------------------------- HDF5 errors */

/* HDF5 prints its error stack on stderr by default; bed I/O reports errors
 * through idm_fail instead, so printing is off for the duration of a call
 * (and the caller's setting restored after). */

void idm__bed_quiet_begin(h5_quiet *q)
{
    H5Eget_auto2(H5E_DEFAULT, &q->func, &q->data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

void idm__bed_quiet_end(const h5_quiet *q)
{
    H5Eset_auto2(H5E_DEFAULT, q->func, q->data);
}

typedef struct detail_buf {
    char *text;
    size_t size;
} detail_buf;

static herr_t first_error(unsigned n, const H5E_error2_t *e, void *data)
{
    detail_buf *d = data;
    if (n == 0 && e->desc)
        snprintf(d->text, d->size, "%s", e->desc);
    return 0;
}

/* The innermost message of HDF5's current error stack, or the system error
 * it quotes ("error message = '...'"), e.g. "No space left on device".
 * Must be called right after the failing call: the next call clears it. */
void idm__bed_h5_detail(char *out, size_t size)
{
    char raw[512] = "";
    detail_buf d = {raw, sizeof raw};
    out[0] = '\0';
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, first_error, &d);
    const char *m = strstr(raw, "error message = '");
    if (m) {
        m += strlen("error message = '");
        const char *end = strchr(m, '\'');
        int len = end ? (int)(end - m) : (int)strlen(m);
        snprintf(out, size, "%.*s", len, m);
    } else {
        snprintf(out, size, "%s", raw);
    }
}

/* ---------------------------------------------------------------- validation */

/* The checks shared by save (the bed in memory) and load (the file): a bed
 * that fails them is never written and never loaded. */
bool idm__bed_grains_valid(const idm_bed *b, char *msg, size_t size)
{
    if (!(isfinite(b->width) && b->width > 0)) {
        snprintf(msg, size, "box width %g is not a finite positive length", b->width);
        return false;
    }
    if (!(isfinite(b->box_height) && b->box_height >= 0)) {
        snprintf(msg, size, "box height %g is not a finite length >= 0", b->box_height);
        return false;
    }
    if (b->n < 0) {
        snprintf(msg, size, "negative grain count %d", b->n);
        return false;
    }
    if (b->n > 0 && (!b->x || !b->y || !b->vx || !b->vy || !b->r || !b->m || !b->id)) {
        snprintf(msg, size, "grain arrays missing for %d grains", b->n);
        return false;
    }
    for (int i = 0; i < b->n; i++) {
        for (int k = 0; k < 6; k++) {
            double v = idm__bed_double_array(b, k)[i];
            if (!isfinite(v)) {
                snprintf(msg, size, "grain %d (id %" PRIu32 ") has a non-finite %s = %g", i, b->id[i],
                         idm__bed_array_names[k], v);
                return false;
            }
        }
        if (!(b->r[i] > 0)) {
            snprintf(msg, size, "grain %d (id %" PRIu32 ") has radius r = %g <= 0", i, b->id[i], b->r[i]);
            return false;
        }
        if (!(b->m[i] > 0)) {
            snprintf(msg, size, "grain %d (id %" PRIu32 ") has mass m = %g <= 0", i, b->id[i], b->m[i]);
            return false;
        }
        if (b->x[i] < 0 || b->x[i] > b->width || b->y[i] < 0) {
            snprintf(msg, size, "grain %d (id %" PRIu32 ") has its centre (%g, %g) m outside the box [0, %g] x [0, inf)",
                     i, b->id[i], b->x[i], b->y[i], b->width);
            return false;
        }
    }
    /* ids: each of 0..n-1 exactly once (idm_bed_from_world's numbering) */
    unsigned char *seen = calloc(b->n > 0 ? (size_t)b->n : 1, 1);
    if (!seen) {
        snprintf(msg, size, "out of memory checking grain ids");
        return false;
    }
    for (int i = 0; i < b->n; i++) {
        uint32_t k = b->id[i];
        if (k >= (uint32_t)b->n || seen[k]) {
            snprintf(msg, size, "grain %d has id %" PRIu32 ": ids must be 0..%d, each once", i, k, b->n - 1);
            free(seen);
            return false;
        }
        seen[k] = 1;
    }
    free(seen);
    return true;
}

/* A frictional bed's arrays: finite spins, and records each a pair of two
 * grains or a grain and a wall, by ids. */
bool idm__bed_friction_valid(const idm_bed *b, char *msg, size_t size)
{
    if (!b->omega)
        return true;
    if (!idm_params_friction_on(&b->params)) {
        snprintf(msg, size, "it holds spins and contact history but its parameters are frictionless (friction.mu, "
                            "mu_wall and mu_projectile all 0)");
        return false;
    }
    if (!b->theta || (b->n_contacts > 0 && !b->contacts)) {
        snprintf(msg, size, "its spin or contact arrays are missing");
        return false;
    }
    for (int i = 0; i < b->n; i++)
        if (!isfinite(b->theta[i]) || !isfinite(b->omega[i])) {
            snprintf(msg, size, "grain %d (id %" PRIu32 ") has a non-finite angle %g or spin %g rad/s", i, b->id[i],
                     b->theta[i], b->omega[i]);
            return false;
        }
    const double n = b->n;
    for (size_t k = 0; k < b->n_contacts; k++) {
        const double *q = b->contacts + IDM_CONTACT_RECORD * k;
        const bool ids = q[1] >= 0 && q[1] < n && q[1] == floor(q[1]) && q[2] >= 0 && q[2] == floor(q[2]);
        const bool pair = q[0] == 0 && q[2] < n && q[1] != q[2], wall = q[0] == 1 && q[2] <= 2;
        if (!ids || !(pair || wall) || !isfinite(q[3]) || !isfinite(q[4])) {
            snprintf(msg, size, "contact record %zu of %zu {%g, %g, %g, %g, %g} is not {0, grain, grain, xi, roll} or "
                                "{1, grain, wall 0-2, xi, roll} with grains 0..%d and finite displacements",
                     k, b->n_contacts, q[0], q[1], q[2], q[3], q[4], b->n - 1);
            return false;
        }
    }
    return true;
}

static bool is_seed_key(const char *section, const char *key)
{
    return strcmp(section, "bed") == 0 && strcmp(key, "seed") == 0;
}

/* bed.seed is a full 64-bit integer: parsed here exactly, because the
 * generic parameter parser goes through a double (exact only below 2^53). */
static bool parse_seed(const char *s, uint64_t *out)
{
    if (*s < '0' || *s > '9')
        return false;
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (errno == ERANGE || *end != '\0')
        return false;
    *out = (uint64_t)v;
    return true;
}

/* Apply one stored parameter; `where` names the file for messages. */
idm_status idm__bed_param_apply(idm_params *p, const char *section, const char *key, const char *value,
                              const char *where)
{
    if (is_seed_key(section, key)) {
        if (!parse_seed(value, &p->bed.seed))
            return idm_fail(IDM_ERR_CONFIG, "%s: bed.seed = '%s' is not an unsigned 64-bit integer", where, value);
        return IDM_OK;
    }
    return idm_params_set_value(p, section, key, value, where);
}

/* Whether every parameter survives the trip through its text form (what a
 * load will do), and the set passes idm_params_validate. */
idm_status idm__bed_params_storable(const idm_params *p)
{
    idm_params scratch;
    idm_params_default(&scratch);
    const char *section, *key;
    char value[128];
    for (int i = 0; idm_params_entry(p, i, &section, &key, value, sizeof value); i++) {
        idm_status st = idm__bed_param_apply(&scratch, section, key, value, "parameters");
        if (st != IDM_OK)
            return st;
    }
    return idm_params_validate(p);
}


/* The idm_bed_properties fields, by name: one table for writing and reading. */
#define PROP(f) {#f, offsetof(idm_bed_properties, f)}
const prop_field idm__bed_props[] = {
    PROP(packing_fraction), PROP(surface_y),      PROP(surface_roughness), PROP(coordination), PROP(mean_overlap),
    PROP(max_overlap),      PROP(kinetic_energy), PROP(max_speed),         PROP(bulk_y_min),   PROP(bulk_y_max),
};
#undef PROP
_Static_assert(sizeof idm__bed_props / sizeof idm__bed_props[0] == IDM__BED_N_PROPS, "the table of bed_file_parts.h");
