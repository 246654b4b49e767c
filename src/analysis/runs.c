/* Reading a sweep: finding run folders, summary.json (cJSON) and series.csv
 * (runs.h). */
#include "impactdem/runs.h"

#include <cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "analysis/analysis_internal.h"
#include "core/fail.h"
#include "io/io_internal.h"
#include "run/run_folder.h"

#define IDM__MAX_WALK_DEPTH 12

static bool idm__is_file(const char *dir, const char *name)
{
    char *p = idm__path_join(dir, name);
    struct stat st;
    bool r = p && stat(p, &st) == 0 && S_ISREG(st.st_mode);
    free(p);
    return r;
}

typedef struct idm__strlist {
    char **v;
    int n, cap;
} idm__strlist;

static bool idm__strlist_push(idm__strlist *l, const char *s)
{
    if (l->n == l->cap) {
        int cap = l->cap ? 2 * l->cap : 16;
        char **v = realloc(l->v, (size_t)cap * sizeof *v);
        if (!v)
            return false;
        l->v = v;
        l->cap = cap;
    }
    char *c = idm__strdup(s);
    if (!c)
        return false;
    l->v[l->n++] = c;
    return true;
}

static void idm__strlist_free(idm__strlist *l)
{
    for (int i = 0; i < l->n; i++)
        free(l->v[i]);
    free(l->v);
    l->v = NULL;
    l->n = l->cap = 0;
}

static int idm__strcmp_p(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static idm_status idm__walk(const char *dir, int depth, idm__strlist *runs, idm__strlist *failed)
{
    if (idm__is_file(dir, "summary.json"))
        return idm__strlist_push(runs, dir) ? IDM_OK : idm_fail(IDM_ERR_MEMORY, "analyze: no memory for run list");
    if (idm__is_file(dir, "failed.json"))
        return idm__strlist_push(failed, dir) ? IDM_OK : idm_fail(IDM_ERR_MEMORY, "analyze: no memory for run list");
    if (depth >= IDM__MAX_WALK_DEPTH)
        return IDM_OK;
    DIR *d = opendir(dir);
    if (!d) {
        if (depth == 0)
            return idm_fail(IDM_ERR_IO, "analyze: cannot open directory '%s': %s", dir, strerror(errno));
        return IDM_OK; /* an unreadable sub-folder holds no runs we can use */
    }
    idm__strlist subs = {0};
    idm_status st = IDM_OK;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.')
            continue;
        char *p = idm__path_join(dir, e->d_name);
        struct stat s;
        if (!p) {
            st = idm_fail(IDM_ERR_MEMORY, "analyze: no memory for paths");
            break;
        }
        if (stat(p, &s) == 0 && S_ISDIR(s.st_mode) && !idm__strlist_push(&subs, p)) {
            free(p);
            st = idm_fail(IDM_ERR_MEMORY, "analyze: no memory for paths");
            break;
        }
        free(p);
    }
    closedir(d);
    if (subs.n > 1)
        qsort(subs.v, (size_t)subs.n, sizeof *subs.v, idm__strcmp_p);
    for (int i = 0; st == IDM_OK && i < subs.n; i++)
        st = idm__walk(subs.v[i], depth + 1, runs, failed);
    idm__strlist_free(&subs);
    return st;
}


void idm_run_free(idm_run *r)
{
    if (!r)
        return;
    free(r->dir);
    free(r->name);
    r->dir = r->name = NULL;
}

/* dir/name parsed as JSON: *path (malloc'd, for messages) and *json (NULL
 * if the text is not JSON; the caller checks its shape). */

idm_status idm_run_load(const char *run_dir, idm_run *out)
{
    memset(out, 0, sizeof *out);
    char *path;
    cJSON *root;
    idm_status st = idm__read_json(run_dir, "summary.json", &path, &root);
    if (st != IDM_OK)
        return st;
    if ((st = idm__summary_check(root, path)) != IDM_OK) { /* sealed, or complete if written before seals */
        cJSON_Delete(root);
        free(path);
        return st;
    }
    static const struct { const char *key; size_t off; int positive; } keys[] = {
        {"delta", offsetof(idm_run, delta), 0},
        {"t_s", offsetof(idm_run, t_s), 0},
        {"v_i", offsetof(idm_run, v_i), 0},
        {"h", offsetof(idm_run, h), 0},
        {"H", offsetof(idm_run, H), 0},
        {"rise", offsetof(idm_run, rise), 0},
        {"d", offsetof(idm_run, d), 1},
        {"rho_ratio", offsetof(idm_run, rho_ratio), 1},
        {"grain_density", offsetof(idm_run, grain_density), 1},
        {"grain_diameter", offsetof(idm_run, grain_diameter), 1},
        {"gravity", offsetof(idm_run, gravity), 1},
        {"projectile_mass", offsetof(idm_run, projectile_mass), 1},
    };
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
        const cJSON *it = cJSON_GetObjectItemCaseSensitive(root, keys[k].key);
        if (!cJSON_IsNumber(it) || !isfinite(it->valuedouble)) {
            cJSON_Delete(root);
            st = idm_fail(IDM_ERR_FORMAT, "%s: key '%s' is missing or not a finite number", path, keys[k].key);
            free(path);
            return st;
        }
        double v = it->valuedouble;
        if (keys[k].positive && !(v > 0)) {
            cJSON_Delete(root);
            st = idm_fail(IDM_ERR_FORMAT, "%s: '%s' = %g must be > 0", path, keys[k].key, v);
            free(path);
            return st;
        }
        *(double *)((char *)out + keys[k].off) = v;
    }
    const cJSON *mm = cJSON_GetObjectItemCaseSensitive(root, "mass_model");
    snprintf(out->mass_model, sizeof out->mass_model, "%s", cJSON_IsString(mm) ? mm->valuestring : "unknown");
    const cJSON *vr = cJSON_GetObjectItemCaseSensitive(root, "v_i_requested");
    const cJSON *x0 = cJSON_GetObjectItemCaseSensitive(root, "x0");
    const cJSON *bed = cJSON_GetObjectItemCaseSensitive(root, "bed");
    const cJSON *seed = cJSON_IsObject(bed) ? cJSON_GetObjectItemCaseSensitive(bed, "seed") : NULL;
    out->v_i_requested = cJSON_IsNumber(vr) && isfinite(vr->valuedouble) ? vr->valuedouble : out->v_i;
    out->x0 = cJSON_IsNumber(x0) && isfinite(x0->valuedouble) ? x0->valuedouble : NAN;
    out->bed_seed = cJSON_IsNumber(seed) && isfinite(seed->valuedouble) ? seed->valuedouble : NAN;
    const cJSON *bed_file = cJSON_IsObject(bed) ? cJSON_GetObjectItemCaseSensitive(bed, "file") : NULL;
    if (cJSON_IsString(bed_file)) {
        const char *slash = strrchr(bed_file->valuestring, '/');
        snprintf(out->bed, sizeof out->bed, "%s", slash ? slash + 1 : bed_file->valuestring);
    }
    const cJSON *params = cJSON_GetObjectItemCaseSensitive(root, "parameters");
    const cJSON *mu = cJSON_IsObject(params) ? cJSON_GetObjectItemCaseSensitive(params, "friction.mu") : NULL;
    out->mu = cJSON_IsString(mu) ? strtod(mu->valuestring, NULL) : 0.0;
    const cJSON *bmu = cJSON_IsObject(bed) ? cJSON_GetObjectItemCaseSensitive(bed, "friction_mu") : NULL;
    out->bed_mu = cJSON_IsNumber(bmu) && isfinite(bmu->valuedouble) ? bmu->valuedouble : 0.0;
    if (!(out->mu >= 0 && isfinite(out->mu)) || !(out->bed_mu >= 0)) {
        cJSON_Delete(root);
        st = idm_fail(IDM_ERR_FORMAT, "%s: friction.mu and bed.friction_mu must be finite and >= 0", path);
        free(path);
        return st;
    }
    const cJSON *commit = cJSON_GetObjectItemCaseSensitive(root, "program_commit");
    if (cJSON_IsString(commit))
        snprintf(out->program_commit, sizeof out->program_commit, "%s", commit->valuestring);
    static const struct { const char *key; size_t off; } optional[] = {
        {"t_first_stop", offsetof(idm_run, t_first_stop)},
        {"z_first_stop", offsetof(idm_run, z_first_stop)},
        {"z_contact", offsetof(idm_run, z_contact)},
    };
    for (size_t k = 0; k < sizeof optional / sizeof optional[0]; k++) {
        const cJSON *it = cJSON_GetObjectItemCaseSensitive(root, optional[k].key);
        *(double *)((char *)out + optional[k].off) =
            cJSON_IsNumber(it) && isfinite(it->valuedouble) ? it->valuedouble : NAN;
    }
    const cJSON *why = cJSON_GetObjectItemCaseSensitive(root, "stop_reason");
    out->stopped = !(cJSON_IsString(why) && strncmp(why->valuestring, "time limit", 10) == 0);
    const cJSON *made_by = cJSON_GetObjectItemCaseSensitive(root, "program_commits");
    out->binaries = cJSON_IsArray(made_by) ? cJSON_GetArraySize(made_by) : 0;
    cJSON_Delete(root);
    if (out->v_i < 0 || out->t_s < 0) {
        st = idm_fail(IDM_ERR_FORMAT, "%s: v_i = %g m/s and t_s = %g s must be >= 0", path, out->v_i, out->t_s);
        free(path);
        return st;
    }
    free(path);
    out->dir = idm__strdup(run_dir);
    out->name = idm__strdup(run_dir);
    if (!out->dir || !out->name) {
        idm_run_free(out);
        return idm_fail(IDM_ERR_MEMORY, "no memory for run names");
    }
    return IDM_OK;
}

void idm_runs_free(idm_run_set *s)
{
    if (!s)
        return;
    for (int i = 0; i < s->n; i++)
        idm_run_free(&s->runs[i]);
    free(s->runs);
    for (int i = 0; i < s->n_failed; i++)
        free(s->failed[i]);
    free(s->failed);
    for (int i = 0; i < s->n_skipped; i++) {
        free(s->skipped[i].dir);
        free(s->skipped[i].reason);
    }
    free(s->skipped);
    memset(s, 0, sizeof *s);
}

idm_status idm_runs_append(idm_run_set *dst, idm_run_set *src)
{
    idm_run *runs = realloc(dst->runs, (size_t)(dst->n + src->n + 1) * sizeof *runs);
    if (!runs) {
        idm_runs_free(src);
        return idm_fail(IDM_ERR_MEMORY, "no memory for %d runs", dst->n + src->n);
    }
    memcpy(runs + dst->n, src->runs, (size_t)src->n * sizeof *runs);
    dst->runs = runs;
    dst->n += src->n;
    src->n = 0; /* moved: only the lists of failed and skipped folders are left to free */
    idm_runs_free(src);
    return IDM_OK;
}

/* Move the runs for which leaves(r) holds from set to outside, both in load order. */
static idm_status split_runs(idm_run_set *set, bool (*leaves_if)(const idm_run *, const double *), const double *arg,
                             idm_run_set *outside)
{
    int n_out = 0;
    bool *leaves = malloc((size_t)(set->n ? set->n : 1) * sizeof *leaves);
    if (!leaves)
        return idm_fail(IDM_ERR_MEMORY, "no memory to split %d runs", set->n);
    for (int i = 0; i < set->n; i++) {
        leaves[i] = leaves_if(&set->runs[i], arg);
        n_out += leaves[i];
    }
    if (n_out > 0) {
        outside->runs = malloc((size_t)n_out * sizeof *outside->runs);
        if (!outside->runs) {
            free(leaves);
            return idm_fail(IDM_ERR_MEMORY, "no memory to split %d runs", set->n);
        }
    }
    int kept = 0;
    for (int i = 0; i < set->n; i++) {
        if (leaves[i])
            outside->runs[outside->n++] = set->runs[i];
        else
            set->runs[kept++] = set->runs[i];
    }
    set->n = kept;
    free(leaves);
    return IDM_OK;
}

static bool outside_size(const idm_run *r, const double *range)
{
    const double s = r->d / r->grain_diameter;
    return !(s >= range[0] * (1 - 1e-6) && s <= range[1] * (1 + 1e-6));
}

idm_status idm_runs_split_by_size(idm_run_set *set, double lo, double hi, idm_run_set *outside)
{
    memset(outside, 0, sizeof *outside);
    if (isnan(lo) || isnan(hi) || lo > hi)
        return idm_fail(IDM_ERR_ARGUMENT, "the range of d/d_g [%g, %g] is empty", lo, hi);
    const double range[2] = {lo, hi};
    return split_runs(set, outside_size, range, outside);
}

static bool faster_than(const idm_run *r, const double *max)
{
    /* planned: a plan's vi_over_V is realised to a few 0.1 % */
    return r->v_i_requested / sqrt(r->rho_ratio * r->gravity * r->d) > *max * 1.01;
}

idm_status idm_runs_split_by_speed(idm_run_set *set, double max_vi_over_V, idm_run_set *outside)
{
    memset(outside, 0, sizeof *outside);
    if (!(max_vi_over_V > 0))
        return idm_fail(IDM_ERR_ARGUMENT, "the largest v_i/V %g must be > 0", max_vi_over_V);
    return split_runs(set, faster_than, &max_vi_over_V, outside);
}

static const char *idm__relative(const char *root, const char *path)
{
    size_t n = strlen(root);
    while (n > 1 && root[n - 1] == '/')
        n--;
    if (strcmp(path, root) == 0)
        return ".";
    if (strncmp(path, root, n) == 0 && path[n] == '/')
        return path + n + 1;
    return path;
}

idm_status idm_runs_load(const char *dir, idm_run_set *out)
{
    memset(out, 0, sizeof *out);
    struct stat s;
    if (stat(dir, &s) != 0)
        return idm_fail(IDM_ERR_IO, "analyze: cannot open directory '%s': %s", dir, strerror(errno));
    if (!S_ISDIR(s.st_mode))
        return idm_fail(IDM_ERR_IO, "analyze: '%s' is not a directory", dir);
    idm__strlist runs = {0}, failed = {0};
    idm_status st = idm__walk(dir, 0, &runs, &failed);
    if (st != IDM_OK)
        goto fail;
    if (runs.n > 1)
        qsort(runs.v, (size_t)runs.n, sizeof *runs.v, idm__strcmp_p);
    if (failed.n > 1)
        qsort(failed.v, (size_t)failed.n, sizeof *failed.v, idm__strcmp_p);
    out->runs = calloc((size_t)(runs.n ? runs.n : 1), sizeof *out->runs);
    out->skipped = calloc((size_t)(runs.n ? runs.n : 1), sizeof *out->skipped);
    if (!out->runs || !out->skipped) {
        st = idm_fail(IDM_ERR_MEMORY, "analyze: no memory for %d runs", runs.n);
        goto fail;
    }
    for (int i = 0; i < runs.n; i++) {
        idm_run r;
        idm_status rs = idm_run_load(runs.v[i], &r);
        if (rs == IDM_ERR_MEMORY) {
            st = rs;
            goto fail;
        }
        if (rs != IDM_OK) {
            idm_run_problem *p = &out->skipped[out->n_skipped];
            p->dir = idm__strdup(idm__relative(dir, runs.v[i]));
            p->reason = idm__strdup(idm_last_error());
            if (!p->dir || !p->reason) {
                free(p->dir);
                free(p->reason);
                st = idm_fail(IDM_ERR_MEMORY, "analyze: no memory for run names");
                goto fail;
            }
            out->n_skipped++;
            continue;
        }
        char *name = idm__strdup(idm__relative(dir, runs.v[i]));
        if (!name) {
            idm_run_free(&r);
            st = idm_fail(IDM_ERR_MEMORY, "analyze: no memory for run names");
            goto fail;
        }
        free(r.name);
        r.name = name;
        out->runs[out->n++] = r;
    }
    out->failed = calloc((size_t)(failed.n ? failed.n : 1), sizeof *out->failed);
    if (!out->failed) {
        st = idm_fail(IDM_ERR_MEMORY, "analyze: no memory for %d failed runs", failed.n);
        goto fail;
    }
    for (int i = 0; i < failed.n; i++) {
        out->failed[i] = idm__strdup(idm__relative(dir, failed.v[i]));
        if (!out->failed[i]) {
            st = idm_fail(IDM_ERR_MEMORY, "analyze: no memory for run names");
            goto fail;
        }
        out->n_failed++;
    }
    idm__strlist_free(&runs);
    idm__strlist_free(&failed);
    return IDM_OK;
fail:
    idm__strlist_free(&runs);
    idm__strlist_free(&failed);
    idm_runs_free(out);
    return st;
}

/* ---- series.csv ---- */

void idm_series_free(idm_series *s)
{
    if (!s)
        return;
    free(s->t);
    free(s->z);
    free(s->v);
    free(s->a);
    free(s->f_y);
    memset(s, 0, sizeof *s);
}

/* Split `line` in place at commas; returns the number of fields (<= max). */
static int idm__split(char *line, char **fields, int max)
{
    int n = 0;
    char *p = line;
    for (;;) {
        if (n < max)
            fields[n] = p;
        n++;
        char *c = strchr(p, ',');
        if (!c)
            break;
        *c = '\0';
        p = c + 1;
    }
    return n;
}

static char *idm__trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r' || s[n - 1] == '\n'))
        s[--n] = '\0';
    return s;
}

enum { IDM__COL_T, IDM__COL_Z, IDM__COL_V, IDM__COL_A, IDM__COL_FY, IDM__NCOL };
#define IDM__MAX_FIELDS 64

idm_status idm_series_load(const idm_run *run, idm_series *out)
{
    memset(out, 0, sizeof *out);
    char *path = idm__path_join(run->dir, "series.csv");
    if (!path)
        return idm_fail(IDM_ERR_MEMORY, "no memory for paths");
    FILE *f = idm__input_fopen(path, "series");
    if (!f) {
        free(path);
        return IDM_ERR_IO;
    }
    static const char *names[IDM__NCOL] = {"t", "z", "v", "a", "f_y"};
    static const bool required[IDM__NCOL] = {true, true, true, false, true};
    int col[IDM__NCOL];
    char *line = NULL, *fields[IDM__MAX_FIELDS];
    size_t cap = 0;
    long lineno = 0;
    int nfields = 0, rows_cap = 0;
    idm_status st = IDM_OK;
    if (getline(&line, &cap, f) < 0) {
        st = idm_fail(IDM_ERR_FORMAT, "%s: empty file (no header line)", path);
        goto done;
    }
    lineno = 1;
    nfields = idm__split(line, fields, IDM__MAX_FIELDS);
    if (nfields > IDM__MAX_FIELDS) {
        st = idm_fail(IDM_ERR_FORMAT, "%s:1: %d columns, at most %d supported", path, nfields, IDM__MAX_FIELDS);
        goto done;
    }
    for (int c = 0; c < IDM__NCOL; c++) {
        col[c] = -1;
        for (int k = 0; k < nfields; k++)
            if (strcmp(idm__trim(fields[k]), names[c]) == 0)
                col[c] = k;
        if (col[c] < 0 && required[c]) {
            st = idm_fail(IDM_ERR_FORMAT, "%s:1: header has no column '%s'", path, names[c]);
            goto done;
        }
    }
    double **dst[IDM__NCOL] = {&out->t, &out->z, &out->v, &out->a, &out->f_y};
    while (getline(&line, &cap, f) >= 0) {
        lineno++;
        char *l = idm__trim(line);
        if (*l == '\0')
            continue;
        int n = idm__split(l, fields, IDM__MAX_FIELDS);
        if (n != nfields) {
            st = idm_fail(IDM_ERR_FORMAT, "%s:%ld: %d fields, the header has %d", path, lineno, n, nfields);
            goto done;
        }
        if (out->n == rows_cap) {
            int nc = rows_cap ? 2 * rows_cap : 1024;
            for (int c = 0; c < IDM__NCOL; c++) {
                double *p = realloc(*dst[c], (size_t)nc * sizeof **dst[c]);
                if (!p) {
                    st = idm_fail(IDM_ERR_MEMORY, "%s: no memory for %d rows", path, nc);
                    goto done;
                }
                *dst[c] = p;
            }
            rows_cap = nc;
        }
        for (int c = 0; c < IDM__NCOL; c++) {
            double v = NAN;
            if (col[c] >= 0) {
                char *s = idm__trim(fields[col[c]]), *end;
                v = strtod(s, &end);
                if (end == s || *end != '\0' || !isfinite(v)) {
                    st = idm_fail(IDM_ERR_FORMAT, "%s:%ld: column '%s' = '%s' is not a finite number", path, lineno,
                                  names[c], s);
                    goto done;
                }
            }
            (*dst[c])[out->n] = v;
        }
        if (out->n > 0 && !(out->t[out->n] > out->t[out->n - 1])) {
            st = idm_fail(IDM_ERR_FORMAT, "%s:%ld: t = %g s is not after the row before it (t = %g s): the rows are "
                                          "out of order or repeated", path, lineno, out->t[out->n], out->t[out->n - 1]);
            goto done;
        }
        out->n++;
    }
    if (ferror(f))
        st = idm_fail(IDM_ERR_IO, "%s: read error", path);
done:
    free(line);
    fclose(f);
    free(path);
    if (st != IDM_OK)
        idm_series_free(out);
    return st;
}

/* ---- force_points.json ---- */
