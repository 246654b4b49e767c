/* The force points of a run (force_points.h): its window means at the
 * depths analysed (docs/analysis.md, "Window"), and force_points.json, the
 * cache of them and of the run's z(t), v(t) that a campaign commits in
 * place of the series. */
#include "analysis/force_points.h"

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis_internal.h"
#include "core/fail.h"
#include "impactdem/analyze.h"
#include "impactdem/impact.h"
#include "io/io_internal.h"
#include "run/run_folder.h"

bool idm__window_point(const idm_series *s, const idm_run *r, double z, double window, idm_force_point *p)
{
    if (r->delta < z)
        return false;
    const double w = window * r->d, t_end = r->t_s * (1 + 1e-9) + 1e-12;
    double sv2 = 0, sacc = 0, sz = 0;
    int rows = 0;
    for (int j = 0; j < s->n; j++) {
        if (s->t[j] < 0 || s->t[j] > t_end || !(s->v[j] > 0) || !(fabs(s->z[j] - z) < w))
            continue;
        sv2 += s->v[j] * s->v[j];
        sacc += s->f_y[j] / r->projectile_mass;
        sz += s->z[j];
        rows++;
    }
    if (rows == 0)
        return false;
    *p = (idm_force_point){-1, -1, -1, z, sv2 / rows, sacc / rows, sz / rows, rows};
    return true;
}

#define IDM__POINTS_FORMAT "impactdem force points 1"
enum { IDM__TRAJECTORY_ROWS = 400 };

/* A number printed to round-trip exactly (cJSON's own printing may drop the
 * last bit), null if not finite. */
static cJSON *idm__exact(double v)
{
    if (!isfinite(v))
        return cJSON_CreateNull();
    char text[40];
    snprintf(text, sizeof text, "%.17g", v);
    return cJSON_CreateRaw(text);
}

static cJSON *idm__number_array(const double *v, int total)
{
    cJSON *a = cJSON_CreateArray();
    for (int j = 0; a && j < total; j++)
        cJSON_AddItemToArray(a, idm__exact(v[j]));
    return a;
}

static cJSON *idm__kept_rows(const double *v, const unsigned char *keep, int total)
{
    cJSON *a = cJSON_CreateArray();
    for (int j = 0; a && j < total; j++)
        if (keep[j])
            cJSON_AddItemToArray(a, idm__exact(v[j]));
    return a;
}

/* The rows of the thinned z(t): every stride-th, the last (the stop), and
 * both rows around the first reach of IDM_ANALYSIS_SETTLE_FRACTION delta
 * and around the first v <= 0, so that t_99 and the first stop, linear
 * between those rows, come out of the cache as they do from the series. */
static unsigned char *idm__trajectory_rows(const idm_series *s, double delta)
{
    unsigned char *keep = calloc((size_t)(s->n > 0 ? s->n : 1), 1);
    if (!keep)
        return NULL;
    const int stride = s->n > IDM__TRAJECTORY_ROWS ? (s->n + IDM__TRAJECTORY_ROWS - 1) / IDM__TRAJECTORY_ROWS : 1;
    for (int j = 0; j < s->n; j += stride)
        keep[j] = 1;
    if (s->n > 0)
        keep[s->n - 1] = 1;
    for (int j = 0; j < s->n; j++)
        if (s->t[j] >= 0 && s->z[j] >= IDM_ANALYSIS_SETTLE_FRACTION * delta) {
            keep[j] = 1;
            keep[j > 0 ? j - 1 : 0] = 1;
            break;
        }
    double t_stop, z_stop;
    const int i = idm_series_first_stop(s->t, s->z, s->v, s->n, &t_stop, &z_stop);
    if (i > 0)
        keep[i] = keep[i - 1] = 1;
    return keep;
}

static bool idm__depth_in(double z, const double *depths, int n)
{
    for (int k = 0; k < n; k++)
        if (idm__same_value(z, depths[k]))
            return true;
    return false;
}

idm_status idm__points_save(const idm_run *run, double window, const double *depths_now, int n_now,
                            const idm_force_point *points_now, int n_points_now, const idm_series *s)
{
    /* The depths an earlier analysis with this window tried and this one did
     * not are kept with their points: an analysis at other depths adds to
     * the record instead of replacing it. */
    double depths[4 * IDM_ANALYSIS_MAX_DEPTHS];
    int n_depths = n_now < 4 * IDM_ANALYSIS_MAX_DEPTHS ? n_now : 4 * IDM_ANALYSIS_MAX_DEPTHS;
    if (n_depths > 0) /* (the arrays may be NULL when empty) */
        memcpy(depths, depths_now, (size_t)n_depths * sizeof *depths);
    const idm_force_point *points = points_now;
    int n_points = n_points_now;
    idm_force_point *merged = NULL;
    idm__cached_points old;
    idm_status st = idm__points_load(run, window, &old);
    if (st == IDM_ERR_MEMORY)
        return st;
    if (st == IDM_OK) {
        int extra = 0;
        for (int q = 0; q < old.n_depths; q++)
            extra += !idm__depth_in(old.depths[q], depths_now, n_now);
        if (extra > 0 && n_depths + extra <= 4 * IDM_ANALYSIS_MAX_DEPTHS) {
            merged = malloc((size_t)(n_points_now + old.n_points + 1) * sizeof *merged);
            if (!merged) {
                idm__cached_points_free(&old);
                return idm_fail(IDM_ERR_MEMORY, "no memory for %s", IDM__POINTS_FILE);
            }
            if (n_points_now > 0)
                memcpy(merged, points_now, (size_t)n_points_now * sizeof *merged);
            for (int q = 0; q < old.n_points; q++)
                if (!idm__depth_in(old.points[q].depth, depths_now, n_now))
                    merged[n_points++] = old.points[q];
            for (int q = 0; q < old.n_depths; q++)
                if (!idm__depth_in(old.depths[q], depths_now, n_now))
                    depths[n_depths++] = old.depths[q];
            points = merged;
        }
        idm__cached_points_free(&old);
    }
    cJSON *o = cJSON_CreateObject();
    if (!o) {
        free(merged);
        return idm_fail(IDM_ERR_MEMORY, "no memory for %s", IDM__POINTS_FILE);
    }
    cJSON_AddStringToObject(o, "format", IDM__POINTS_FORMAT);
    cJSON_AddStringToObject(o, "about", "window means of series.csv at the depths analysed (m), and z(t), v(t) "
                                        "thinned for fig. 1: what `analyze` uses when series.csv is gone");
    cJSON_AddItemToObject(o, "window_half_width_over_d", idm__exact(window));
    cJSON_AddItemToObject(o, "depths", idm__number_array(depths, n_depths));
    cJSON *pa = cJSON_AddArrayToObject(o, "points");
    for (int k = 0; pa && k < n_points; k++) {
        cJSON *p = cJSON_CreateObject();
        cJSON_AddItemToObject(p, "depth", idm__exact(points[k].depth));
        cJSON_AddItemToObject(p, "v2", idm__exact(points[k].v2));
        cJSON_AddItemToObject(p, "reduced_accel", idm__exact(points[k].reduced_accel));
        cJSON_AddItemToObject(p, "z_mean", idm__exact(points[k].z_mean));
        cJSON_AddNumberToObject(p, "rows", points[k].rows);
        cJSON_AddItemToArray(pa, p);
    }
    unsigned char *keep = idm__trajectory_rows(s, run->delta);
    cJSON *tr = cJSON_AddObjectToObject(o, "trajectory");
    if (tr && keep) {
        cJSON_AddItemToObject(tr, "t", idm__kept_rows(s->t, keep, s->n));
        cJSON_AddItemToObject(tr, "z", idm__kept_rows(s->z, keep, s->n));
        cJSON_AddItemToObject(tr, "v", idm__kept_rows(s->v, keep, s->n));
    }
    const bool kept = keep != NULL;
    free(keep);
    if (!kept) {
        free(merged);
        cJSON_Delete(o);
        return idm_fail(IDM_ERR_MEMORY, "no memory for %s", IDM__POINTS_FILE);
    }
    char *path = idm__path_join(run->dir, IDM__POINTS_FILE);
    st = path ? idm__write_json(path, o, "force points") : idm_fail(IDM_ERR_MEMORY, "no memory for paths");
    free(path);
    free(merged);
    cJSON_Delete(o);
    return st;
}

static int idm__json_doubles(const cJSON *a, double *out, int max)
{
    int n = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, a)
    {
        if (!cJSON_IsNumber(e) || n >= max)
            return -1;
        out[n++] = e->valuedouble;
    }
    return n;
}

idm_status idm__points_load(const idm_run *run, double window, idm__cached_points *out)
{
    memset(out, 0, sizeof *out);
    char *path;
    cJSON *o;
    idm_status st = idm__read_json(run->dir, IDM__POINTS_FILE, &path, &o);
    if (st != IDM_OK)
        return st;
    const cJSON *fmt = cJSON_GetObjectItemCaseSensitive(o, "format");
    const cJSON *win = cJSON_GetObjectItemCaseSensitive(o, "window_half_width_over_d");
    const cJSON *dep = cJSON_GetObjectItemCaseSensitive(o, "depths");
    const cJSON *pts = cJSON_GetObjectItemCaseSensitive(o, "points");
    const cJSON *tr = cJSON_GetObjectItemCaseSensitive(o, "trajectory");
    if (!cJSON_IsString(fmt) || strcmp(fmt->valuestring, IDM__POINTS_FORMAT) != 0 || !cJSON_IsNumber(win) ||
        !cJSON_IsArray(dep) || !cJSON_IsArray(pts)) {
        st = idm_fail(IDM_ERR_FORMAT, "%s: not an impactdem force points file", path);
        goto done;
    }
    if (!isnan(window) && !idm__same_value(win->valuedouble, window)) {
        st = idm_fail(IDM_ERR_FORMAT, "%s holds a window of %g d, not the %g d asked for", path, win->valuedouble,
                      window);
        goto done;
    }
    out->n_depths = idm__json_doubles(dep, out->depths, IDM_ANALYSIS_MAX_DEPTHS * 4);
    if (out->n_depths < 0) {
        st = idm_fail(IDM_ERR_FORMAT, "%s: bad 'depths'", path);
        goto done;
    }
    const int np = cJSON_GetArraySize(pts);
    out->points = calloc((size_t)(np > 0 ? np : 1), sizeof *out->points);
    if (!out->points) {
        st = idm_fail(IDM_ERR_MEMORY, "no memory for %s", path);
        goto done;
    }
    const cJSON *p;
    cJSON_ArrayForEach(p, pts)
    {
        static const char *keys[] = {"depth", "v2", "reduced_accel", "z_mean", "rows"};
        double v[5];
        for (int k = 0; k < 5; k++) {
            const cJSON *e = cJSON_GetObjectItemCaseSensitive(p, keys[k]);
            if (!cJSON_IsNumber(e)) {
                st = idm_fail(IDM_ERR_FORMAT, "%s: a point without a number '%s'", path, keys[k]);
                goto done;
            }
            v[k] = e->valuedouble;
        }
        idm_force_point *q = &out->points[out->n_points++];
        q->depth = v[0];
        q->v2 = v[1];
        q->reduced_accel = v[2];
        q->z_mean = v[3];
        q->rows = (int)v[4];
    }
    if (cJSON_IsObject(tr)) { /* optional: fig. 1 only */
        const cJSON *t = cJSON_GetObjectItemCaseSensitive(tr, "t"), *z = cJSON_GetObjectItemCaseSensitive(tr, "z");
        const cJSON *vv = cJSON_GetObjectItemCaseSensitive(tr, "v");
        const int n = cJSON_GetArraySize(t);
        if (n > 0 && cJSON_GetArraySize(z) == n && cJSON_GetArraySize(vv) == n) {
            idm_series *s = &out->trajectory;
            s->t = malloc((size_t)n * sizeof *s->t);
            s->z = malloc((size_t)n * sizeof *s->z);
            s->v = malloc((size_t)n * sizeof *s->v);
            if (!s->t || !s->z || !s->v) {
                st = idm_fail(IDM_ERR_MEMORY, "no memory for %s", path);
                goto done;
            }
            if (idm__json_doubles(t, s->t, n) == n && idm__json_doubles(z, s->z, n) == n &&
                idm__json_doubles(vv, s->v, n) == n)
                s->n = n;
        }
    }
done:
    cJSON_Delete(o);
    free(path);
    if (st != IDM_OK)
        idm__cached_points_free(out);
    return st;
}

void idm__cached_points_free(idm__cached_points *c)
{
    free(c->points);
    idm_series_free(&c->trajectory);
    memset(c, 0, sizeof *c);
}
