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

#include "impactdem/version.h"
#include "io/io_internal.h"

#define FORMAT_NAME "impactdem-bed"
#define CHECKSUM_ATTR "fnv1a64"
#define META_ATTR "metadata_fnv1a64"
#define DETAIL_SIZE 256
#define MESSAGE_SIZE 768

/* The seven per-grain arrays, in file order. */
enum { N_ARRAYS = 7, ARRAY_ID = 6 };
static const char *const ARRAY_NAMES[N_ARRAYS] = {"x", "y", "vx", "vy", "r", "m", "id"};

static double *double_array(const idm_bed *b, int k)
{
    double *const a[6] = {b->x, b->y, b->vx, b->vy, b->r, b->m};
    return a[k];
}

/* The metadata checksum: every attribute of the file (but itself) adds the
 * FNV-1a 64 of "PATH\0" and its value's bytes: a string's characters, a
 * number's 8 little-endian bytes (doubles as IEEE bits, integers as 64-bit).
 * A sum, so that the order in which attributes are written or read does not
 * matter. */
static uint64_t meta_term(const char *where, const char *name, const void *bytes, size_t len)
{
    uint64_t h = IDM__FNV_OFFSET;
    h = idm__fnv1a64_bytes(h, where, strlen(where));
    h = idm__fnv1a64_bytes(h, "/", 1);
    h = idm__fnv1a64_bytes(h, name, strlen(name) + 1);
    return idm__fnv1a64_bytes(h, bytes, len);
}

static uint64_t meta_u64(const char *where, const char *name, uint64_t v)
{
    unsigned char b[8];
    for (int k = 0; k < 8; k++)
        b[k] = (unsigned char)(v >> (8 * k));
    return meta_term(where, name, b, sizeof b);
}

static uint64_t meta_f64(const char *where, const char *name, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    return meta_u64(where, name, bits);
}

/* ---------------------------------------------------------------- HDF5 errors */

/* HDF5 prints its error stack on stderr by default; bed I/O reports errors
 * through idm_fail instead, so printing is off for the duration of a call
 * (and the caller's setting restored after). */
typedef struct h5_quiet {
    H5E_auto2_t func;
    void *data;
} h5_quiet;

static void quiet_begin(h5_quiet *q)
{
    H5Eget_auto2(H5E_DEFAULT, &q->func, &q->data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

static void quiet_end(const h5_quiet *q)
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
static void h5_detail(char *out, size_t size)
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
static bool grains_valid(const idm_bed *b, char *msg, size_t size)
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
            double v = double_array(b, k)[i];
            if (!isfinite(v)) {
                snprintf(msg, size, "grain %d (id %" PRIu32 ") has a non-finite %s = %g", i, b->id[i],
                         ARRAY_NAMES[k], v);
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
static idm_status param_apply(idm_params *p, const char *section, const char *key, const char *value,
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
static idm_status params_storable(const idm_params *p)
{
    idm_params scratch;
    idm_params_default(&scratch);
    const char *section, *key;
    char value[128];
    for (int i = 0; idm_params_entry(p, i, &section, &key, value, sizeof value); i++) {
        idm_status st = param_apply(&scratch, section, key, value, "parameters");
        if (st != IDM_OK)
            return st;
    }
    return idm_params_validate(p);
}

static bool provenance_terminated(const idm_bed_provenance *pv)
{
    return memchr(pv->program_version, '\0', sizeof pv->program_version) &&
           memchr(pv->created, '\0', sizeof pv->created) && memchr(pv->protocol, '\0', sizeof pv->protocol);
}

/* ---------------------------------------------------------------- writing */

typedef struct wctx {
    char err[MESSAGE_SIZE]; /* the first failure, with HDF5's reason */
    bool failed;
    uint64_t meta;          /* metadata checksum of what was written */
} wctx;

static bool wfail(wctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static bool wfail(wctx *c, const char *fmt, ...)
{
    if (c->failed)
        return false;
    char detail[DETAIL_SIZE], what[256];
    h5_detail(detail, sizeof detail);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    snprintf(c->err, sizeof c->err, "%s failed%s%s", what, detail[0] ? ": " : "", detail);
    c->failed = true;
    return false;
}

/* Scalar attribute `name` on `loc` (whose path is `where`). */
static bool attr_write(wctx *c, hid_t loc, const char *where, const char *name, hid_t ftype, hid_t mtype,
                       const void *value)
{
    bool ok = false;
    hid_t sp = -1, a = -1;
    if ((sp = H5Screate(H5S_SCALAR)) < 0) {
        wfail(c, "creating a dataspace");
        goto out;
    }
    if ((a = H5Acreate2(loc, name, ftype, sp, H5P_DEFAULT, H5P_DEFAULT)) < 0) {
        wfail(c, "creating attribute %s/%s", where, name);
        goto out;
    }
    if (H5Awrite(a, mtype, value) < 0) {
        wfail(c, "writing attribute %s/%s", where, name);
        goto out;
    }
    ok = true;
out:
    if (a >= 0 && H5Aclose(a) < 0 && ok)
        ok = wfail(c, "closing attribute %s/%s", where, name);
    if (sp >= 0)
        H5Sclose(sp);
    return ok;
}

static bool attr_write_f64(wctx *c, hid_t loc, const char *where, const char *name, double v)
{
    c->meta += meta_f64(where, name, v);
    return attr_write(c, loc, where, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
}

static bool attr_write_u64(wctx *c, hid_t loc, const char *where, const char *name, uint64_t v)
{
    c->meta += meta_u64(where, name, v);
    return attr_write(c, loc, where, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &v);
}

/* A signed integer stored as `ftype` (HDF5 converts). */
static bool attr_write_int(wctx *c, hid_t loc, const char *where, const char *name, hid_t ftype, int64_t v)
{
    c->meta += meta_u64(where, name, (uint64_t)v);
    return attr_write(c, loc, where, name, ftype, H5T_NATIVE_INT64, &v);
}

/* A fixed-length, NUL-terminated UTF-8 string of exactly its length. */
static bool attr_write_str(wctx *c, hid_t loc, const char *where, const char *name, const char *s)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    if (t < 0 || H5Tset_size(t, strlen(s) + 1) < 0 || H5Tset_strpad(t, H5T_STR_NULLTERM) < 0 ||
        H5Tset_cset(t, H5T_CSET_UTF8) < 0) {
        wfail(c, "creating a string type for %s/%s", where, name);
        if (t >= 0)
            H5Tclose(t);
        return false;
    }
    c->meta += meta_term(where, name, s, strlen(s));
    bool ok = attr_write(c, loc, where, name, t, t, s);
    H5Tclose(t);
    return ok;
}

static hid_t group_create(wctx *c, hid_t file, const char *name, hid_t gcpl)
{
    hid_t g = H5Gcreate2(file, name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
    if (g < 0)
        wfail(c, "creating group /%s", name);
    return g;
}

static bool dset_write(wctx *c, hid_t g, const char *name, hid_t ftype, hid_t mtype, const void *data,
                       hsize_t n, uint64_t checksum, hid_t dcpl)
{
    bool ok = false;
    char where[64];
    snprintf(where, sizeof where, "/grains/%s", name);
    hid_t sp = -1, d = -1;
    if ((sp = H5Screate_simple(1, &n, NULL)) < 0) {
        wfail(c, "creating the dataspace of %s", where);
        goto out;
    }
    if ((d = H5Dcreate2(g, name, ftype, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT)) < 0) {
        wfail(c, "creating dataset %s", where);
        goto out;
    }
    if (n > 0 && H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
        wfail(c, "writing dataset %s", where);
        goto out;
    }
    ok = attr_write_u64(c, d, where, CHECKSUM_ATTR, checksum);
out:
    if (d >= 0 && H5Dclose(d) < 0 && ok)
        ok = wfail(c, "closing dataset %s", where);
    if (sp >= 0)
        H5Sclose(sp);
    return ok;
}

static bool write_grains(wctx *c, hid_t g, const idm_bed *b, hid_t dcpl)
{
    size_t n = (size_t)b->n;
    for (int k = 0; k < 6; k++) {
        const double *a = double_array(b, k);
        if (!dset_write(c, g, ARRAY_NAMES[k], H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, a, n, idm__fnv1a64_f64(a, n), dcpl))
            return false;
    }
    return dset_write(c, g, "id", H5T_STD_U32LE, H5T_NATIVE_UINT32, b->id, n, idm__fnv1a64_u32(b->id, n), dcpl);
}

static bool write_parameters(wctx *c, hid_t g, const idm_params *p)
{
    const char *section, *key;
    char value[128], name[128];
    for (int i = 0; idm_params_entry(p, i, &section, &key, value, sizeof value); i++) {
        snprintf(name, sizeof name, "%s.%s", section, key);
        if (!attr_write_str(c, g, "/parameters", name, value))
            return false;
    }
    return true;
}

/* The idm_bed_properties fields, by name: one table for writing and reading. */
typedef struct prop_field {
    const char *name;
    size_t offset;
} prop_field;
#define PROP(f) {#f, offsetof(idm_bed_properties, f)}
static const prop_field PROPS[] = {
    PROP(packing_fraction), PROP(surface_y),      PROP(surface_roughness), PROP(coordination), PROP(mean_overlap),
    PROP(max_overlap),      PROP(kinetic_energy), PROP(max_speed),         PROP(bulk_y_min),   PROP(bulk_y_max),
};
#undef PROP
enum { N_PROPS = sizeof PROPS / sizeof PROPS[0] };

static bool write_properties(wctx *c, hid_t g, const idm_bed_properties *pr)
{
    for (int i = 0; i < N_PROPS; i++) {
        double v;
        memcpy(&v, (const char *)pr + PROPS[i].offset, sizeof v);
        if (!attr_write_f64(c, g, "/properties", PROPS[i].name, v))
            return false;
    }
    return true;
}

static bool write_provenance(wctx *c, hid_t g, const idm_bed_provenance *pv)
{
    const char *w = "/provenance";
    return attr_write_str(c, g, w, "program_version", pv->program_version) &&
           attr_write_str(c, g, w, "created", pv->created) && attr_write_str(c, g, w, "protocol", pv->protocol) &&
           attr_write_u64(c, g, w, "seed", pv->seed) && attr_write_f64(c, g, w, "sim_time", pv->sim_time) &&
           attr_write_u64(c, g, w, "steps", pv->steps) && attr_write_f64(c, g, w, "wall_seconds", pv->wall_seconds);
}

/* Build the whole file in memory (HDF5's core driver, no backing store)
 * and hand back its bytes, sealed: HDF5 never writes to disk itself, so a
 * full disk is an ordinary write() error of ours. (When HDF5 1.10 fails to
 * flush a file on close it keeps it half-open and crashes at exit.) */
static bool write_file(wctx *c, const idm_bed *b, const char *name, unsigned char **image, size_t *image_size)
{
    hid_t fapl = -1, fcpl = -1, gcpl = -1, dcpl = -1, file = -1;
    hid_t groups[4] = {-1, -1, -1, -1};
    bool ok = false;
    fapl = H5Pcreate(H5P_FILE_ACCESS);
    fcpl = H5Pcreate(H5P_FILE_CREATE);
    gcpl = H5Pcreate(H5P_GROUP_CREATE);
    dcpl = H5Pcreate(H5P_DATASET_CREATE);
    *image = NULL;
    *image_size = 0;
    if (fapl < 0 || fcpl < 0 || gcpl < 0 || dcpl < 0 || H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG) < 0 ||
        H5Pset_fapl_core(fapl, (size_t)1 << 20, 0) < 0 ||
        H5Pset_libver_bounds(fapl, H5F_LIBVER_EARLIEST, H5F_LIBVER_V18) < 0 || H5Pset_obj_track_times(fcpl, 0) < 0 ||
        H5Pset_obj_track_times(gcpl, 0) < 0 || H5Pset_obj_track_times(dcpl, 0) < 0) {
        wfail(c, "setting up HDF5 property lists");
        goto out;
    }
    if ((file = H5Fcreate(name, H5F_ACC_TRUNC, fcpl, fapl)) < 0) {
        wfail(c, "creating an HDF5 file in memory");
        goto out;
    }
    if (!attr_write_str(c, file, "", "format", FORMAT_NAME) ||
        !attr_write_int(c, file, "", "format_version", H5T_STD_I32LE, IDM_BED_FORMAT_VERSION) ||
        !attr_write_str(c, file, "", "program_version", IDM_VERSION_STRING) ||
        !attr_write_int(c, file, "", "n", H5T_STD_I64LE, b->n) ||
        !attr_write_f64(c, file, "", "width", b->width) || !attr_write_f64(c, file, "", "box_height", b->box_height))
        goto out;
    if ((groups[0] = group_create(c, file, "grains", gcpl)) < 0 || !write_grains(c, groups[0], b, dcpl))
        goto out;
    if ((groups[1] = group_create(c, file, "parameters", gcpl)) < 0 || !write_parameters(c, groups[1], &b->params))
        goto out;
    if ((groups[2] = group_create(c, file, "properties", gcpl)) < 0 || !write_properties(c, groups[2], &b->props))
        goto out;
    if ((groups[3] = group_create(c, file, "provenance", gcpl)) < 0 || !write_provenance(c, groups[3], &b->prov))
        goto out;
    /* last: the checksum of every attribute written above */
    uint64_t meta = c->meta;
    if (!attr_write(c, file, "", META_ATTR, H5T_STD_U64LE, H5T_NATIVE_UINT64, &meta))
        goto out;
    for (int i = 0; i < 4; i++) {
        if (H5Gclose(groups[i]) < 0) {
            groups[i] = -1;
            wfail(c, "closing a group");
            goto out;
        }
        groups[i] = -1;
    }
    if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) {
        wfail(c, "flushing the HDF5 file");
        goto out;
    }
    /* sealed: the header in front of HDF5's image */
    int rc = idm__seal_h5_image(file, IDM__BED_MAGIC, IDM_BED_FORMAT_VERSION, image, image_size);
    if (rc == -2) {
        snprintf(c->err, sizeof c->err, "out of memory for the file's image");
        c->failed = true;
        goto out;
    }
    if (rc != 0) {
        wfail(c, "copying the HDF5 file image");
        goto out;
    }
    ok = true;
out:
    for (int i = 0; i < 4; i++)
        if (groups[i] >= 0)
            H5Gclose(groups[i]);
    if (file >= 0 && H5Fclose(file) < 0 && ok)
        ok = wfail(c, "closing the HDF5 file");
    if (!ok) {
        free(*image);
        *image = NULL;
        *image_size = 0;
    }
    hid_t plists[4] = {fapl, fcpl, gcpl, dcpl};
    for (int i = 0; i < 4; i++)
        if (plists[i] >= 0)
            H5Pclose(plists[i]);
    return ok;
}

idm_status idm_bed_save(const idm_bed *bed, const char *path)
{
    char msg[MESSAGE_SIZE];
    if (!grains_valid(bed, msg, sizeof msg))
        return idm_fail(IDM_ERR_ARGUMENT, "cannot save bed file '%s': %s", path, msg);
    if (!provenance_terminated(&bed->prov))
        return idm_fail(IDM_ERR_ARGUMENT, "cannot save bed file '%s': a provenance string is not terminated", path);
    idm_status st = params_storable(&bed->params);
    if (st != IDM_OK) {
        snprintf(msg, sizeof msg, "%s", idm_last_error());
        return idm_fail(IDM_ERR_ARGUMENT, "cannot save bed file '%s': %s", path, msg);
    }
    char name[PATH_MAX + 32];
    if (!idm__temp_path(path, name, sizeof name)) /* the in-memory file's name: unique while open */
        return idm_fail(IDM_ERR_IO, "cannot save bed file '%s': path too long", path);
    h5_quiet q;
    quiet_begin(&q);
    wctx c = {.failed = false};
    unsigned char *image;
    size_t size;
    bool ok = write_file(&c, bed, name, &image, &size);
    quiet_end(&q);
    if (!ok)
        return idm_fail(IDM_ERR_IO, "cannot save bed file '%s': %s", path, c.err);
    st = idm__temp_write_bytes(path, "bed file", image, size);
    free(image);
    return st;
}

/* ---------------------------------------------------------------- reading */

typedef struct rctx {
    const char *path;
    uint64_t *meta; /* metadata checksum of what was read */
} rctx;

static idm_status rfail(const rctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static idm_status rfail(const rctx *c, const char *fmt, ...)
{
    char what[MESSAGE_SIZE];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return idm_fail(IDM_ERR_FORMAT, "bed file '%s': %s", c->path, what);
}

/* Open scalar attribute `name` of `loc` (path `where`) of the given class
 * (H5T_FLOAT also accepts integers, converted exactly by HDF5). */
static idm_status attr_open(const rctx *c, hid_t loc, const char *where, const char *name, H5T_class_t want,
                            hid_t *out)
{
    *out = -1;
    if (H5Aexists(loc, name) <= 0)
        return rfail(c, "missing attribute %s/%s", where, name);
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0)
        return rfail(c, "cannot open attribute %s/%s", where, name);
    hid_t t = H5Aget_type(a), s = H5Aget_space(a);
    H5T_class_t cls = t >= 0 ? H5Tget_class(t) : H5T_NO_CLASS;
    hssize_t np = s >= 0 ? H5Sget_simple_extent_npoints(s) : -1;
    if (t >= 0)
        H5Tclose(t);
    if (s >= 0)
        H5Sclose(s);
    static const char *const names[] = {"integer", "float", "time", "string"};
    if (cls != want && !(want == H5T_FLOAT && cls == H5T_INTEGER)) {
        H5Aclose(a);
        return rfail(c, "attribute %s/%s is not of %s type", where, name,
                     want >= 0 && want <= H5T_STRING ? names[want] : "the expected");
    }
    if (np != 1) {
        H5Aclose(a);
        return rfail(c, "attribute %s/%s is not a single value", where, name);
    }
    *out = a;
    return IDM_OK;
}

static idm_status attr_read(const rctx *c, hid_t loc, const char *where, const char *name, H5T_class_t cls,
                            hid_t mtype, void *out)
{
    hid_t a;
    idm_status st = attr_open(c, loc, where, name, cls, &a);
    if (st != IDM_OK)
        return st;
    herr_t e = H5Aread(a, mtype, out);
    H5Aclose(a);
    return e < 0 ? rfail(c, "cannot read attribute %s/%s", where, name) : IDM_OK;
}

static idm_status attr_read_f64(const rctx *c, hid_t loc, const char *where, const char *name, double *v)
{
    idm_status st = attr_read(c, loc, where, name, H5T_FLOAT, H5T_NATIVE_DOUBLE, v);
    if (st == IDM_OK)
        *c->meta += meta_f64(where, name, *v);
    return st;
}

static idm_status attr_read_u64(const rctx *c, hid_t loc, const char *where, const char *name, uint64_t *v)
{
    idm_status st = attr_read(c, loc, where, name, H5T_INTEGER, H5T_NATIVE_UINT64, v);
    if (st == IDM_OK)
        *c->meta += meta_u64(where, name, *v);
    return st;
}

static idm_status attr_read_i64(const rctx *c, hid_t loc, const char *where, const char *name, int64_t *v)
{
    idm_status st = attr_read(c, loc, where, name, H5T_INTEGER, H5T_NATIVE_INT64, v);
    if (st == IDM_OK)
        *c->meta += meta_u64(where, name, (uint64_t)*v);
    return st;
}

/* A string attribute (fixed-length or variable-length, as h5py writes
 * them) into out[cap]; refused if it does not fit. */
static idm_status attr_read_str(const rctx *c, hid_t loc, const char *where, const char *name, char *out,
                                size_t cap)
{
    hid_t a;
    idm_status st = attr_open(c, loc, where, name, H5T_STRING, &a);
    if (st != IDM_OK)
        return st;
    hid_t ft = H5Aget_type(a);
    htri_t vlen = ft >= 0 ? H5Tis_variable_str(ft) : -1;
    size_t size = ft >= 0 ? H5Tget_size(ft) : 0;
    char *text = NULL;
    bool text_is_h5 = false;
    herr_t e = -1;
    if (vlen > 0) {
        hid_t mt = H5Tcopy(ft);
        if (mt >= 0) {
            e = H5Aread(a, mt, &text);
            H5Tclose(mt);
            text_is_h5 = true;
        }
    } else if (vlen == 0 && size > 0) {
        text = calloc(size + 1, 1);
        if (!text) {
            H5Tclose(ft);
            H5Aclose(a);
            return idm_fail(IDM_ERR_MEMORY, "out of memory reading bed file '%s'", c->path);
        }
        e = H5Aread(a, ft, text); /* same type in memory: the bytes as stored */
    }
    if (ft >= 0)
        H5Tclose(ft);
    H5Aclose(a);
    if (e < 0 || !text) {
        if (text_is_h5)
            H5free_memory(text);
        else
            free(text);
        return rfail(c, "cannot read string attribute %s/%s", where, name);
    }
    size_t len = strlen(text);
    if (len < cap) {
        memset(out, 0, cap);
        memcpy(out, text, len);
        *c->meta += meta_term(where, name, text, len);
        st = IDM_OK;
    } else {
        st = rfail(c, "attribute %s/%s is too long (%zu characters, at most %zu)", where, name, len, cap - 1);
    }
    if (text_is_h5)
        H5free_memory(text);
    else
        free(text);
    return st;
}

static idm_status group_open(const rctx *c, hid_t file, const char *name, hid_t *g)
{
    *g = -1;
    if (H5Lexists(file, name, H5P_DEFAULT) <= 0 || (*g = H5Gopen2(file, name, H5P_DEFAULT)) < 0)
        return rfail(c, "missing group /%s", name);
    return IDM_OK;
}

/* Whether dataset `d` stores its `bytes` of data (contiguous layout: all of
 * them; chunked, possibly compressed: some). Checked before the arrays are
 * allocated, so that a small damaged file cannot declare a huge bed. */
static bool storage_holds(hid_t d, hsize_t bytes)
{
    hsize_t stored = H5Dget_storage_size(d);
    hid_t plist = H5Dget_create_plist(d);
    H5D_layout_t layout = plist >= 0 ? H5Pget_layout(plist) : H5D_LAYOUT_ERROR;
    if (plist >= 0)
        H5Pclose(plist);
    if (layout == H5D_CONTIGUOUS || layout == H5D_COMPACT)
        return stored == bytes;
    return layout == H5D_CHUNKED && stored > 0;
}

/* Open /grains/NAME and check its type and length before anything is read. */
static idm_status dset_open(const rctx *c, hid_t g, int k, int64_t n, hid_t *out)
{
    const char *name = ARRAY_NAMES[k];
    *out = -1;
    if (H5Lexists(g, name, H5P_DEFAULT) <= 0)
        return rfail(c, "missing dataset /grains/%s", name);
    hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
    if (d < 0)
        return rfail(c, "cannot open dataset /grains/%s", name);
    hid_t t = H5Dget_type(d), s = H5Dget_space(d);
    H5T_class_t cls = t >= 0 ? H5Tget_class(t) : H5T_NO_CLASS;
    size_t size = t >= 0 ? H5Tget_size(t) : 0;
    H5T_sign_t sign = t >= 0 && cls == H5T_INTEGER ? H5Tget_sign(t) : H5T_SGN_ERROR;
    int rank = s >= 0 ? H5Sget_simple_extent_ndims(s) : -1;
    hsize_t dims[1] = {0};
    if (rank == 1)
        H5Sget_simple_extent_dims(s, dims, NULL);
    if (t >= 0)
        H5Tclose(t);
    if (s >= 0)
        H5Sclose(s);
    idm_status st = IDM_OK;
    if (k == ARRAY_ID && !(cls == H5T_INTEGER && size == 4 && sign == H5T_SGN_NONE))
        st = rfail(c, "dataset /grains/id is not of unsigned 32-bit integers");
    else if (k != ARRAY_ID && !(cls == H5T_FLOAT && size == 8))
        st = rfail(c, "dataset /grains/%s is not of 64-bit floats", name);
    else if (rank != 1)
        st = rfail(c, "dataset /grains/%s is not one-dimensional", name);
    else if (dims[0] != (hsize_t)n)
        st = rfail(c, "dataset /grains/%s has %llu values but the file declares n = %lld grains", name,
                   (unsigned long long)dims[0], (long long)n);
    else if (n > 0 && !storage_holds(d, (hsize_t)n * size))
        st = rfail(c, "dataset /grains/%s declares %lld values but does not store them (truncated or corrupt file)",
                   name, (long long)n);
    if (st != IDM_OK) {
        H5Dclose(d);
        return st;
    }
    *out = d;
    return IDM_OK;
}

static idm_status dset_read(const rctx *c, hid_t d, int k, idm_bed *b)
{
    const char *name = ARRAY_NAMES[k];
    size_t n = (size_t)b->n;
    void *data = k == ARRAY_ID ? (void *)b->id : (void *)double_array(b, k);
    hid_t mtype = k == ARRAY_ID ? H5T_NATIVE_UINT32 : H5T_NATIVE_DOUBLE;
    if (n > 0 && H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
        char detail[DETAIL_SIZE];
        h5_detail(detail, sizeof detail);
        return rfail(c, "cannot read dataset /grains/%s (truncated or corrupt file?)%s%s", name,
                     detail[0] ? ": " : "", detail);
    }
    char where[64];
    snprintf(where, sizeof where, "/grains/%s", name);
    uint64_t stored;
    idm_status st = attr_read_u64(c, d, where, CHECKSUM_ATTR, &stored);
    if (st != IDM_OK)
        return st;
    uint64_t sum = k == ARRAY_ID ? idm__fnv1a64_u32(b->id, n) : idm__fnv1a64_f64(data, n);
    if (sum != stored)
        return rfail(c, "checksum mismatch in dataset /grains/%s (stored %016" PRIx64 ", data gives %016" PRIx64
                        "): the file is corrupt",
                     name, stored, sum);
    return IDM_OK;
}

static idm_status read_grains(const rctx *c, hid_t file, idm_bed *b, int64_t n)
{
    hid_t g, d[N_ARRAYS];
    for (int k = 0; k < N_ARRAYS; k++)
        d[k] = -1;
    idm_status st = group_open(c, file, "grains", &g);
    if (st != IDM_OK)
        return st;
    /* every dataset present and of length n before memory is committed */
    for (int k = 0; k < N_ARRAYS && st == IDM_OK; k++)
        st = dset_open(c, g, k, n, &d[k]);
    if (st == IDM_OK) {
        double width = b->width, box_height = b->box_height;
        st = idm_bed_alloc(b, (int)n);
        b->width = width;
        b->box_height = box_height;
    }
    for (int k = 0; k < N_ARRAYS && st == IDM_OK; k++)
        st = dset_read(c, d[k], k, b);
    for (int k = 0; k < N_ARRAYS; k++)
        if (d[k] >= 0)
            H5Dclose(d[k]);
    H5Gclose(g);
    return st;
}

typedef struct attr_scan {
    const idm_params *p;
    char unknown[128];
} attr_scan;

static herr_t find_unknown(hid_t loc, const char *name, const H5A_info_t *info, void *data)
{
    (void)loc;
    (void)info;
    attr_scan *s = data;
    const char *section, *key;
    char value[128], full[128];
    for (int i = 0; idm_params_entry(s->p, i, &section, &key, value, sizeof value); i++) {
        snprintf(full, sizeof full, "%s.%s", section, key);
        if (strcmp(full, name) == 0)
            return 0;
    }
    snprintf(s->unknown, sizeof s->unknown, "%s", name);
    return 1;
}

static idm_status read_parameters(const rctx *c, hid_t file, idm_params *p)
{
    hid_t g;
    idm_status st = group_open(c, file, "parameters", &g);
    if (st != IDM_OK)
        return st;
    idm_params_default(p);
    const char *section, *key;
    char dummy[128], name[128], value[256], where[PATH_MAX + 64];
    snprintf(where, sizeof where, "bed file '%s': /parameters", c->path);
    for (int i = 0; st == IDM_OK && idm_params_entry(p, i, &section, &key, dummy, sizeof dummy); i++) {
        snprintf(name, sizeof name, "%s.%s", section, key);
        if (idm_params_entry_optional(i) && H5Aexists(g, name) == 0)
            continue; /* a bed written before the key existed: its default */
        st = attr_read_str(c, g, "/parameters", name, value, sizeof value);
        if (st == IDM_OK && param_apply(p, section, key, value, where) != IDM_OK) {
            char msg[MESSAGE_SIZE];
            snprintf(msg, sizeof msg, "%s", idm_last_error());
            st = idm_fail(IDM_ERR_FORMAT, "%s", msg);
        }
    }
    if (st == IDM_OK) {
        attr_scan scan = {p, ""};
        hsize_t idx = 0;
        herr_t e = H5Aiterate2(g, H5_INDEX_NAME, H5_ITER_NATIVE, &idx, find_unknown, &scan);
        if (e < 0)
            st = rfail(c, "cannot list the attributes of /parameters");
        else if (scan.unknown[0])
            st = rfail(c, "unknown parameter /parameters/%s (written by another version?)", scan.unknown);
    }
    H5Gclose(g);
    if (st == IDM_OK && idm_params_validate(p) != IDM_OK) {
        char msg[MESSAGE_SIZE];
        snprintf(msg, sizeof msg, "%s", idm_last_error());
        st = rfail(c, "/parameters: %s", msg);
    }
    return st;
}

static idm_status read_properties(const rctx *c, hid_t file, idm_bed_properties *pr)
{
    hid_t g;
    idm_status st = group_open(c, file, "properties", &g);
    for (int i = 0; st == IDM_OK && i < N_PROPS; i++) {
        double v;
        st = attr_read_f64(c, g, "/properties", PROPS[i].name, &v);
        memcpy((char *)pr + PROPS[i].offset, &v, sizeof v);
    }
    if (g >= 0)
        H5Gclose(g);
    return st;
}

static idm_status read_provenance(const rctx *c, hid_t file, idm_bed_provenance *pv)
{
    hid_t g;
    const char *w = "/provenance";
    memset(pv, 0, sizeof *pv);
    idm_status st = group_open(c, file, "provenance", &g);
    if (st == IDM_OK)
        st = attr_read_str(c, g, w, "program_version", pv->program_version, sizeof pv->program_version);
    if (st == IDM_OK)
        st = attr_read_str(c, g, w, "created", pv->created, sizeof pv->created);
    if (st == IDM_OK)
        st = attr_read_str(c, g, w, "protocol", pv->protocol, sizeof pv->protocol);
    if (st == IDM_OK)
        st = attr_read_u64(c, g, w, "seed", &pv->seed);
    if (st == IDM_OK)
        st = attr_read_f64(c, g, w, "sim_time", &pv->sim_time);
    if (st == IDM_OK)
        st = attr_read_u64(c, g, w, "steps", &pv->steps);
    if (st == IDM_OK)
        st = attr_read_f64(c, g, w, "wall_seconds", &pv->wall_seconds);
    if (g >= 0)
        H5Gclose(g);
    return st;
}

static idm_status read_file(const rctx *c, hid_t file, idm_bed *b)
{
    char text[64];
    idm_status st = attr_read_str(c, file, "", "format", text, sizeof text);
    if (st != IDM_OK)
        return rfail(c, "not an impactdem bed file (no readable /format attribute)");
    if (strcmp(text, FORMAT_NAME) != 0)
        return rfail(c, "not an impactdem bed file (format is '%s', expected '%s')", text, FORMAT_NAME);
    int64_t version, n;
    if ((st = attr_read_i64(c, file, "", "format_version", &version)) != IDM_OK)
        return st;
    if (version != IDM_BED_FORMAT_VERSION)
        return rfail(c, "format_version %lld is not supported (this program reads version %d)", (long long)version,
                     IDM_BED_FORMAT_VERSION);
    char writer[64];
    if ((st = attr_read_str(c, file, "", "program_version", writer, sizeof writer)) != IDM_OK)
        return st;
    if ((st = attr_read_i64(c, file, "", "n", &n)) != IDM_OK)
        return st;
    if (n < 0 || n > INT_MAX)
        return rfail(c, "grain count n = %lld is out of range", (long long)n);
    if ((st = attr_read_f64(c, file, "", "width", &b->width)) != IDM_OK ||
        (st = attr_read_f64(c, file, "", "box_height", &b->box_height)) != IDM_OK)
        return st;
    if ((st = read_grains(c, file, b, n)) != IDM_OK)
        return st;
    char msg[MESSAGE_SIZE];
    if (!grains_valid(b, msg, sizeof msg))
        return rfail(c, "%s", msg);
    if ((st = read_parameters(c, file, &b->params)) != IDM_OK || (st = read_properties(c, file, &b->props)) != IDM_OK ||
        (st = read_provenance(c, file, &b->prov)) != IDM_OK)
        return st;
    /* last, so that the checks above name a specific problem first */
    uint64_t stored;
    if ((st = attr_read(c, file, "", META_ATTR, H5T_INTEGER, H5T_NATIVE_UINT64, &stored)) != IDM_OK)
        return st;
    if (stored != *c->meta)
        return rfail(c, "metadata checksum mismatch (/%s = %016" PRIx64 ", attributes give %016" PRIx64
                        "): an attribute was altered or the file is corrupt",
                     META_ATTR, stored, *c->meta);
    return IDM_OK;
}

/* Whether `needle` occurs in the first `limit` bytes of `path`, or with
 * `at` >= 0 exactly at offset `at` (plain reads: used to name an unsealed
 * file, which HDF5 must not parse). */
static bool file_has(const char *path, const void *needle, size_t len, long at, size_t limit)
{
    FILE *f = idm__input_fopen(path, "bed file");
    if (!f)
        return false;
    unsigned char *buf = malloc(limit);
    size_t got = buf ? fread(buf, 1, limit, f) : 0;
    fclose(f);
    bool found = false;
    for (size_t i = at >= 0 ? (size_t)at : 0; !found && i + len <= got; i++) {
        found = memcmp(buf + i, needle, len) == 0;
        if (at >= 0)
            break;
    }
    free(buf);
    return found;
}

/* A file whose seal does not hold: what it is, said from its first bytes. */
static idm_status refuse_unsealed(const char *path, const idm__seal_info *s)
{
    static const unsigned char hdf5_signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    const char *ckpt = IDM__CHECKPOINT_MAGIC;
    if (s->problem == IDM__SEAL_NO_MAGIC && s->head_len >= strlen(ckpt) && memcmp(s->head, ckpt, strlen(ckpt)) == 0)
        return idm_fail(IDM_ERR_FORMAT, "bed file '%s' is an impactdem checkpoint, not a bed file", path);
    if (s->problem == IDM__SEAL_NO_MAGIC && s->head_len >= 8 && memcmp(s->head, hdf5_signature, 8) == 0) {
        if (file_has(path, FORMAT_NAME, strlen(FORMAT_NAME), -1, 1 << 16))
            return idm_fail(IDM_ERR_FORMAT, "bed file '%s' is a bed of an older format (no IMPACTDEM-BED header: "
                                            "format version 1, or a bed written outside impactdem); this program reads "
                                            "sealed beds of format version %d: re-run `impactdem prepare` to make it "
                                            "again", path, IDM_BED_FORMAT_VERSION);
        return idm_fail(IDM_ERR_FORMAT, "bed file '%s' is not an impactdem bed file: an HDF5 file without the "
                                        "IMPACTDEM-BED header (another program's file?)", path);
    }
    if (s->problem == IDM__SEAL_NO_MAGIC && file_has(path, hdf5_signature, 8, IDM__SEAL_HEADER_SIZE, 1024))
        return idm_fail(IDM_ERR_FORMAT, "bed file '%s' is not an impactdem bed file: HDF5 data behind a header that is "
                                        "not IMPACTDEM-BED (damaged, or another program's)", path);
    if (s->problem == IDM__SEAL_NO_MAGIC)
        return idm_fail(IDM_ERR_FORMAT, "bed file '%s': not an HDF5 file, and no IMPACTDEM-BED header: not an impactdem "
                                        "bed file", path);
    if (s->problem == IDM__SEAL_VERSION && s->version < IDM_BED_FORMAT_VERSION)
        return idm_fail(IDM_ERR_FORMAT, "bed file '%s' is a bed of an older format (format version %" PRIu64 "); "
                                        "this program reads format version %d: re-run `impactdem prepare` to make it "
                                        "again", path, s->version, IDM_BED_FORMAT_VERSION);
    return idm__seal_refuse(path, "bed file", IDM_BED_FORMAT_VERSION, s);
}

idm_status idm_bed_load(idm_bed *bed, const char *path)
{
    memset(bed, 0, sizeof *bed);
    uint64_t meta = 0;
    rctx c = {path, &meta};
    struct stat sb;
    if (stat(path, &sb) != 0)
        return idm_fail(IDM_ERR_IO, "cannot open bed file '%s': %s", path, strerror(errno));
    if (S_ISDIR(sb.st_mode))
        return idm_fail(IDM_ERR_IO, "cannot open bed file '%s': it is a folder", path);
    if (!S_ISREG(sb.st_mode)) /* the input rule (file_rules.h): a FIFO is never opened */
        return idm_fail(IDM_ERR_IO, "bed file '%s': it is %s, not a regular file", path, idm__file_kind(sb.st_mode));
    if (access(path, R_OK) != 0)
        return idm_fail(IDM_ERR_IO, "cannot open bed file '%s': %s", path, strerror(errno));
    if (sb.st_size == 0)
        return rfail(&c, "the file is empty");

    /* the seal first: HDF5 reads only a file that is exactly as written */
    idm__seal_info seal;
    if (!idm__seal_check(path, IDM__BED_MAGIC, IDM_BED_FORMAT_VERSION, &seal))
        return refuse_unsealed(path, &seal);

    h5_quiet q;
    quiet_begin(&q);
    idm_status st;
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl >= 0)
        H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
    hid_t file = H5Fopen(path, H5F_ACC_RDONLY, fapl >= 0 ? fapl : H5P_DEFAULT);
    char detail[DETAIL_SIZE] = "";
    if (file < 0)
        h5_detail(detail, sizeof detail); /* before the next call clears it */
    if (fapl >= 0)
        H5Pclose(fapl);
    if (file < 0) {
        quiet_end(&q);
        return rfail(&c, "its seal holds but HDF5 cannot open it%s%s", detail[0] ? ": " : "", detail);
    }
    idm_bed work;
    memset(&work, 0, sizeof work);
    st = read_file(&c, file, &work);
    if (H5Fclose(file) < 0 && st == IDM_OK)
        st = rfail(&c, "cannot close the file");
    quiet_end(&q);
    if (st != IDM_OK) {
        idm_bed_free(&work);
        memset(bed, 0, sizeof *bed);
        return st;
    }
    *bed = work;
    return IDM_OK;
}
