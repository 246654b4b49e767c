/* Writing a bed file (bed.h, docs/bed-format.md): the whole file built in
 * memory by HDF5's core driver, sealed, written beside PATH and renamed. */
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


static bool provenance_terminated(const idm_bed_provenance *pv)
{
    return memchr(pv->program_version, '\0', sizeof pv->program_version) &&
           memchr(pv->created, '\0', sizeof pv->created) && memchr(pv->protocol, '\0', sizeof pv->protocol);
}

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
    idm__bed_h5_detail(detail, sizeof detail);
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
    c->meta += idm__bed_meta_f64(where, name, v);
    return attr_write(c, loc, where, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
}

static bool attr_write_u64(wctx *c, hid_t loc, const char *where, const char *name, uint64_t v)
{
    c->meta += idm__bed_meta_u64(where, name, v);
    return attr_write(c, loc, where, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &v);
}

/* A signed integer stored as `ftype` (HDF5 converts). */
static bool attr_write_int(wctx *c, hid_t loc, const char *where, const char *name, hid_t ftype, int64_t v)
{
    c->meta += idm__bed_meta_u64(where, name, (uint64_t)v);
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
    c->meta += idm__bed_meta_term(where, name, s, strlen(s));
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

/* Dataset GROUP/NAME of `rank` (1 or 2) dimensions `dims`, with its checksum. */
static bool dset_write_in(wctx *c, hid_t g, const char *group, const char *name, int rank, const hsize_t *dims,
                          hid_t ftype, hid_t mtype, const void *data, uint64_t checksum, hid_t dcpl)
{
    bool ok = false;
    char where[64];
    snprintf(where, sizeof where, "/%s/%s", group, name);
    const hsize_t n = rank == 1 ? dims[0] : dims[0] * dims[1];
    hid_t sp = -1, d = -1;
    if ((sp = H5Screate_simple(rank, dims, NULL)) < 0) {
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

static bool dset_write(wctx *c, hid_t g, const char *name, hid_t ftype, hid_t mtype, const void *data,
                       hsize_t n, uint64_t checksum, hid_t dcpl)
{
    return dset_write_in(c, g, "grains", name, 1, &n, ftype, mtype, data, checksum, dcpl);
}

static bool write_grains(wctx *c, hid_t g, const idm_bed *b, hid_t dcpl)
{
    size_t n = (size_t)b->n;
    for (int k = 0; k < 6; k++) {
        const double *a = idm__bed_double_array(b, k);
        if (!dset_write(c, g, idm__bed_array_names[k], H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, a, n, idm__fnv1a64_f64(a, n), dcpl))
            return false;
    }
    return dset_write(c, g, "id", H5T_STD_U32LE, H5T_NATIVE_UINT32, b->id, n, idm__fnv1a64_u32(b->id, n), dcpl);
}

/* A frictional bed's spins and contact history (docs/bed-format.md). */
static bool write_friction(wctx *c, hid_t g, const idm_bed *b, hid_t dcpl)
{
    const hsize_t n = (hsize_t)b->n, dims[2] = {b->n_contacts, IDM_CONTACT_RECORD};
    const size_t values = b->n_contacts * IDM_CONTACT_RECORD;
    return dset_write_in(c, g, "friction", "theta", 1, &n, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, b->theta,
                         idm__fnv1a64_f64(b->theta, (size_t)n), dcpl) &&
           dset_write_in(c, g, "friction", "omega", 1, &n, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, b->omega,
                         idm__fnv1a64_f64(b->omega, (size_t)n), dcpl) &&
           dset_write_in(c, g, "friction", "contacts", 2, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, b->contacts,
                         idm__fnv1a64_f64(b->contacts, values), dcpl);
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



static bool write_properties(wctx *c, hid_t g, const idm_bed_properties *pr)
{
    for (int i = 0; i < IDM__BED_N_PROPS; i++) {
        double v;
        memcpy(&v, (const char *)pr + idm__bed_props[i].offset, sizeof v);
        if (!attr_write_f64(c, g, "/properties", idm__bed_props[i].name, v))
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
    hid_t groups[5] = {-1, -1, -1, -1, -1};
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
    if (b->omega && ((groups[4] = group_create(c, file, "friction", gcpl)) < 0 || !write_friction(c, groups[4], b, dcpl)))
        goto out;
    /* last: the checksum of every attribute written above */
    uint64_t meta = c->meta;
    if (!attr_write(c, file, "", META_ATTR, H5T_STD_U64LE, H5T_NATIVE_UINT64, &meta))
        goto out;
    for (int i = 0; i < 5; i++) {
        if (groups[i] < 0)
            continue;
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
    for (int i = 0; i < 5; i++)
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
    if (!idm__bed_grains_valid(bed, msg, sizeof msg))
        return idm_fail(IDM_ERR_ARGUMENT, "cannot save bed file '%s': %s", path, msg);
    if (!provenance_terminated(&bed->prov))
        return idm_fail(IDM_ERR_ARGUMENT, "cannot save bed file '%s': a provenance string is not terminated", path);
    if (!idm__bed_friction_valid(bed, msg, sizeof msg))
        return idm_fail(IDM_ERR_ARGUMENT, "cannot save bed file '%s': %s", path, msg);
    idm_status st = idm__bed_params_storable(&bed->params);
    if (st != IDM_OK) {
        snprintf(msg, sizeof msg, "%s", idm_last_error());
        return idm_fail(IDM_ERR_ARGUMENT, "cannot save bed file '%s': %s", path, msg);
    }
    char name[PATH_MAX + 32];
    if (!idm__temp_path(path, name, sizeof name)) /* the in-memory file's name: unique while open */
        return idm_fail(IDM_ERR_IO, "cannot save bed file '%s': path too long", path);
    h5_quiet q;
    idm__bed_quiet_begin(&q);
    wctx c = {.failed = false};
    unsigned char *image;
    size_t size;
    bool ok = write_file(&c, bed, name, &image, &size);
    idm__bed_quiet_end(&q);
    if (!ok)
        return idm_fail(IDM_ERR_IO, "cannot save bed file '%s': %s", path, c.err);
    st = idm__temp_write_bytes(path, "bed file", image, size);
    free(image);
    return st;
}
