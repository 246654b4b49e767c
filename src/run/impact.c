/* One impact run: throw, integrate, record, stop, write (impact.h).
 *
 * The hot loop advances the world in blocks of one series interval; all
 * output (a CSV row, snapshots, checkpoints, progress) happens between
 * blocks, so its cost is O(N) every ~100 steps at most and never inside the
 * step. Synchronising velocities for a row (idm_world_sync) changes no bit
 * of the trajectory, so neither the row interval nor a checkpoint and
 * resume does.
 */
#include "impactdem/impact.h"

#include <cJSON.h>
#include <errno.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/fail.h"
#include "impactdem/version.h"
#include "run/checkpoint.h"
#include "io/io_internal.h"
#include "run/run_folder.h"
#include "run/snapshots.h"
#include "util/clock.h"
#include "util/progress.h"

/* wall time of one call of the stepping loop: how late a stop request may act */
#define MAX_CALL_SECONDS 0.1


static bool stop_requested(const idm_impact_options *o)
{
    return o->stop_requested && o->stop_requested(o->stop_ctx);
}

double idm_impact_touch_height(const idm_bed *bed, double x0, double R)
{
    double best = -INFINITY;
    for (int i = 0; i < bed->n; i++) {
        double dx = bed->x[i] - x0, reach = R + bed->r[i];
        if (fabs(dx) >= reach)
            continue;
        double y = bed->y[i] + sqrt(reach * reach - dx * dx);
        if (y > best)
            best = y;
    }
    return best;
}

int idm_series_maximum(const double *t, const double *z, int n, double *delta, double *t_s)
{
    int k = -1;
    for (int i = 0; i < n; i++)
        if (k < 0 || z[i] > z[k])
            k = i;
    *delta = k >= 0 ? z[k] : NAN;
    *t_s = k >= 0 ? t[k] : NAN;
    return k;
}

int idm_series_first_stop(const double *t, const double *z, const double *v, int n, double *t_stop,
                          double *z_stop)
{
    *t_stop = *z_stop = NAN;
    for (int i = 1; i < n; i++) {
        if (!(v[i] <= 0.0))
            continue;
        /* v[i - 1] > 0 >= v[i]: the fraction of the interval where v = 0 */
        const double f = v[i - 1] > 0.0 ? v[i - 1] / (v[i - 1] - v[i]) : 0.0;
        *t_stop = t[i - 1] + f * (t[i] - t[i - 1]);
        *z_stop = z[i - 1] + f * (z[i] - z[i - 1]);
        return i;
    }
    return -1;
}

typedef struct series {
    double *data; /* rows x 8 */
    int rows, cap;
} series;

enum { COLS = 8 };
static const char *COLUMN_NAMES = "t,z,v,a,f_x,f_y,contacts,grain_kinetic_energy";

static int series_push(series *s, const double *row)
{
    if (s->rows == s->cap) {
        int cap = s->cap ? 2 * s->cap : 4096;
        double *d = realloc(s->data, (size_t)cap * COLS * sizeof *d);
        if (!d)
            return -1;
        s->data = d;
        s->cap = cap;
    }
    memcpy(s->data + (size_t)s->rows * COLS, row, COLS * sizeof *row);
    s->rows++;
    return 0;
}

static void path_join(char *out, size_t size, const char *dir, const char *name)
{
    snprintf(out, size, "%s/%s", dir, name);
}

static idm_status write_series_h5(const char *path, const series *s)
{
    char tmp[4096];
    if (!idm__temp_path(path, tmp, sizeof tmp))
        return idm_fail(IDM_ERR_IO, "path too long: %s", path);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (f < 0)
        return idm_fail(IDM_ERR_IO, "cannot create '%s'", tmp);
    hsize_t dims[2] = {(hsize_t)s->rows, COLS};
    hid_t sp = H5Screate_simple(2, dims, NULL);
    hid_t d = H5Dcreate2(f, "series", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = d < 0 ? -1 : H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, s->data);
    if (d >= 0) {
        hid_t ts = H5Tcopy(H5T_C_S1);
        H5Tset_size(ts, strlen(COLUMN_NAMES) + 1);
        hid_t as = H5Screate(H5S_SCALAR);
        hid_t a = H5Acreate2(d, "columns", ts, as, H5P_DEFAULT, H5P_DEFAULT);
        if (a < 0 || H5Awrite(a, ts, COLUMN_NAMES) < 0) e = -1;
        if (a >= 0) H5Aclose(a);
        static const char units[] = "s,m,m/s,m/s^2,N,N,1,J";
        hid_t tu = H5Tcopy(H5T_C_S1);
        H5Tset_size(tu, sizeof units);
        hid_t a2 = H5Acreate2(d, "units", tu, as, H5P_DEFAULT, H5P_DEFAULT);
        if (a2 < 0 || H5Awrite(a2, tu, units) < 0) e = -1;
        if (a2 >= 0) H5Aclose(a2);
        H5Tclose(tu);
        H5Sclose(as);
        H5Tclose(ts);
        H5Dclose(d);
    }
    H5Sclose(sp);
    if (H5Fclose(f) < 0 || e < 0 || d < 0) {
        remove(tmp);
        return idm_fail(IDM_ERR_IO, "writing '%s' failed (disk full?)", path);
    }
    return idm__temp_commit(tmp, path, "series file");
}

static void add_params(cJSON *o, const idm_params *p)
{
    cJSON *par = cJSON_AddObjectToObject(o, "parameters");
    const char *sec, *key;
    char value[64], name[128];
    for (int i = 0; idm_params_entry(p, i, &sec, &key, value, sizeof value); i++) {
        snprintf(name, sizeof name, "%s.%s", sec, key);
        cJSON_AddStringToObject(par, name, value);
    }
}

static cJSON *summary_json(const idm_params *p, const idm_bed *bed, const idm_impact_options *o,
                           const idm_impact_result *r)
{
    cJSON *j = cJSON_CreateObject();
    cJSON_AddNumberToObject(j, "delta", r->delta);
    cJSON_AddNumberToObject(j, "t_s", r->t_s);
    cJSON_AddNumberToObject(j, "v_i", r->v_i);
    cJSON_AddNumberToObject(j, "v_i_requested", p->impact.impact_speed);
    cJSON_AddNumberToObject(j, "h", r->h);
    cJSON_AddNumberToObject(j, "H", r->H);
    cJSON_AddNumberToObject(j, "rise", r->rise);
    cJSON_AddNumberToObject(j, "z_final", r->z_final);
    cJSON_AddNumberToObject(j, "t_end", r->t_end);
    /* NaN (v never fell to 0) is written as null */
    if (isfinite(r->t_first_stop)) {
        cJSON_AddNumberToObject(j, "t_first_stop", r->t_first_stop);
        cJSON_AddNumberToObject(j, "z_first_stop", r->z_first_stop);
    } else {
        cJSON_AddNullToObject(j, "t_first_stop");
        cJSON_AddNullToObject(j, "z_first_stop");
    }
    cJSON_AddNumberToObject(j, "z_contact", r->z_contact);
    cJSON_AddNumberToObject(j, "d", p->impact.diameter);
    cJSON_AddNumberToObject(j, "rho_ratio", p->impact.density_ratio);
    cJSON_AddNumberToObject(j, "rho", p->impact.density_ratio * p->material.grain_density);
    cJSON_AddNumberToObject(j, "grain_density", p->material.grain_density);
    cJSON_AddNumberToObject(j, "grain_diameter", p->material.grain_diameter);
    cJSON_AddNumberToObject(j, "gravity", p->integration.gravity);
    cJSON_AddStringToObject(j, "mass_model", idm_mass_model_name(p->mass.model));
    cJSON_AddStringToObject(j, "stiffness", idm_stiffness_model_name(p->contact.stiffness));
    cJSON_AddNumberToObject(j, "projectile_mass", r->projectile_mass);
    cJSON_AddNumberToObject(j, "x0", r->x0);
    cJSON_AddNumberToObject(j, "tau_z", sqrt(p->impact.density_ratio * p->impact.diameter / p->integration.gravity));
    cJSON_AddNumberToObject(j, "V", sqrt(p->impact.density_ratio * p->integration.gravity * p->impact.diameter));
    cJSON_AddNumberToObject(j, "grains", r->grains);
    cJSON_AddNumberToObject(j, "steps", (double)r->steps);
    cJSON_AddNumberToObject(j, "rebuilds", (double)r->rebuilds);
    if (r->rebuilds_in_place >= 0)
        cJSON_AddNumberToObject(j, "rebuilds_in_place", (double)r->rebuilds_in_place);
    else
        cJSON_AddNullToObject(j, "rebuilds_in_place");
    cJSON_AddNumberToObject(j, "rows", r->rows);
    cJSON_AddNumberToObject(j, "wall_seconds", r->wall_seconds);
    cJSON_AddNumberToObject(j, "ns_per_particle_step", r->ns_per_particle_step);
    cJSON_AddNumberToObject(j, "threads", r->threads);
    cJSON_AddBoolToObject(j, "touched_floor", r->touched_floor);
    cJSON_AddStringToObject(j, "stop_reason", r->stop_reason);
    cJSON_AddStringToObject(j, "program_version", IDM_VERSION_STRING);
    cJSON_AddStringToObject(j, "program_commit", idm_source_commit); /* of the binary that finished the run */
    cJSON *segs = cJSON_AddArrayToObject(j, "program_commits"); /* every binary that made it, oldest first */
    for (const char *e = r->program_commits; *e;) {
        const char *at = strchr(e, '@'), *end = strchr(e, ',');
        if (!end)
            end = e + strlen(e);
        if (at && at < end) {
            cJSON *one = cJSON_CreateObject();
            char name[64];
            snprintf(name, sizeof name, "%.*s", (int)(at - e), e);
            cJSON_AddStringToObject(one, "commit", name);
            cJSON_AddNumberToObject(one, "from_step", strtod(at + 1, NULL));
            cJSON_AddItemToArray(segs, one);
        }
        e = *end ? end + 1 : end;
    }
    cJSON *b = cJSON_AddObjectToObject(j, "bed");
    cJSON_AddStringToObject(b, "file", o->bed_path ? o->bed_path : "");
    cJSON_AddNumberToObject(b, "grains", bed->n);
    cJSON_AddNumberToObject(b, "width", bed->width);
    cJSON_AddNumberToObject(b, "surface_y", bed->props.surface_y);
    cJSON_AddNumberToObject(b, "packing_fraction", bed->props.packing_fraction);
    cJSON_AddNumberToObject(b, "seed", (double)bed->prov.seed);
    if (bed->omega) /* a frictional packing (a frictionless bed's summary as before) */
        cJSON_AddNumberToObject(b, "friction_mu", bed->params.friction.mu);
    cJSON_AddStringToObject(b, "created", bed->prov.created);
    cJSON_AddStringToObject(b, "protocol", bed->prov.protocol);
    cJSON_AddStringToObject(b, "program_version", bed->prov.program_version);
    char differ[900];
    if (idm_bed_params_differences(bed, p, differ, sizeof differ) > 0) /* only with bed_may_differ */
        cJSON_AddStringToObject(b, "parameters_differ", differ);
    add_params(j, p);
    return j;
}

static void write_failure(const char *dir, const idm_params *p, const idm_bed *bed, const idm_impact_options *o,
                          const idm_impact_result *r, idm_status st, const char *message)
{
    char path[4096];
    path_join(path, sizeof path, dir, "failed.json");
    cJSON *j = summary_json(p, bed, o, r);
    cJSON_AddStringToObject(j, "error", idm_status_name(st));
    cJSON_AddStringToObject(j, "reason", message);
    idm__write_json_sealed(path, j, "failure record");
    cJSON_Delete(j);
}

/* Before the first contact: how many steps (1 to max) the projectile may
 * fall in one call with no chance of touching a grain: its gap to the
 * highest grain top, less two skins, against the distance it and the
 * fastest grain can close in that time. A call of k steps gives the bits
 * of k calls of one (idm_world_advance), so the first contact, met in a
 * call of one step, is found at the same step as stepping one at a time,
 * and a throw from its drop height costs its fall in fused steps. */
static uint64_t free_fall_steps(const idm_world *w, uint64_t max, double dt, double g, double skin)
{
    const idm_world_state ws = idm_world_get_state(w);
    double top = -INFINITY, v2 = 0.0;
    /* comparisons, not fmax calls: this runs at each of the last ~3,000 steps before contact */
    for (int i = 0; i < ws.n; i++) {
        const double t = ws.y[i] + ws.r[i], u = ws.vx[i] * ws.vx[i] + ws.vy[i] * ws.vy[i];
        top = t > top ? t : top; /* a NaN is skipped, as fmax skips it */
        v2 = u > v2 ? u : v2;
    }
    const double gap = ws.proj.y - ws.proj.r - top - 2.0 * skin, closing = fmax(0.0, -ws.proj.vy) + sqrt(v2);
    uint64_t k = max;
    for (; k > 1; k /= 2) {
        const double t = (double)k * dt;
        if (closing * t + 0.5 * g * t * t < gap) /* false for NaN */
            break;
    }
    return k;
}

/* LAMMPS dump frame (custom: id type x y z radius vx vy, and omegaz with
 * friction: OVITO colours by it), appended. */
static void append_dump(FILE *f, const idm_world *w, uint64_t step)
{
    const idm_world_state ws = idm_world_get_state(w);
    const bool spins = ws.omega != NULL;
    fprintf(f, "ITEM: TIMESTEP\n%llu\nITEM: NUMBER OF ATOMS\n%d\nITEM: BOX BOUNDS ff ff pp\n",
            (unsigned long long)step, ws.n + (ws.proj.active ? 1 : 0));
    double ymax = 0;
    for (int i = 0; i < ws.n; i++)
        ymax = fmax(ymax, ws.y[i] + ws.r[i]);
    if (ws.proj.active)
        ymax = fmax(ymax, ws.proj.y + ws.proj.r);
    fprintf(f, "0 %.9g\n0 %.9g\n-0.0005 0.0005\nITEM: ATOMS id type x y z radius vx vy%s\n", ws.width, ymax,
            spins ? " omegaz" : "");
    for (int i = 0; i < ws.n; i++) {
        fprintf(f, "%u 1 %.9g %.9g 0 %.6g %.6g %.6g", ws.id[i] + 1, ws.x[i], ws.y[i], ws.r[i], ws.vx[i], ws.vy[i]);
        if (spins)
            fprintf(f, " %.6g", ws.omega[i]);
        fputc('\n', f);
    }
    if (ws.proj.active) {
        fprintf(f, "%d 2 %.9g %.9g 0 %.6g %.6g %.6g", ws.n + 1, ws.proj.x, ws.proj.y, ws.proj.r, ws.proj.vx,
                ws.proj.vy);
        if (spins)
            fprintf(f, " %.6g", ws.proj.omega);
        fputc('\n', f);
    }
}

/* The content of a bed (its grains, box and size, a frictional bed's
 * spins and contacts), hashed for a run's identity: another bed of the
 * same size and width has another one. A frictionless bed's hash is what
 * it always was. */
static uint64_t bed_content_hash(const idm_bed *bed)
{
    uint64_t h = IDM__FNV_OFFSET;
    const double box[2] = {bed->width, bed->box_height};
    h = idm__fnv1a64_bytes(h, &bed->n, sizeof bed->n);
    h = idm__fnv1a64_bytes(h, box, sizeof box);
    const double *arrays[] = {bed->x, bed->y, bed->vx, bed->vy, bed->r};
    for (int k = 0; k < 5; k++)
        h = idm__fnv1a64_bytes(h, arrays[k], (size_t)bed->n * sizeof(double));
    h = idm__fnv1a64_bytes(h, bed->id, (size_t)bed->n * sizeof *bed->id);
    if (bed->omega) {
        h = idm__fnv1a64_bytes(h, bed->theta, (size_t)bed->n * sizeof(double));
        h = idm__fnv1a64_bytes(h, bed->omega, (size_t)bed->n * sizeof(double));
        h = idm__fnv1a64_bytes(h, bed->contacts, bed->n_contacts * IDM_CONTACT_RECORD * sizeof(double));
    }
    return h;
}

/* What a run is, as a checkpoint records it: its bed's content and every
 * parameter but the three that change no result (the thread count, the
 * checkpoint interval and the snapshot interval: a run is bitwise the same
 * with any of them). A resume must match it line for line. */
static bool run_identity(const idm_params *p, const idm_bed *bed, char *out, size_t size)
{
    size_t used = 0;
    int k = snprintf(out, size, "bed.content = fnv1a64:%016llx\nbed.grain_count = %d\nbed.box_width = %.17g\n",
                     (unsigned long long)bed_content_hash(bed), bed->n, bed->width);
    if (k < 0 || (size_t)k >= size)
        return false;
    used = (size_t)k;
    const char *section, *key;
    char value[64];
    for (int i = 0; idm_params_entry(p, i, &section, &key, value, sizeof value); i++) {
        if ((strcmp(section, "integration") == 0 && strcmp(key, "threads") == 0) ||
            (strcmp(section, "impact") == 0 &&
             (strcmp(key, "checkpoint_minutes") == 0 || strcmp(key, "snapshot_interval") == 0)))
            continue;
        /* a key at the value the versions before it had is left out, so
         * that their checkpoints still match; the frictional contact's
         * rules also where nothing has friction (they change no result) */
        const char *absent = idm_params_entry_absent_value(i);
        if ((absent && strcmp(value, absent) == 0) ||
            (idm_params_friction_rule(section, key) && !idm_params_friction_on(p)))
            continue;
        k = snprintf(out + used, size - used, "%s.%s = %s\n", section, key, value);
        if (k < 0 || (size_t)k >= size - used)
            return false;
        used += (size_t)k;
    }
    return true;
}

/* The rows of series.csv up to `bytes` (the checkpoint's length), read
 * without changing the file: a resume refused later leaves it whole. */
static idm_status read_series_prefix(const char *path, int64_t bytes, series *s)
{
    FILE *in = idm__input_fopen(path, "series");
    if (!in)
        return IDM_ERR_ARGUMENT;
    struct stat sb;
    if (fstat(fileno(in), &sb) != 0 || sb.st_size < bytes) {
        fclose(in);
        return idm_fail(IDM_ERR_FORMAT, "'%s' is shorter (%lld bytes) than at its checkpoint (%lld bytes)", path,
                        (long long)sb.st_size, (long long)bytes);
    }
    char line[1024];
    int64_t used = 0;
    bool header = true;
    while (used < bytes && fgets(line, sizeof line, in)) {
        used += (int64_t)strlen(line);
        if (header) {
            header = false;
            continue;
        }
        double row[COLS];
        if (sscanf(line, "%lg,%lg,%lg,%lg,%lg,%lg,%lg,%lg", &row[0], &row[1], &row[2], &row[3], &row[4], &row[5],
                   &row[6], &row[7]) == COLS &&
            series_push(s, row) != 0) {
            fclose(in);
            return idm_fail(IDM_ERR_MEMORY, "out of memory for the time series");
        }
    }
    fclose(in);
    return used == bytes ? IDM_OK
                         : idm_fail(IDM_ERR_FORMAT, "'%s' does not end a row at its checkpointed length", path);
}

/* Whether out_dir may be used as asked (run_folder.h); the message names
 * the folder, what it holds and what to do. */
static idm_status check_folder(const idm_impact_options *o)
{
    char why[1200];
    const idm__folder_state state = idm__run_folder_state(o->out_dir, why, sizeof why);
    if (state == IDM__RUN_BLOCKED)
        return idm_fail(IDM_ERR_ARGUMENT, "run folder '%s': %s", o->out_dir, why);
    if (o->resume) {
        switch (state) {
        case IDM__RUN_INTERRUPTED: return IDM_OK;
        case IDM__RUN_NONE:
            return idm_fail(IDM_ERR_ARGUMENT, "--resume: no checkpoint.h5 in '%s': nothing to resume (run it without "
                                              "--resume)", o->out_dir);
        case IDM__RUN_FINISHED:
            return idm_fail(IDM_ERR_ARGUMENT, "--resume: %s: nothing to resume", why);
        case IDM__RUN_DAMAGED:
            return idm_fail(IDM_ERR_ARGUMENT, "--resume: %s; nothing to resume", why);
        default:
            return idm_fail(IDM_ERR_ARGUMENT, "--resume: %s: nothing to resume; --overwrite runs it again", why);
        }
    }
    if (state == IDM__RUN_NONE || o->overwrite)
        return IDM_OK;
    if (state == IDM__RUN_DAMAGED)
        return idm_fail(IDM_ERR_ARGUMENT, "--out '%s' holds a run whose summary is damaged (%s): it is kept; give "
                                          "--overwrite to run it again, or another --out", o->out_dir, why);
    return idm_fail(IDM_ERR_ARGUMENT, "--out %s: it is kept; give %s--overwrite to replace it, or another --out", why,
                    state == IDM__RUN_INTERRUPTED ? "--resume to continue it, " : "");
}

idm_status idm_impact_run(const idm_params *p, const idm_bed *bed, const idm_impact_options *o, idm_impact_result *r)
{
    memset(r, 0, sizeof *r);
    const double t_wall0 = idm_clock_seconds();
    const double g = p->integration.gravity, dt = p->integration.dt, dg = p->material.grain_diameter;
    const double d = p->impact.diameter, R = 0.5 * d;
    const double rho = p->impact.density_ratio * p->material.grain_density;
    char path_series[4096], path_ckpt[4096], path_summary[4096], path_failed[4096], path_frames[4096];
    path_join(path_series, sizeof path_series, o->out_dir, "series.csv");
    path_join(path_ckpt, sizeof path_ckpt, o->out_dir, "checkpoint.h5");
    path_join(path_summary, sizeof path_summary, o->out_dir, "summary.json");
    path_join(path_failed, sizeof path_failed, o->out_dir, "failed.json");
    path_join(path_frames, sizeof path_frames, o->out_dir, "frames");

    /* everything is checked before anything in out_dir is touched */
    if (o->resume && o->overwrite)
        return idm_fail(IDM_ERR_ARGUMENT, "--resume and --overwrite exclude each other");
    if (!(d < bed->width))
        return idm_fail(IDM_ERR_CONFIG, "projectile diameter %g m is not smaller than the box width %g m", d, bed->width);
    const double x0 = p->impact.x0 * bed->width;
    if (x0 - R < 0 || x0 + R > bed->width)
        return idm_fail(IDM_ERR_CONFIG, "impact.x0 = %g puts the projectile (d = %g m) across a wall", p->impact.x0, d);
    idm_status st = o->bed_may_differ ? IDM_OK : idm_bed_check_params(bed, p);
    if (st != IDM_OK) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", idm_last_error());
        return idm_fail(st, "impact on bed '%s': %s (drop the --config or --set value, prepare a bed with it, or "
                            "give --bed-differs for a study on this packing)", o->bed_path ? o->bed_path : "", msg);
    }
    if ((st = check_folder(o)) != IDM_OK)
        return st;

    idm_world *w = NULL;
    idm__run_state rs;
    memset(&rs, 0, sizeof rs);
    if (!run_identity(p, bed, rs.identity, sizeof rs.identity))
        return idm_fail(IDM_ERR_MEMORY, "the run's identity does not fit its buffer");
    series s = {0};
    FILE *csv = NULL, *dump = NULL;
    char text[256] = "";
    const char *stop = NULL;
    if (o->resume) {
        char identity[sizeof rs.identity];
        memcpy(identity, rs.identity, sizeof identity);
        st = idm__checkpoint_load(path_ckpt, p, &w, &rs);
        if (st != IDM_OK)
            return st == IDM_ERR_IO ? IDM_ERR_ARGUMENT : st;
        const idm_world_state ws = idm_world_get_state(w);
        if (ws.n != bed->n || ws.width != bed->width) {
            /* the checkpoint is a whole world: resumed on it, the run would
             * be reported as run on a bed it never saw */
            idm_status e = idm_fail(IDM_ERR_CONFIG, "checkpoint '%s' holds %d grains in a %g m box, the bed of this "
                                    "run %d grains in %g m: it belongs to another bed", path_ckpt, ws.n, ws.width,
                                    bed->n, bed->width);
            idm_world_destroy(w);
            return e;
        }
        if (!rs.identity[0] || strcmp(rs.identity, identity) != 0) {
            char diff[900];
            if (rs.identity[0])
                idm__key_differences(rs.identity, identity, diff, sizeof diff);
            idm_world_destroy(w);
            if (!rs.identity[0])
                return idm_fail(IDM_ERR_CONFIG, "checkpoint '%s' was written before checkpoints kept their run's "
                                                "identity (bed and parameters): it cannot be checked against this "
                                                "run; start the run again with --overwrite", path_ckpt);
            return idm_fail(IDM_ERR_CONFIG, "checkpoint '%s' is of another run (%s): resume with the run's own bed and "
                                            "arguments, or start again with --overwrite", path_ckpt, diff);
        }
        /* the rows written up to the checkpoint, read before the file is cut */
        if ((st = read_series_prefix(path_series, rs.series_bytes, &s)) != IDM_OK || s.rows != rs.rows) {
            if (st == IDM_OK)
                st = idm_fail(IDM_ERR_FORMAT, "'%s' has %d rows where the checkpoint expects %lld", path_series,
                              s.rows, (long long)rs.rows);
            idm_world_destroy(w);
            free(s.data);
            return st;
        }
        if (truncate(path_series, (off_t)rs.series_bytes) != 0) { /* drop the rows written after the checkpoint */
            idm_world_destroy(w);
            free(s.data);
            return idm_fail(IDM_ERR_IO, "cannot truncate '%s' to its checkpointed length: %s", path_series, strerror(errno));
        }
        csv = fopen(path_series, "a");
    } else {
        idm_params wp = *p;
        st = idm_bed_to_world(bed, &wp, &w);
        if (st != IDM_OK)
            return st;
        if ((st = idm__make_dir(o->out_dir, false)) != IDM_OK) {
            idm_world_destroy(w);
            return st;
        }
        if (o->overwrite) { /* asked for: the run the folder held is replaced (the summary first) */
            remove(path_summary);
            remove(path_failed);
            remove(path_ckpt);
            char stale[4300]; /* a folder holds one run: no frames or movie of an earlier one */
            snprintf(stale, sizeof stale, "%s/%s", path_frames, IDM_FRAMES_FILE);
            remove(stale);
            path_join(stale, sizeof stale, o->out_dir, IDM_MOVIE_FILE);
            remove(stale);
        }
        double y_touch = idm_impact_touch_height(bed, x0, R);
        if (!isfinite(y_touch))
            y_touch = R; /* an empty column: it would touch the floor */
        const double gap = p->impact.gap * dg, vi = p->impact.impact_speed;
        double v2 = vi * vi - 2.0 * g * gap;
        double v_start = v2 > 0 ? sqrt(v2) : 0.0;
        double start_gap = v2 > 0 ? gap : vi * vi / (2.0 * g); /* slow throws start from their drop height */
        idm_world_set_projectile(w, x0, y_touch + start_gap, 0.0, -v_start, d, rho);
        rs.surface_y = bed->props.surface_y;
        rs.x0 = x0;
        rs.z_max = -INFINITY;
        rs.next_snapshot = 0.0;
        csv = fopen(path_series, "w");
        if (csv)
            fprintf(csv, "%s\n", COLUMN_NAMES);
    }
    if (!csv) {
        idm_world_destroy(w);
        free(s.data);
        return idm_fail(IDM_ERR_IO, "cannot write '%s': %s", path_series, strerror(errno));
    }
    const bool snapshots = p->impact.snapshot_interval > 0;
    idm__snapshots *snap = NULL;
    if (snapshots && (st = idm__make_dir(path_frames, false)) != IDM_OK)
        goto finish;
    const idm__snapshot_options so = {o->out_dir, o->view, o->png, o->movie, o->resume};
    if (snapshots && (st = idm__snapshots_open(p, bed, &so, w, rs.snapshot_index, &snap)) != IDM_OK)
        goto finish;
    if (snapshots && o->dump) {
        char dp[4200];
        path_join(dp, sizeof dp, path_frames, "dump.lammpstrj");
        dump = fopen(dp, o->resume ? "a" : "w");
    }
    r->projectile_mass = idm_world_get_state(w).proj.m;
    r->x0 = rs.x0;
    r->grains = idm_world_get_state(w).n;

    /* this binary from here on: a resumed run lists the ones before it too */
    idm__run_commits_add(rs.commits, sizeof rs.commits, idm_source_commit, idm_world_get_state(w).step);
    idm_progress prog;
    idm_progress_init(&prog, o->quiet);
    const uint64_t row_steps = (uint64_t)fmax(1.0, floor(p->impact.series_interval / dt + 0.5));
    const double tau_z = sqrt(p->impact.density_ratio * d / g);
    double t_last_ckpt = idm_clock_seconds();
    const uint64_t step_start = idm_world_get_state(w).step;
    double step_wall = 0.0; /* wall seconds per step in the last call */
    for (;;) {
        idm_world_state ws = idm_world_get_state(w);
        /* until the first contact, one step at a time near the bed, so t = 0 is exact to a step */
        uint64_t chunk = rs.contact_started ? row_steps - (ws.step - rs.step_contact) % row_steps
                                            : free_fall_steps(w, row_steps, dt, g, p->integration.skin * dg);
        if (o->stop_at_step && ws.step + chunk > o->stop_at_step && ws.step < o->stop_at_step)
            chunk = o->stop_at_step - ws.step;
        /* a stop request is acted on between calls: each is kept to ~0.1 s of wall
         * time, whatever the bed, the threads or the machine's load (a call
         * of k steps gives the bits of k calls of one: no result changes) */
        if (step_wall > 0.0 && (double)chunk * step_wall > MAX_CALL_SECONDS)
            chunk = (uint64_t)fmax(1.0, MAX_CALL_SECONDS / step_wall);
        const double t_call = idm_clock_seconds();
        st = idm_world_advance(w, chunk);
        step_wall = (idm_clock_seconds() - t_call) / (double)chunk;
        if (st != IDM_OK)
            break;
        idm_world_sync(w);
        ws = idm_world_get_state(w);
        bool falling = false; /* no row before the first contact; a checkpoint or a stop request may still come */
        if (!rs.contact_started) {
            if (ws.proj.contacts == 0) {
                if (ws.time > 10.0) {
                    st = idm_fail(IDM_ERR_UNSTABLE, "the projectile never touched the bed");
                    break;
                }
                falling = true;
            } else {
                rs.contact_started = 1;
                rs.t_contact = ws.time;
                rs.step_contact = ws.step;
                rs.v_i = -ws.proj.vy;
            }
        }
        const double t = ws.time - rs.t_contact;
        const bool on_row = !falling && (ws.step - rs.step_contact) % row_steps == 0;
        if (on_row) {
            const idm_projectile *pj = &ws.proj;
            double z = rs.surface_y - (pj->y - pj->r);
            double v = -pj->vy;
            double a = g - pj->fy * pj->inv_m; /* downward acceleration */
            double row[COLS] = {t, z, v, a, pj->fx, pj->fy, (double)pj->contacts, idm_world_kinetic_energy(w)};
            if (series_push(&s, row) != 0) {
                st = idm_fail(IDM_ERR_MEMORY, "out of memory for the time series");
                break;
            }
            fprintf(csv, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%.17g\n", t, z, v, a, pj->fx, pj->fy, pj->contacts,
                    row[7]);
            if (z > rs.z_max) {
                rs.z_max = z;
                rs.t_s = t;
            }
            if (pj->y - pj->r < 0.5 * dg)
                rs.touched_floor = 1;
            if (snapshots && t >= rs.next_snapshot) {
                if ((st = idm__snapshots_take(snap, w, t, z, v)) != IDM_OK)
                    break;
                if (dump)
                    append_dump(dump, w, ws.step);
                rs.snapshot_index++;
                rs.next_snapshot += p->impact.snapshot_interval;
            }
            snprintf(text, sizeof text, "t=%.1fms z=%.2fmm v=%.3fm/s %.1fMps/s", 1e3 * t, 1e3 * z, v,
                     (double)(ws.step - step_start) * ws.n / 1e6 / fmax(1e-9, idm_clock_seconds() - t_wall0));
            idm_progress_update(&prog, fmin(1.0, t / (2.5 * tau_z)), text, false);
            if (o->on_row)
                o->on_row(o->on_row_ctx, t);
            if (t - rs.t_s >= p->impact.stop_hold && fabs(v) < p->impact.stop_speed) {
                stop = "rest: maximum depth unchanged for impact.stop_hold and speed below impact.stop_speed";
                break;
            }
            if (t >= p->impact.max_time) {
                stop = "time limit impact.max_time reached before the stop rule";
                break;
            }
        }
        bool want_ckpt = p->impact.checkpoint_minutes > 0 &&
                         idm_clock_seconds() - t_last_ckpt >= 60.0 * p->impact.checkpoint_minutes;
        bool killed = o->stop_at_step && ws.step >= o->stop_at_step;
        if (want_ckpt || killed || stop_requested(o)) {
            fflush(csv);
            fsync(fileno(csv));
            rs.series_bytes = (int64_t)ftell(csv);
            rs.rows = s.rows;
            rs.wall_before += idm_clock_seconds() - t_wall0;
            st = idm__checkpoint_save(path_ckpt, w, &rs);
            rs.wall_before -= idm_clock_seconds() - t_wall0;
            t_last_ckpt = idm_clock_seconds();
            if (st != IDM_OK)
                break;
            if (killed || stop_requested(o)) {
                st = idm_fail(IDM_ERR_INTERRUPTED, "stopped at step %llu after a checkpoint; continue with --resume",
                              (unsigned long long)ws.step);
                break;
            }
        }
    }
    idm_progress_update(&prog, 1.0, text, true);
    idm_progress_done(&prog);

finish:
    if (csv) {
        fflush(csv);
        fclose(csv);
    }
    if (dump)
        fclose(dump);
    const idm_world_stats stats = idm_world_get_stats(w);
    r->steps = idm_world_get_state(w).step;
    r->rebuilds = stats.rebuilds;
    r->threads = stats.threads;
    snprintf(r->program_commits, sizeof r->program_commits, "%s", rs.commits);
    r->rebuilds_in_place = rs.rebuilds_in_place_unknown ? -1 : (int64_t)stats.rebuilds_in_place;
    r->rows = s.rows;
    r->wall_seconds = rs.wall_before + idm_clock_seconds() - t_wall0;
    const int grains = idm_world_get_state(w).n;
    r->ns_per_particle_step = r->steps && grains ? 1e9 * r->wall_seconds / ((double)r->steps * grains) : 0.0;
    r->v_i = rs.v_i;
    r->touched_floor = rs.touched_floor != 0;
    r->t_first_stop = r->z_first_stop = r->z_contact = NAN;
    if (s.rows > 0) {
        double *tt = malloc((size_t)s.rows * sizeof *tt), *zz = malloc((size_t)s.rows * sizeof *zz);
        double *vv = malloc((size_t)s.rows * sizeof *vv);
        if (tt && zz && vv) {
            for (int i = 0; i < s.rows; i++) {
                tt[i] = s.data[(size_t)i * COLS];
                zz[i] = s.data[(size_t)i * COLS + 1];
                vv[i] = s.data[(size_t)i * COLS + 2];
            }
            idm_series_maximum(tt, zz, s.rows, &r->delta, &r->t_s);
            idm_series_first_stop(tt, zz, vv, s.rows, &r->t_first_stop, &r->z_first_stop);
            r->z_contact = zz[0];
            r->z_final = zz[s.rows - 1];
            r->t_end = tt[s.rows - 1];
        }
        free(tt);
        free(zz);
        free(vv);
    }
    r->h = r->v_i * r->v_i / (2.0 * g);
    r->H = r->h + r->delta;
    r->rise = r->delta - r->z_final;
    snprintf(r->stop_reason, sizeof r->stop_reason, "%s", stop ? stop : idm_last_error());
    if (st == IDM_OK) {
        char h5[4096];
        path_join(h5, sizeof h5, o->out_dir, "series.h5");
        st = write_series_h5(h5, &s);
        if (st == IDM_OK) {
            cJSON *j = summary_json(p, bed, o, r);
            st = idm__write_json_sealed(path_summary, j, "run summary");
            cJSON_Delete(j);
        }
        if (st == IDM_OK)
            remove(path_ckpt); /* finished: the summary supersedes it */
    }
    r->frames = rs.snapshot_index;
    idm_status movie_st = idm__snapshots_close(snap, st == IDM_OK, &r->movie);
    if (st == IDM_OK && movie_st != IDM_OK) {
        /* the run's results are written; only its pictures failed */
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", idm_last_error());
        idm_fail(movie_st, "the run finished (summary.json is written), its snapshots did not: %s", msg);
        free(s.data);
        idm_world_destroy(w);
        return movie_st;
    }
    if (st != IDM_OK && st != IDM_ERR_INTERRUPTED) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", idm_last_error());
        write_failure(o->out_dir, p, bed, o, r, st, msg);
        idm_fail(st, "%s", msg);
    }
    free(s.data);
    idm_world_destroy(w);
    return st;
}
