/* Impact-run checkpoints: HDF5 datasets of the world's arrays in their
 * current order, with checksums, plus the run state as attributes. Written
 * to a temporary name and renamed, so a kill during the write leaves the
 * previous checkpoint intact. */
#include "checkpoint.h"

#include <hdf5.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "impactdem/version.h"
#include "io/io_internal.h"

static herr_t put_attr_f64(hid_t obj, const char *name, double v)
{
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(obj, name, H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = a < 0 ? -1 : H5Awrite(a, H5T_NATIVE_DOUBLE, &v);
    if (a >= 0) H5Aclose(a);
    H5Sclose(sp);
    return e;
}

static herr_t put_attr_u64(hid_t obj, const char *name, uint64_t v)
{
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(obj, name, H5T_NATIVE_UINT64, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = a < 0 ? -1 : H5Awrite(a, H5T_NATIVE_UINT64, &v);
    if (a >= 0) H5Aclose(a);
    H5Sclose(sp);
    return e;
}

static int get_attr_f64(hid_t obj, const char *name, double *v)
{
    if (H5Aexists(obj, name) <= 0) return -1;
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    herr_t e = a < 0 ? -1 : H5Aread(a, H5T_NATIVE_DOUBLE, v);
    if (a >= 0) H5Aclose(a);
    return e < 0 ? -1 : 0;
}

static int get_attr_u64(hid_t obj, const char *name, uint64_t *v)
{
    if (H5Aexists(obj, name) <= 0) return -1;
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    herr_t e = a < 0 ? -1 : H5Aread(a, H5T_NATIVE_UINT64, v);
    if (a >= 0) H5Aclose(a);
    return e < 0 ? -1 : 0;
}

static herr_t put_f64(hid_t f, const char *name, const double *v, hsize_t n)
{
    hid_t sp = H5Screate_simple(1, &n, NULL);
    hid_t d = H5Dcreate2(f, name, H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = d < 0 ? -1 : H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
    if (e >= 0) e = put_attr_u64(d, "checksum", idm__fnv1a64_f64(v, (size_t)n));
    if (d >= 0) H5Dclose(d);
    H5Sclose(sp);
    return e;
}

static herr_t put_u32(hid_t f, const char *name, const uint32_t *v, hsize_t n)
{
    hid_t sp = H5Screate_simple(1, &n, NULL);
    hid_t d = H5Dcreate2(f, name, H5T_STD_U32LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = d < 0 ? -1 : H5Dwrite(d, H5T_NATIVE_UINT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
    if (e >= 0) e = put_attr_u64(d, "checksum", idm__fnv1a64_u32(v, (size_t)n));
    if (d >= 0) H5Dclose(d);
    H5Sclose(sp);
    return e;
}

/* Read a 1D dataset of exactly n values and verify its checksum. */
static int get_array(hid_t f, const char *name, hid_t type, void *v, hsize_t n, bool is_u32)
{
    if (H5Lexists(f, name, H5P_DEFAULT) <= 0) return -1;
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    if (d < 0) return -1;
    hid_t sp = H5Dget_space(d);
    hsize_t dims = 0;
    int ok = H5Sget_simple_extent_ndims(sp) == 1 && H5Sget_simple_extent_dims(sp, &dims, NULL) == 1 && dims == n;
    H5Sclose(sp);
    uint64_t sum = 0;
    if (ok) ok = H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) >= 0;
    if (ok) ok = get_attr_u64(d, "checksum", &sum) == 0;
    H5Dclose(d);
    if (!ok) return -1;
    uint64_t got = is_u32 ? idm__fnv1a64_u32(v, (size_t)n) : idm__fnv1a64_f64(v, (size_t)n);
    return got == sum ? 0 : -2;
}

idm_status idm__checkpoint_save(const char *path, const idm_world *w, const idm__run_state *s)
{
    char tmp[4096];
    if (!idm__temp_path(path, tmp, sizeof tmp))
        return idm_fail(IDM_ERR_IO, "checkpoint path too long: %s", path);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (f < 0)
        return idm_fail(IDM_ERR_IO, "cannot create checkpoint '%s' (folder missing or not writable?)", tmp);
    const hsize_t n = (hsize_t)w->n;
    herr_t e = 0;
    e |= put_attr_u64(f, "format_version", IDM_CHECKPOINT_FORMAT_VERSION);
    e |= put_attr_u64(f, "n", n);
    e |= put_attr_u64(f, "step", w->step);
    e |= put_attr_u64(f, "rebuilds", w->rebuilds);
    e |= put_attr_u64(f, "kick_pending", w->kick_pending);
    e |= put_attr_u64(f, "threads", (uint64_t)w->threads);
    e |= put_attr_f64(f, "time", w->time);
    e |= put_attr_f64(f, "width", w->width);
    e |= put_attr_f64(f, "box_height", w->box_height);
    e |= put_attr_f64(f, "dt", w->params.integration.dt);
    e |= put_f64(f, "x", w->x, n);
    e |= put_f64(f, "y", w->y, n);
    e |= put_f64(f, "vx", w->vx, n);
    e |= put_f64(f, "vy", w->vy, n);
    e |= put_f64(f, "r", w->r, n);
    /* forces as the step computed them, from half-step velocities: they
     * cannot be recomputed from the synchronised velocities saved here */
    e |= put_f64(f, "fx", w->fx, n);
    e |= put_f64(f, "fy", w->fy, n);
    e |= put_u32(f, "id", w->id, n);
    e |= put_f64(f, "x_ref", idm_world_reference_x(w), n);
    e |= put_f64(f, "y_ref", idm_world_reference_y(w), n);
    double pref[2];
    idm_world_projectile_reference(w, &pref[0], &pref[1]);
    const idm_projectile *p = &w->proj;
    double proj[8] = {p->active, p->x, p->y, p->vx, p->vy, p->r, p->m, p->fx};
    e |= put_f64(f, "projectile", proj, 8);
    e |= put_f64(f, "projectile_ref", pref, 2);
    double run[16] = {s->contact_started, s->t_contact, s->v_i, s->z_max, s->t_s, s->surface_y, s->x0,
                      (double)s->series_bytes, (double)s->rows, s->next_snapshot, (double)s->snapshot_index,
                      (double)s->step_contact, s->wall_before, s->touched_floor, p->fy, p->contacts};
    e |= put_f64(f, "run_state", run, 16);
    if (H5Fclose(f) < 0 || e < 0) {
        remove(tmp);
        return idm_fail(IDM_ERR_IO, "writing checkpoint '%s' failed (disk full?); the previous checkpoint is kept", path);
    }
    return idm__temp_commit(tmp, path, "checkpoint");
}

idm_status idm__checkpoint_load(const char *path, const idm_params *params, idm_world **out, idm__run_state *s)
{
    *out = NULL;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0)
        return idm_fail(IDM_ERR_FORMAT, "cannot open checkpoint '%s': missing, truncated or not HDF5", path);
    idm_status st = IDM_OK;
    uint64_t version = 0, n = 0, step = 0, rebuilds = 0, kick = 0, threads = 0;
    double time = 0, width = 0, box_height = 0, dt = 0;
    if (get_attr_u64(f, "format_version", &version) || get_attr_u64(f, "n", &n) || get_attr_u64(f, "step", &step) ||
        get_attr_u64(f, "rebuilds", &rebuilds) || get_attr_u64(f, "kick_pending", &kick) ||
        get_attr_u64(f, "threads", &threads) || get_attr_f64(f, "time", &time) || get_attr_f64(f, "width", &width) ||
        get_attr_f64(f, "box_height", &box_height) || get_attr_f64(f, "dt", &dt)) {
        H5Fclose(f);
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s' lacks its header attributes (not an impactdem checkpoint?)", path);
    }
    if (version != IDM_CHECKPOINT_FORMAT_VERSION) {
        H5Fclose(f);
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s' has format version %llu, this program reads %d", path,
                        (unsigned long long)version, IDM_CHECKPOINT_FORMAT_VERSION);
    }
    if (n == 0 || n > 100000000ULL || !(width > 0) || dt != params->integration.dt) {
        H5Fclose(f);
        return idm_fail(IDM_ERR_FORMAT, "checkpoint '%s' is inconsistent with this run (n = %llu, width %g, dt %g vs %g)",
                        path, (unsigned long long)n, width, dt, params->integration.dt);
    }
    size_t bytes = (size_t)n * sizeof(double);
    double *x = malloc(bytes), *y = malloc(bytes), *vx = malloc(bytes), *vy = malloc(bytes), *r = malloc(bytes);
    double *xr = malloc(bytes), *yr = malloc(bytes), *fx = malloc(bytes), *fy = malloc(bytes);
    uint32_t *id = malloc((size_t)n * sizeof(uint32_t));
    double proj[8], pref[2], run[16];
    idm_world *w = NULL;
    if (!x || !y || !vx || !vy || !r || !xr || !yr || !fx || !fy || !id) {
        st = idm_fail(IDM_ERR_MEMORY, "out of memory loading checkpoint '%s'", path);
        goto done;
    }
    const char *names[] = {"x", "y", "vx", "vy", "r", "x_ref", "y_ref", "fx", "fy"};
    double *arrays[] = {x, y, vx, vy, r, xr, yr, fx, fy};
    for (int k = 0; k < 9; k++) {
        int rc = get_array(f, names[k], H5T_NATIVE_DOUBLE, arrays[k], n, false);
        if (rc) {
            st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': dataset '%s' %s", path, names[k],
                          rc == -2 ? "fails its checksum (corrupt)" : "is missing or has the wrong size");
            goto done;
        }
    }
    if (get_array(f, "id", H5T_NATIVE_UINT32, id, n, true) || get_array(f, "projectile", H5T_NATIVE_DOUBLE, proj, 8, false) ||
        get_array(f, "projectile_ref", H5T_NATIVE_DOUBLE, pref, 2, false) ||
        get_array(f, "run_state", H5T_NATIVE_DOUBLE, run, 16, false)) {
        st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': the id, projectile or run-state dataset is missing or corrupt", path);
        goto done;
    }
    idm_params p = *params;
    p.integration.threads = (int)threads; /* bitwise resume needs the same thread count */
    st = idm_world_create(&w, &p, width, box_height, (int)n);
    if (st != IDM_OK)
        goto done;
    for (uint64_t i = 0; i < n; i++) {
        st = idm_world_add_grain(w, x[i], y[i], vx[i], vy[i], r[i], id[i]);
        if (st != IDM_OK) {
            st = idm_fail(IDM_ERR_FORMAT, "checkpoint '%s': grain %llu is invalid", path, (unsigned long long)i);
            goto done;
        }
    }
    if (proj[0] != 0) {
        /* density from the saved mass so that the mass is bit-identical */
        idm_world_set_projectile(w, proj[1], proj[2], proj[3], proj[4], 2.0 * proj[5], 1.0);
        w->proj.m = proj[6];
        w->proj.inv_m = 1.0 / proj[6];
    }
    w->time = time;
    w->step = step;
    w->kick_pending = kick != 0;
    w->rebuilds = rebuilds;
    st = idm_world_restore_neighbours(w, xr, yr, pref[0], pref[1]);
    if (st != IDM_OK)
        goto done;
    memcpy(w->fx, fx, bytes);
    memcpy(w->fy, fy, bytes);
    w->proj.fx = proj[7];
    w->proj.fy = run[14];
    w->proj.contacts = (int)run[15];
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
done:
    H5Fclose(f);
    free(x); free(y); free(vx); free(vy); free(r); free(xr); free(yr); free(fx); free(fy); free(id);
    if (st != IDM_OK) {
        idm_world_destroy(w);
        return st;
    }
    *out = w;
    return IDM_OK;
}
