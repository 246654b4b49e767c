/* Checkpoints of impact runs and bed preparations: HDF5 datasets of the
 * world's arrays in their current order, with checksums, plus the run's
 * state (dataset run_state) or the preparation's (dataset prep_state and
 * the string attribute `preparation`, the key of what is prepared).
 *
 * Layout (format version 2): a 512-byte header with magic
 * "impactdem-checkpoint\n", the format version, the file size and a
 * whole-file FNV-1a 64 checksum, then the HDF5 file (the seal shared with
 * bed files: src/io/sealed_file.c, layout in io_internal.h; h5dump and h5py
 * still read the file). Loading checks the header, the size and the
 * checksum before HDF5 reads a byte, so a truncated, bit-flipped or foreign
 * file is refused by us with a message, never handed to HDF5's parser
 * (HDF5 1.10 is not robust against corrupt metadata: see
 * docs/reliability.md). Then every value is checked (sizes before any
 * allocation, finiteness, ranges, ids) before the world is built.
 *
 * Saving builds the whole file in memory (HDF5's core driver) and writes
 * its bytes with idm__temp_write_bytes (temporary name, fsync, rename): a
 * kill or a full disk leaves the previous checkpoint intact, and HDF5
 * itself never meets a disk error (when HDF5 1.10 fails to flush a file on
 * close it keeps it half-open and crashes at exit; see bed_file.c).
 *
 * Not thread-safe: the serial HDF5 library is not. */
#include "run/checkpoint.h"

#include <hdf5.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fail.h"
#include "core/world_hooks.h"
#include "impactdem/version.h"
#include "io/io_internal.h"
#include "util/number_text.h"

#define MAX_GRAINS 100000000ULL
#define MAX_HEIGHT 1e3 /* m: a centre above this is no impact state */
#define PREP_STATE_LEN 11
#define TWO53 9007199254740992.0 /* counts stored as doubles are exact below 2^53 */
#define MAX_KEY_BYTES 65536

/* ---------------------------------------------------------------- writing */

static herr_t put_attr_f64(hid_t obj, const char *name, double v)
{
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = sp < 0 ? -1 : H5Acreate2(obj, name, H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = a < 0 ? -1 : H5Awrite(a, H5T_NATIVE_DOUBLE, &v);
    if (a >= 0 && H5Aclose(a) < 0) e = -1;
    if (sp >= 0) H5Sclose(sp);
    return e;
}

static herr_t put_attr_u64(hid_t obj, const char *name, uint64_t v)
{
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = sp < 0 ? -1 : H5Acreate2(obj, name, H5T_STD_U64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = a < 0 ? -1 : H5Awrite(a, H5T_NATIVE_UINT64, &v);
    if (a >= 0 && H5Aclose(a) < 0) e = -1;
    if (sp >= 0) H5Sclose(sp);
    return e;
}

static herr_t put_array(hid_t f, const char *name, const void *v, hsize_t n, bool is_u32)
{
    hid_t sp = H5Screate_simple(1, &n, NULL);
    hid_t d = sp < 0 ? -1
                     : H5Dcreate2(f, name, is_u32 ? H5T_STD_U32LE : H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT,
                                  H5P_DEFAULT);
    herr_t e = d < 0 ? -1 : 0;
    if (e >= 0 && n > 0)
        e = H5Dwrite(d, is_u32 ? H5T_NATIVE_UINT32 : H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
    if (e >= 0)
        e = put_attr_u64(d, "checksum", is_u32 ? idm__fnv1a64_u32(v, (size_t)n) : idm__fnv1a64_f64(v, (size_t)n));
    if (d >= 0 && H5Dclose(d) < 0) e = -1;
    if (sp >= 0) H5Sclose(sp);
    return e;
}

/* Fixed-length string attribute (the preparation's key). */
static herr_t put_attr_text(hid_t obj, const char *name, const char *text)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    herr_t e = t < 0 ? -1 : H5Tset_size(t, strlen(text) + 1);
    hid_t sp = e < 0 ? -1 : H5Screate(H5S_SCALAR);
    hid_t a = sp < 0 ? -1 : H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
    e = a < 0 ? -1 : H5Awrite(a, t, text);
    if (a >= 0 && H5Aclose(a) < 0) e = -1;
    if (sp >= 0) H5Sclose(sp);
    if (t >= 0) H5Tclose(t);
    return e;
}

bool idm__run_commits_add(char *commits, size_t size, const char *commit, uint64_t step)
{
    const char *last = strrchr(commits, ',');
    last = last ? last + 1 : commits;
    const size_t n = strlen(commit), used = strlen(commits);
    if (used > 0 && strncmp(last, commit, n) == 0 && last[n] == '@')
        return true; /* the same binary goes on */
    char entry[96];
    const int k = snprintf(entry, sizeof entry, "%s%s@%llu", used ? "," : "", commit, (unsigned long long)step);
    if (k < 0 || (size_t)k >= sizeof entry || used + (size_t)k >= size)
        return false;
    memcpy(commits + used, entry, (size_t)k + 1);
    return true;
}

/* The run's or the preparation's own state, after the world's. */
typedef struct content {
    const idm__run_state *run;  /* an impact run's checkpoint, or       */
    const idm__prep_state *prep; /* a bed preparation's, with its key   */
    const char *prep_key;
} content;

static herr_t write_content(hid_t f, const idm_world *w, const content *c)
{
    const idm__run_state *s = c->run;
    const idm_world_state ws = idm_world_get_state(w);
    const idm_world_stats stats = idm_world_get_stats(w);
    const hsize_t n = (hsize_t)ws.n;
    herr_t e = 0;
    e |= put_attr_u64(f, "format_version", IDM_CHECKPOINT_FORMAT_VERSION);
    e |= put_attr_u64(f, "n", n);
    e |= put_attr_u64(f, "step", ws.step);
    e |= put_attr_u64(f, "rebuilds", stats.rebuilds);
    e |= put_attr_u64(f, "rebuilds_since_sort", idm__world_rebuilds_since_sort(w));
    if (!(s && s->rebuilds_in_place_unknown)) /* a run resumed from a checkpoint without it stays unknown */
        e |= put_attr_u64(f, "rebuilds_in_place", stats.rebuilds_in_place);
    if (s && s->commits[0])
        e |= put_attr_text(f, "program_commits", s->commits);
    if (s && s->identity[0])
        e |= put_attr_text(f, "run_identity", s->identity);
    e |= put_attr_u64(f, "kick_pending", ws.kick_pending);
    e |= put_attr_u64(f, "threads", (uint64_t)stats.threads);
    e |= put_attr_f64(f, "time", ws.time);
    e |= put_attr_f64(f, "width", ws.width);
    e |= put_attr_f64(f, "box_height", ws.box_height);
    e |= put_attr_f64(f, "dt", idm_world_get_params(w)->integration.dt);
    e |= put_array(f, "x", ws.x, n, false);
    e |= put_array(f, "y", ws.y, n, false);
    e |= put_array(f, "vx", ws.vx, n, false);
    e |= put_array(f, "vy", ws.vy, n, false);
    e |= put_array(f, "r", ws.r, n, false);
    /* forces as the step computed them, from half-step velocities: they
     * cannot be recomputed from the synchronised velocities saved here */
    e |= put_array(f, "fx", ws.fx, n, false);
    e |= put_array(f, "fy", ws.fy, n, false);
    e |= put_array(f, "id", ws.id, n, true);
    double *ref = malloc(2 * (size_t)(n ? n : 1) * sizeof *ref);
    if (!ref)
        return -1;
    idm__world_reference_positions(w, ref, ref + n);
    e |= put_array(f, "x_ref", ref, n, false);
    e |= put_array(f, "y_ref", ref + n, n, false);
    free(ref);
    /* the lone groups' leads, after their count: chosen by speed at the
     * build, they cannot be chosen again from the speeds saved here */
    const int nl = idm__world_lone_leads(w, NULL, 0);
    uint32_t *leads = malloc(((size_t)nl + 1) * sizeof *leads);
    if (!leads)
        return -1;
    leads[0] = (uint32_t)nl;
    idm__world_lone_leads(w, leads + 1, nl);
    e |= put_array(f, "lone_leads", leads, (hsize_t)nl + 1, true);
    free(leads);
    double pref[2];
    idm__world_projectile_reference(w, &pref[0], &pref[1]);
    const idm_projectile *p = &ws.proj;
    double proj[8] = {p->active, p->x, p->y, p->vx, p->vy, p->r, p->m, p->fx};
    e |= put_array(f, "projectile", proj, 8, false);
    e |= put_array(f, "projectile_ref", pref, 2, false);
    if (ws.omega) { /* friction: the turn and the contacts' history (a count, then its records) */
        e |= put_array(f, "theta", ws.theta, n, false);
        e |= put_array(f, "omega", ws.omega, n, false);
        e |= put_array(f, "torque", ws.torque, n, false);
        const double spin[3] = {p->theta, p->omega, p->torque};
        e |= put_array(f, "projectile_spin", spin, 3, false);
        const size_t m = idm__world_contact_history(w, NULL);
        double *hist = malloc((1 + 5 * m) * sizeof *hist);
        if (!hist)
            return -1;
        hist[0] = (double)m;
        idm__world_contact_history(w, hist + 1);
        e |= put_array(f, "contact_history", hist, 1 + 5 * (hsize_t)m, false);
        free(hist);
        /* the state a sync closed for the caller, which the run goes on from */
        double *pend = malloc(3 * (size_t)(n ? n : 1) * sizeof *pend), pp[3];
        if (!pend)
            return -1;
        if (idm__world_pending_state(w, pend, pend + n, pend + 2 * n, pp)) {
            e |= put_array(f, "vx_pending", pend, n, false);
            e |= put_array(f, "vy_pending", pend + n, n, false);
            e |= put_array(f, "omega_pending", pend + 2 * n, n, false);
            e |= put_array(f, "projectile_pending", pp, 3, false);
        }
        free(pend);
    }
    if (c->prep) {
        const idm__prep_state *q = c->prep;
        double prep[PREP_STATE_LEN] = {q->stage,     q->stage_t0,   q->sim_time,         (double)q->steps,
                                       q->t_sediment, (double)q->steps_sediment, q->t_harden, q->t_fall,
                                       q->wall_before, ws.k_scale,  ws.drag};
        e |= put_array(f, "prep_state", prep, PREP_STATE_LEN, false);
        e |= put_attr_text(f, "preparation", c->prep_key);
        return e;
    }
    double run[16] = {s->contact_started, s->t_contact, s->v_i, s->z_max, s->t_s, s->surface_y, s->x0,
                      (double)s->series_bytes, (double)s->rows, s->next_snapshot, (double)s->snapshot_index,
                      (double)s->step_contact, s->wall_before, s->touched_floor, p->fy, p->contacts};
    e |= put_array(f, "run_state", run, 16, false);
    return e;
}

/* The whole checkpoint file, header included, in memory (malloc'd). */
static idm_status build_image(const char *path, const idm_world *w, const content *c, unsigned char **out,
                              size_t *out_size)
{
    *out = NULL;
    *out_size = 0;
    char name[4096];
    if (!idm__temp_path(path, name, sizeof name)) /* the in-memory file's name: unique while open */
        return idm_fail(IDM_ERR_IO, "cannot write checkpoint '%s': path too long", path);
    idm_status st = IDM_OK;
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS), fcpl = H5Pcreate(H5P_FILE_CREATE), f = -1;
    if (fapl < 0 || fcpl < 0 || H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG) < 0 ||
        H5Pset_fapl_core(fapl, (size_t)1 << 20, 0) < 0 || (f = H5Fcreate(name, H5F_ACC_TRUNC, fcpl, fapl)) < 0) {
        st = idm_fail(IDM_ERR_IO, "cannot write checkpoint '%s': creating the HDF5 file in memory failed", path);
        goto out;
    }
    if (write_content(f, w, c) < 0 || H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) {
        st = idm_fail(IDM_ERR_MEMORY, "cannot write checkpoint '%s': building the HDF5 file in memory failed "
                                      "(out of memory?); the previous checkpoint is kept", path);
        goto out;
    }
    /* the header goes in front of HDF5's image */
    int rc = idm__seal_h5_image(f, IDM__CHECKPOINT_MAGIC, IDM_CHECKPOINT_FORMAT_VERSION, out, out_size);
    if (rc != 0)
        st = idm_fail(IDM_ERR_MEMORY, "cannot write checkpoint '%s': %s", path,
                      rc == -2 ? "no memory for its image" : "HDF5 did not give the image of the file in memory");
out:
    if (f >= 0 && H5Fclose(f) < 0 && st == IDM_OK) {
        free(*out);
        *out = NULL;
        st = idm_fail(IDM_ERR_IO, "cannot write checkpoint '%s': closing the in-memory HDF5 file failed", path);
    }
    if (fcpl >= 0) H5Pclose(fcpl);
    if (fapl >= 0) H5Pclose(fapl);
    return st;
}

static idm_status save(const char *path, const idm_world *w, const content *c)
{
    H5E_auto2_t func;
    void *data;
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    unsigned char *image;
    size_t size;
    idm_status st = build_image(path, w, c, &image, &size);
    H5Eset_auto2(H5E_DEFAULT, func, data);
    if (st != IDM_OK)
        return st;
    st = idm__temp_write_bytes(path, "checkpoint", image, size);
    free(image);
    if (st != IDM_OK) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", idm_last_error());
        return idm_fail(st, "%s; the previous checkpoint is kept", msg);
    }
    return IDM_OK;
}

idm_status idm__checkpoint_save(const char *path, const idm_world *w, const idm__run_state *s)
{
    content c = {s, NULL, NULL};
    return save(path, w, &c);
}

idm_status idm__checkpoint_save_prep(const char *path, const idm_world *w, const idm__prep_state *s, const char *key)
{
    content c = {NULL, s, key};
    return save(path, w, &c);
}

/* ---------------------------------------------------------------- reading */

/* Header, size and whole-file checksum, streamed (no copy of the file). */
static idm_status check_seal(const char *path)
{
    idm__seal_info s;
    if (idm__seal_check(path, IDM__CHECKPOINT_MAGIC, IDM_CHECKPOINT_FORMAT_VERSION, &s))
        return IDM_OK;
    if (s.problem == IDM__SEAL_NO_MAGIC)
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s' is not an impactdem checkpoint of format version %d "
                                        "(no header; an older version's or another program's file?)",
                        path, IDM_CHECKPOINT_FORMAT_VERSION);
    return idm__seal_refuse(path, "checkpoint", IDM_CHECKPOINT_FORMAT_VERSION, &s);
}

static int get_attr(hid_t obj, const char *name, hid_t mtype, void *v)
{
    if (H5Aexists(obj, name) <= 0) return -1;
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0) return -1;
    hid_t sp = H5Aget_space(a);
    hssize_t np = sp >= 0 ? H5Sget_simple_extent_npoints(sp) : -1;
    if (sp >= 0) H5Sclose(sp);
    herr_t e = np == 1 ? H5Aread(a, mtype, v) : -1;
    H5Aclose(a);
    return e < 0 ? -1 : 0;
}

/* The length of 1D dataset `name`, or -1 if missing, not 1D, not of
 * 8-byte floats (4-byte unsigned integers for "id" and "lone_leads") or
 * not storing all its values (contiguous, as written: checked before
 * anything is allocated). */
static int64_t array_length(hid_t f, const char *name)
{
    if (H5Lexists(f, name, H5P_DEFAULT) <= 0) return -1;
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    if (d < 0) return -1;
    hid_t sp = H5Dget_space(d), t = H5Dget_type(d), pl = H5Dget_create_plist(d);
    hsize_t dims = 0;
    int ok = sp >= 0 && H5Sget_simple_extent_ndims(sp) == 1 && H5Sget_simple_extent_dims(sp, &dims, NULL) == 1;
    bool is_id = strcmp(name, "id") == 0 || strcmp(name, "lone_leads") == 0;
    size_t size = is_id ? 4 : 8;
    ok = ok && t >= 0 && H5Tget_class(t) == (is_id ? H5T_INTEGER : H5T_FLOAT) && H5Tget_size(t) == size;
    ok = ok && pl >= 0 && H5Pget_layout(pl) == H5D_CONTIGUOUS && dims <= (hsize_t)1 << 40 &&
         H5Dget_storage_size(d) == dims * size;
    if (pl >= 0) H5Pclose(pl);
    if (t >= 0) H5Tclose(t);
    if (sp >= 0) H5Sclose(sp);
    H5Dclose(d);
    return ok ? (int64_t)dims : -1;
}

/* Read a 1D dataset of exactly n values and verify its checksum:
 * 0, -1 missing or the wrong size or unreadable, -2 checksum mismatch. */
static int get_array(hid_t f, const char *name, void *v, hsize_t n, bool is_u32)
{
    if (array_length(f, name) != (int64_t)n) return -1;
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    if (d < 0) return -1;
    uint64_t sum = 0;
    int ok = H5Dread(d, is_u32 ? H5T_NATIVE_UINT32 : H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) >= 0;
    if (ok) ok = get_attr(d, "checksum", H5T_NATIVE_UINT64, &sum) == 0;
    H5Dclose(d);
    if (!ok) return -1;
    uint64_t got = is_u32 ? idm__fnv1a64_u32(v, (size_t)n) : idm__fnv1a64_f64(v, (size_t)n);
    return got == sum ? 0 : -2;
}

static bool is_count(double v, double max)
{
    return isfinite(v) && v >= 0 && v <= max && v == floor(v);
}

static bool is_flag(double v)
{
    return v == 0 || v == 1;
}

/* The checks on the values; a message naming the first bad one. */
static idm_status check_values(const char *path, uint64_t n, double width, const double *const *arrays,
                               const uint32_t *id, const double *proj, const double *pref)
{
    static const char *names[] = {"x", "y", "vx", "vy", "r", "x_ref", "y_ref", "fx", "fy"};
    for (int k = 0; k < 9; k++)
        for (uint64_t i = 0; i < n; i++)
            if (!isfinite(arrays[k][i]))
                return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': %s[%llu] = %g is not finite", path, names[k],
                                (unsigned long long)i, arrays[k][i]);
    const double *x = arrays[0], *y = arrays[1], *r = arrays[4], *xr = arrays[5], *yr = arrays[6];
    for (uint64_t i = 0; i < n; i++) {
        if (x[i] < 0 || x[i] > width || y[i] < 0 || y[i] > MAX_HEIGHT || xr[i] < -width || xr[i] > 2 * width ||
            yr[i] < -width || yr[i] > MAX_HEIGHT)
            return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': grain %llu at (%g, %g) m (reference (%g, %g) m) is "
                                            "outside the box of width %g m",
                            path, (unsigned long long)i, x[i], y[i], xr[i], yr[i], width);
        if (!(r[i] > 0) || r[i] > 0.5 * width)
            return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': grain %llu has radius %g m: must be > 0 and at most "
                                            "half the box width %g m", path, (unsigned long long)i, r[i], width);
    }
    unsigned char *seen = calloc((size_t)n, 1);
    if (!seen)
        return idm_fail(IDM_ERR_MEMORY, "out of memory loading checkpoint '%s'", path);
    for (uint64_t i = 0; i < n; i++) {
        if (id[i] >= n || seen[id[i]]) {
            free(seen);
            return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': grain %llu has id %u: ids must be 0..%llu, each once",
                            path, (unsigned long long)i, id[i], (unsigned long long)(n - 1));
        }
        seen[id[i]] = 1;
    }
    free(seen);
    for (int k = 0; k < 8; k++)
        if (!isfinite(proj[k]))
            return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': projectile[%d] = %g is not finite", path, k, proj[k]);
    if (!is_flag(proj[0]) || (proj[0] != 0 && (!(proj[5] > 0) || proj[5] > 0.5 * width || !(proj[6] > 0) ||
                                               proj[1] < -width || proj[1] > 2 * width || proj[2] < -width ||
                                               proj[2] > MAX_HEIGHT)))
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': the projectile (active %g, at (%g, %g) m, radius %g m, "
                                        "mass %g kg) is not a valid body in a box of width %g m",
                        path, proj[0], proj[1], proj[2], proj[5], proj[6], width);
    if (!isfinite(pref[0]) || !isfinite(pref[1]) || fabs(pref[0]) > 2 * width + MAX_HEIGHT ||
        fabs(pref[1]) > 2 * MAX_HEIGHT)
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': projectile reference (%g, %g) m is not a position", path,
                        pref[0], pref[1]);
    return IDM_OK;
}

static idm_status check_run_state(const char *path, uint64_t n, const double *run)
{
    /* z_max is -inf until the first contact */
    for (int k = 0; k < 16; k++)
        if (!isfinite(run[k]) && !(k == 3 && run[k] == -INFINITY))
            return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': run_state[%d] = %g is not finite", path, k, run[k]);
    struct { int k; bool ok; const char *what; } rules[] = {
        {0, is_flag(run[0]), "contact_started must be 0 or 1"},
        {7, is_count(run[7], TWO53), "series_bytes must be a byte count"},
        {8, is_count(run[8], 2147483647.0), "rows must be a row count"},
        {9, run[9] >= 0, "next_snapshot must be >= 0"},
        {10, is_count(run[10], TWO53), "snapshot_index must be a count"},
        {11, is_count(run[11], 18446744073709549568.0), "step_contact must be a step number"},
        {12, run[12] >= 0, "wall_before must be >= 0"},
        {13, is_flag(run[13]), "touched_floor must be 0 or 1"},
        {15, is_count(run[15], (double)n), "the projectile's contacts must be a count <= n"},
    };
    for (size_t k = 0; k < sizeof rules / sizeof rules[0]; k++)
        if (!rules[k].ok)
            return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': run_state[%d] = %g: %s", path, rules[k].k,
                            run[rules[k].k], rules[k].what);
    return IDM_OK;
}

static idm_status check_prep_state(const char *path, const double *q, double time)
{
    for (int k = 0; k < PREP_STATE_LEN; k++)
        if (!isfinite(q[k]))
            return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': prep_state[%d] = %g is not finite", path, k, q[k]);
    struct { int k; bool ok; const char *what; } rules[] = {
        {0, q[0] == 0 || q[0] == 1 || q[0] == 2, "the stage must be 0, 1 or 2"},
        {1, q[1] >= 0 && q[1] <= time, "the stage's start time must be in [0, the checkpoint's time]"},
        {2, q[2] >= 0, "the simulated time must be >= 0"},
        {3, is_count(q[3], TWO53), "steps must be a count"},
        {5, is_count(q[5], TWO53), "the sedimentation's steps must be a count"},
        {8, q[8] >= 0, "wall_before must be >= 0"},
        {9, q[9] > 0 && q[9] <= 1, "the stiffness scale must be in (0, 1]"},
        {10, q[10] >= 0, "the drag must be >= 0"},
    };
    for (size_t k = 0; k < sizeof rules / sizeof rules[0]; k++)
        if (!rules[k].ok)
            return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': prep_state[%d] = %g: %s", path, rules[k].k,
                            q[rules[k].k], rules[k].what);
    return IDM_OK;
}

/* The preparation key saved in the file (malloc'd), or NULL. */
static char *get_attr_text(hid_t obj, const char *name)
{
    if (H5Aexists(obj, name) <= 0) return NULL;
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0) return NULL;
    hid_t t = H5Aget_type(a), mt = -1;
    size_t size = t >= 0 && H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) == 0 ? H5Tget_size(t) : 0;
    char *text = size > 0 && size <= MAX_KEY_BYTES ? calloc(size + 1, 1) : NULL;
    if (text && ((mt = H5Tcopy(H5T_C_S1)) < 0 || H5Tset_size(mt, size) < 0 || H5Aread(a, mt, text) < 0)) {
        free(text);
        text = NULL;
    }
    if (mt >= 0) H5Tclose(mt);
    if (t >= 0) H5Tclose(t);
    H5Aclose(a);
    return text;
}

/* The value of `key` (of length n) in a key text "k = v\n...", or NULL;
 * its length in *len. */
static const char *key_value(const char *text, const char *key, size_t n, size_t *len)
{
    for (const char *line = text; *line;) {
        const char *end = strchr(line, '\n');
        const size_t ll = end ? (size_t)(end - line) : strlen(line);
        if (ll > n + 3 && memcmp(line, key, n) == 0 && memcmp(line + n, " = ", 3) == 0) {
            *len = ll - n - 3;
            return line + n + 3;
        }
        line += ll + (end != NULL);
    }
    return NULL;
}

static void append(char *out, size_t size, size_t *used, const char *fmt, ...) __attribute__((format(printf, 4, 5)));
static void append(char *out, size_t size, size_t *used, const char *fmt, ...)
{
    if (*used >= size)
        return;
    va_list ap;
    va_start(ap, fmt);
    const int k = vsnprintf(out + *used, size - *used, fmt, ap);
    va_end(ap);
    *used = k < 0 ? size : *used + (size_t)k;
}

/* Every key of one text that the other lacks or gives another value. */
static void differences_one_way(const char *a, const char *b, bool a_is_saved, char *out, size_t size, size_t *used,
                                int *count)
{
    for (const char *line = a; *line;) {
        const char *end = strchr(line, '\n'), *eq = strstr(line, " = ");
        const size_t ll = end ? (size_t)(end - line) : strlen(line);
        if (eq && eq < line + ll) {
            const size_t n = (size_t)(eq - line), la = ll - n - 3;
            size_t lb = 0;
            const char *vb = key_value(b, line, n, &lb);
            if (!vb || lb != la || memcmp(vb, eq + 3, la) != 0) {
                if (vb && !a_is_saved) {
                    /* listed once, from the saved side */
                } else if (vb) {
                    char s1[64], s2[64];
                    append(out, size, used, "%s%.*s = %s in the file, %s here", *count ? "; " : "", (int)n, line,
                           idm__number_shown(eq + 3, la, s1, sizeof s1), idm__number_shown(vb, lb, s2, sizeof s2));
                    ++*count;
                } else {
                    char s1[64];
                    append(out, size, used, "%s%.*s = %s %s, absent %s", *count ? "; " : "", (int)n, line,
                           idm__number_shown(eq + 3, la, s1, sizeof s1), a_is_saved ? "in the file" : "here",
                           a_is_saved ? "here" : "in the file");
                    ++*count;
                }
            }
        }
        line += ll + (end != NULL);
    }
}

void idm__key_differences(const char *saved, const char *now, char *out, size_t size)
{
    size_t used = 0;
    int count = 0;
    out[0] = '\0';
    differences_one_way(saved, now, true, out, size, &used, &count);
    differences_one_way(now, saved, false, out, size, &used, &count);
    if (!count)
        snprintf(out, size, "the same keys in another order");
}

/* prep_key NULL: an impact run's checkpoint into s; else a bed
 * preparation's, which must have been saved with this key, into ps. */
/* Friction's state (optional: a checkpoint of a frictionless run has none,
 * and its grains start without spin or history): the angles, spins and
 * torques, the projectile's, and the contacts' history, into a world whose
 * lists are built. */
static idm_status load_rotation(hid_t f, const char *path, idm_world *w)
{
    const int64_t n = idm_world_get_state(w).n, hn = array_length(f, "contact_history");
    if (array_length(f, "omega") < 0)
        return IDM_OK;
    const char *names[3] = {"theta", "omega", "torque"};
    double *buf = malloc(3 * (size_t)(n > 0 ? n : 1) * sizeof *buf), spin[3];
    if (!buf)
        return idm_fail(IDM_ERR_MEMORY, "out of memory loading checkpoint '%s'", path);
    for (int k = 0; k < 3; k++) {
        const int rc = array_length(f, names[k]) == n ? get_array(f, names[k], buf + k * n, (hsize_t)n, false) : -1;
        if (rc) {
            free(buf);
            return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': dataset '%s' %s", path, names[k],
                            rc == -2 ? "fails its checksum (corrupt)" : "is missing or does not have n values");
        }
    }
    for (int64_t i = 0; i < n; i++) {
        idm_status st = idm_world_set_grain_spin(w, (int)i, buf[i], buf[n + i]); /* refuses non-finite ones */
        if (st == IDM_OK && !isfinite(buf[2 * n + i]))
            st = idm_fail(IDM_ERR_FORMAT, "torque[%lld] is not finite", (long long)i);
        if (st != IDM_OK) {
            char msg[512];
            snprintf(msg, sizeof msg, "%s", idm_last_error());
            free(buf);
            return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': %s", path, msg);
        }
    }
    if (get_array(f, "projectile_spin", spin, 3, false) || !isfinite(spin[0]) || !isfinite(spin[1]) ||
        !isfinite(spin[2])) {
        free(buf);
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': dataset 'projectile_spin' is missing, corrupt or not finite",
                        path);
    }
    idm__world_restore_torques(w, buf + 2 * n, spin);
    free(buf);
    if (hn < 1)
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': dataset 'contact_history' is missing", path);
    double *hist = malloc((size_t)hn * sizeof *hist);
    if (!hist)
        return idm_fail(IDM_ERR_MEMORY, "out of memory loading checkpoint '%s'", path);
    const int rc = get_array(f, "contact_history", hist, (hsize_t)hn, false);
    idm_status st = IDM_OK;
    if (rc || hist[0] != (double)((hn - 1) / 5) || (hn - 1) % 5)
        st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': dataset 'contact_history' %s", path,
                      rc == -2 ? "fails its checksum (corrupt)" : rc ? "cannot be read" : "does not hold its count");
    else
        st = idm__world_set_contact_history(w, hist + 1, (size_t)hist[0]);
    free(hist);
    if (st != IDM_OK || array_length(f, "vx_pending") < 0)
        return st;
    double *pend = malloc(3 * (size_t)(n > 0 ? n : 1) * sizeof *pend), pp[3];
    if (!pend)
        return idm_fail(IDM_ERR_MEMORY, "out of memory loading checkpoint '%s'", path);
    const char *pn[3] = {"vx_pending", "vy_pending", "omega_pending"};
    for (int k = 0; k < 3 && st == IDM_OK; k++)
        if (array_length(f, pn[k]) != n || get_array(f, pn[k], pend + k * n, (hsize_t)n, false))
            st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': dataset '%s' is missing, corrupt or not of n values", path,
                          pn[k]);
    for (int64_t i = 0; st == IDM_OK && i < 3 * n; i++)
        if (!isfinite(pend[i]))
            st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': a pending velocity or spin is not finite", path);
    if (st == IDM_OK && (get_array(f, "projectile_pending", pp, 3, false) || !isfinite(pp[0]) || !isfinite(pp[1]) ||
                         !isfinite(pp[2])))
        st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': dataset 'projectile_pending' is missing or corrupt", path);
    if (st == IDM_OK)
        idm__world_set_pending_state(w, pend, pend + n, pend + 2 * n, pp);
    free(pend);
    return st;
}

static idm_status load_open(const char *path, const idm_params *params, hid_t f, const char *prep_key,
                            idm_world **out, idm__run_state *s, idm__prep_state *ps)
{
    uint64_t version = 0, n = 0, step = 0, rebuilds = 0, kick = 0, threads = 0;
    double time = 0, width = 0, box_height = 0, dt = 0;
    if (get_attr(f, "format_version", H5T_NATIVE_UINT64, &version) || get_attr(f, "n", H5T_NATIVE_UINT64, &n) ||
        get_attr(f, "step", H5T_NATIVE_UINT64, &step) || get_attr(f, "rebuilds", H5T_NATIVE_UINT64, &rebuilds) ||
        get_attr(f, "kick_pending", H5T_NATIVE_UINT64, &kick) ||
        get_attr(f, "threads", H5T_NATIVE_UINT64, &threads) || get_attr(f, "time", H5T_NATIVE_DOUBLE, &time) ||
        get_attr(f, "width", H5T_NATIVE_DOUBLE, &width) || get_attr(f, "box_height", H5T_NATIVE_DOUBLE, &box_height) ||
        get_attr(f, "dt", H5T_NATIVE_DOUBLE, &dt))
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s' lacks one of its header attributes (format_version, n, step, "
                                        "rebuilds, kick_pending, threads, time, width, box_height, dt)", path);
    if (version != IDM_CHECKPOINT_FORMAT_VERSION)
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s' has format version %llu, this program reads %d", path,
                        (unsigned long long)version, IDM_CHECKPOINT_FORMAT_VERSION);
    if (n == 0 || n > MAX_GRAINS)
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': grain count n = %llu is out of range (1..%llu)", path,
                        (unsigned long long)n, MAX_GRAINS);
    if (!(width > 0) || width > 100 || !(box_height >= 0) || box_height > MAX_HEIGHT || !isfinite(time) || time < 0 ||
        threads > 1024 || kick > 1)
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s' has an invalid header (width %g m, box height %g m, time %g s, "
                                        "threads %llu, kick_pending %llu)", path, width, box_height, time,
                        (unsigned long long)threads, (unsigned long long)kick);
    const bool is_prep_file = H5Lexists(f, "prep_state", H5P_DEFAULT) > 0;
    if (is_prep_file != (prep_key != NULL))
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s' is %s's, not %s's", path,
                        is_prep_file ? "a bed preparation" : "an impact run", prep_key ? "a bed preparation" : "an impact run");
    if (prep_key) {
        char *saved = get_attr_text(f, "preparation");
        if (!saved)
            return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s' lacks the key of its preparation", path);
        if (strcmp(saved, prep_key) != 0) {
            char diff[600];
            idm__key_differences(saved, prep_key, diff, sizeof diff);
            free(saved);
            return idm_fail(IDM_ERR_CONFIG, "checkpoint '%s' is of another bed preparation (%s); remove it to "
                                            "prepare this bed from the start", path, diff);
        }
        free(saved);
        if (!(dt > 0) || dt > 1.0)
            return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s' has time step %g s", path, dt);
    } else if (dt != params->integration.dt)
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s' was written with integration.dt = %g s, this run has %g s",
                        path, dt, params->integration.dt);
    /* every dataset present and of its length before memory is committed */
    static const char *names[] = {"x", "y", "vx", "vy", "r", "x_ref", "y_ref", "fx", "fy", "id"};
    for (int k = 0; k < 10; k++)
        if (array_length(f, names[k]) != (int64_t)n)
            return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': dataset '%s' is missing or does not have n = %llu values",
                            path, names[k], (unsigned long long)n);
    idm_status st = IDM_OK;
    size_t bytes = (size_t)n * sizeof(double);
    double *arrays[9] = {NULL};
    uint32_t *id = malloc((size_t)n * sizeof(uint32_t)), *leads = NULL;
    bool oom = !id;
    for (int k = 0; k < 9; k++)
        oom |= !(arrays[k] = malloc(bytes));
    double *x = arrays[0], *y = arrays[1], *vx = arrays[2], *vy = arrays[3], *r = arrays[4];
    double *xr = arrays[5], *yr = arrays[6], *fx = arrays[7], *fy = arrays[8];
    double proj[8], pref[2], run[16] = {0}, prep[PREP_STATE_LEN] = {0};
    idm_world *w = NULL;
    if (oom) {
        st = idm_fail(IDM_ERR_MEMORY, "out of memory loading checkpoint '%s' (%llu grains)", path,
                      (unsigned long long)n);
        goto done;
    }
    for (int k = 0; k < 10; k++) {
        int rc = get_array(f, names[k], k < 9 ? (void *)arrays[k] : (void *)id, n, k == 9);
        if (rc) {
            st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': dataset '%s' %s", path, names[k],
                          rc == -2 ? "fails its checksum (corrupt)" : "cannot be read");
            goto done;
        }
    }
    const char *small[] = {"projectile", "projectile_ref", prep_key ? "prep_state" : "run_state"};
    double *small_v[] = {proj, pref, prep_key ? prep : run};
    const hsize_t small_n[] = {8, 2, prep_key ? PREP_STATE_LEN : 16};
    for (int k = 0; k < 3; k++) {
        int rc = get_array(f, small[k], small_v[k], small_n[k], false);
        if (rc) {
            st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': dataset '%s' %s", path, small[k],
                          rc == -2 ? "fails its checksum (corrupt)" : "is missing or does not have its size");
            goto done;
        }
    }
    st = check_values(path, n, width, (const double *const *)arrays, id, proj, pref);
    if (st == IDM_OK)
        st = prep_key ? check_prep_state(path, prep, time) : check_run_state(path, n, run);
    if (st != IDM_OK)
        goto done;
    idm_params p = *params;
    if (prep_key)
        p.integration.dt = dt; /* each stage of a preparation has its own */
    /* the caller's thread count, not the saved one: a run is bitwise the same
     * on any (docs/model.md), so a resume may use more cores or fewer */
    st = idm_world_create(&w, &p, width, box_height, (int)n);
    for (uint64_t i = 0; st == IDM_OK && i < n; i++)
        st = idm_world_add_grain(w, x[i], y[i], vx[i], vy[i], r[i], id[i]);
    if (st != IDM_OK)
        goto wrap;
    if (proj[0] != 0) {
        /* density from the saved mass so that the mass is bit-identical */
        idm_world_set_projectile(w, proj[1], proj[2], proj[3], proj[4], 2.0 * proj[5], 1.0);
        idm__world_restore_projectile_mass(w, proj[6]);
    }
    idm__world_clock clock = {.time = time, .step = step, .kick_pending = kick != 0, .rebuilds = rebuilds};
    if (prep_key) { /* before the lists are made: their pair stiffnesses follow it */
        idm_world_set_stiffness_scale(w, prep[9]);
        idm_world_set_drag(w, prep[10]);
    }
    /* optional: checkpoints written before the leads were saved choose them afresh */
    const int64_t nlead = array_length(f, "lone_leads");
    if (nlead > 0) {
        if (nlead - 1 > (int64_t)n) { /* a lead is a grain, each at most once */
            st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': dataset 'lone_leads' has %lld leads for %llu grains", path,
                          (long long)(nlead - 1), (unsigned long long)n);
            goto done;
        }
        if (!(leads = malloc((size_t)nlead * sizeof *leads))) {
            st = idm_fail(IDM_ERR_MEMORY, "out of memory loading checkpoint '%s'", path);
            goto done;
        }
        int rc = get_array(f, "lone_leads", leads, (hsize_t)nlead, true);
        if (rc || leads[0] != (uint32_t)(nlead - 1)) {
            st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': dataset 'lone_leads' %s", path,
                          rc == -2 ? "fails its checksum (corrupt)" : rc ? "cannot be read" : "does not hold its count");
            goto done;
        }
    }
    /* optional: checkpoints from before rebuilds in place were sorted at their build */
    uint64_t since_sort = 0;
    if (H5Aexists(f, "rebuilds_since_sort") > 0 &&
        get_attr(f, "rebuilds_since_sort", H5T_NATIVE_UINT64, &since_sort)) {
        st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': attribute 'rebuilds_since_sort' cannot be read", path);
        goto done;
    }
    /* optional too: checkpoints before it did not count the rebuilds in place */
    const bool in_place_counted = H5Aexists(f, "rebuilds_in_place") > 0;
    if (in_place_counted && get_attr(f, "rebuilds_in_place", H5T_NATIVE_UINT64, &clock.rebuilds_in_place)) {
        st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': attribute 'rebuilds_in_place' cannot be read", path);
        goto done;
    }
    if (s) {
        s->rebuilds_in_place_unknown = !in_place_counted;
        /* optional: checkpoints from before it cannot be checked against the run resuming them */
        char *identity = get_attr_text(f, "run_identity");
        if (identity && strlen(identity) < sizeof s->identity)
            snprintf(s->identity, sizeof s->identity, "%s", identity);
        else
            s->identity[0] = '\0';
        free(identity);
        /* optional: checkpoints from before it leave the earlier binaries unknown */
        char *commits = get_attr_text(f, "program_commits");
        if (commits && strlen(commits) < sizeof s->commits && commits[0])
            snprintf(s->commits, sizeof s->commits, "%s", commits);
        else
            snprintf(s->commits, sizeof s->commits, "unknown@0");
        free(commits);
    }
    idm__world_restore_clock(w, &clock);
    st = idm__world_restore_neighbours(w, xr, yr, pref[0], pref[1], leads ? leads + 1 : NULL,
                                      leads ? (int)leads[0] : 0, since_sort);
    if (st != IDM_OK)
        goto wrap;
    idm__world_restore_forces(w, fx, fy, proj[7], run[14], (int)run[15]);
    if (idm_world_get_state(w).omega) {
        st = load_rotation(f, path, w);
        if (st != IDM_OK)
            goto done;
    }
    if (prep_key) {
        ps->stage = (int)prep[0];
        ps->stage_t0 = prep[1];
        ps->sim_time = prep[2];
        ps->steps = (uint64_t)prep[3];
        ps->t_sediment = prep[4];
        ps->steps_sediment = (uint64_t)prep[5];
        ps->t_harden = prep[6];
        ps->t_fall = prep[7];
        ps->wall_before = prep[8];
        goto done;
    }
    s->contact_started = run[0] != 0;
    s->t_contact = run[1];
    s->v_i = run[2];
    s->z_max = run[3];
    s->t_s = run[4];
    s->surface_y = run[5];
    s->x0 = run[6];
    s->series_bytes = (int64_t)run[7];
    s->rows = (int64_t)run[8];
    s->next_snapshot = run[9];
    s->snapshot_index = (int64_t)run[10];
    s->step_contact = (uint64_t)run[11];
    s->wall_before = run[12];
    s->touched_floor = run[13] != 0;
    goto done;
wrap: { /* a refusal from the world code: name the file */
    char msg[1024];
    snprintf(msg, sizeof msg, "%s", idm_last_error());
    st = idm_fail(st == IDM_ERR_MEMORY ? st : IDM_ERR_FORMAT, "checkpoint '%s': %s", path, msg);
}
done:
    for (int k = 0; k < 9; k++)
        free(arrays[k]);
    free(id);
    free(leads);
    if (st != IDM_OK) {
        idm_world_destroy(w);
        return st;
    }
    *out = w;
    return IDM_OK;
}

static idm_status load(const char *path, const idm_params *params, const char *prep_key, idm_world **out,
                       idm__run_state *s, idm__prep_state *ps)
{
    *out = NULL;
    idm_status st = check_seal(path);
    if (st != IDM_OK)
        return st;
    H5E_auto2_t func;
    void *data;
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl >= 0)
        H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, fapl >= 0 ? fapl : H5P_DEFAULT);
    if (fapl >= 0)
        H5Pclose(fapl);
    if (f < 0) {
        st = idm_fail(IDM_ERR_FORMAT, "cannot open checkpoint '%s': HDF5 cannot read it", path);
    } else {
        idm__run_state rs;
        idm__prep_state pq;
        memset(&rs, 0, sizeof rs);
        memset(&pq, 0, sizeof pq);
        st = load_open(path, params, f, prep_key, out, &rs, &pq);
        if (H5Fclose(f) < 0 && st == IDM_OK) {
            idm_world_destroy(*out);
            *out = NULL;
            st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': closing the file failed", path);
        }
        if (st == IDM_OK && s)
            *s = rs;
        if (st == IDM_OK && ps)
            *ps = pq;
    }
    H5Eset_auto2(H5E_DEFAULT, func, data);
    return st;
}

idm_status idm__checkpoint_load(const char *path, const idm_params *params, idm_world **out, idm__run_state *s)
{
    return load(path, params, NULL, out, s, NULL);
}

idm_status idm__checkpoint_load_prep(const char *path, const idm_params *params, const char *key, idm_world **out,
                                     idm__prep_state *s)
{
    return load(path, params, key, out, NULL, s);
}
