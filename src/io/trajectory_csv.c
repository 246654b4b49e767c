/* A measured trajectory from a CSV file (include/impactdem/trajectory_fit.h):
 * header names, separators, units and the refusals, each naming FILE:LINE. */
#include "impactdem/trajectory_fit.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "io/file_rules.h"

enum { COL_T, COL_Z, COL_V, COL_A, N_COLS };

typedef struct column_kind {
    const char *names[4]; /* accepted names, NULL-terminated */
    const char *units[4]; /* accepted units (SI), NULL-terminated */
    const char *what;
} column_kind;

static const column_kind KINDS[N_COLS] = {
    {{"t", "time", NULL}, {"s", NULL}, "time, s"},
    {{"z", "depth", NULL}, {"m", NULL}, "depth, m"},
    {{"v", "speed", "velocity", NULL}, {"m/s", "m s^-1", NULL}, "downward speed, m/s"},
    {{"a", "acceleration", "accel", NULL}, {"m/s^2", "m/s2", "m s^-2", NULL}, "downward acceleration, m/s^2"},
};

void idm_trajectory_free(idm_trajectory *tr)
{
    free(tr->t);
    free(tr->z);
    free(tr->v);
    free(tr->a);
    free(tr->line);
    memset(tr, 0, sizeof *tr);
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1]))
        *--e = '\0';
    if (e - s >= 2 && ((s[0] == '"' && e[-1] == '"') || (s[0] == '\'' && e[-1] == '\''))) {
        e[-1] = '\0';
        s++;
    }
    return s;
}

/* Split `s` in place at `sep` (' ': runs of spaces and tabs); up to max fields. */
static int split(char *s, char sep, char **fields, int max)
{
    int n = 0;
    if (sep == ' ') {
        char *p = s;
        for (;;) {
            while (*p == ' ' || *p == '\t')
                p++;
            if (!*p)
                break;
            if (n < max)
                fields[n] = p;
            n++;
            while (*p && *p != ' ' && *p != '\t')
                p++;
            if (*p)
                *p++ = '\0';
        }
        return n;
    }
    char *p = s;
    for (;;) {
        if (n < max)
            fields[n] = p;
        n++;
        char *q = strchr(p, sep);
        if (!q)
            break;
        *q = '\0';
        p = q + 1;
    }
    return n;
}

static bool blank_or_comment(const char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    return *s == '\0' || *s == '#';
}

/* The kind of a header field ("z (m)" -> COL_Z, unit "m"), -1 if none;
 * *unit points into the field (NULL without one). */
static int header_kind(char *field, char **unit)
{
    char *name = trim(field);
    *unit = NULL;
    char *open = strpbrk(name, "([");
    if (open) {
        char close = *open == '(' ? ')' : ']';
        char *end = strrchr(open, close);
        if (end && end[1] == '\0') {
            *end = '\0';
            *unit = trim(open + 1);
            *open = '\0';
            name = trim(name);
        }
    }
    for (int k = 0; k < N_COLS; k++)
        for (int i = 0; KINDS[k].names[i]; i++)
            if (strcasecmp(name, KINDS[k].names[i]) == 0)
                return k;
    return -1;
}

static bool unit_ok(int kind, const char *unit)
{
    for (int i = 0; KINDS[kind].units[i]; i++)
        if (strcmp(unit, KINDS[kind].units[i]) == 0)
            return true;
    return false;
}

static bool parse_field(char *field, double *out)
{
    char *s = trim(field), *end;
    if (!*s)
        return false;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v))
        return false;
    *out = v;
    return true;
}

static bool grow(idm_trajectory *tr, int *cap, bool have_v, bool have_a)
{
    const int n = *cap ? 2 * *cap : 1024;
    double *t = realloc(tr->t, (size_t)n * sizeof *t);
    if (t)
        tr->t = t;
    double *z = realloc(tr->z, (size_t)n * sizeof *z);
    if (z)
        tr->z = z;
    int *line = realloc(tr->line, (size_t)n * sizeof *line);
    if (line)
        tr->line = line;
    bool ok = t && z && line;
    if (have_v) {
        double *v = realloc(tr->v, (size_t)n * sizeof *v);
        if (v)
            tr->v = v;
        ok = ok && v;
    }
    if (have_a) {
        double *a = realloc(tr->a, (size_t)n * sizeof *a);
        if (a)
            tr->a = a;
        ok = ok && a;
    }
    if (ok)
        *cap = n;
    return ok;
}

enum { MAX_FIELDS = 256 };

idm_status idm_trajectory_load_csv(const char *path, idm_trajectory *out)
{
    memset(out, 0, sizeof *out);
    snprintf(out->source, sizeof out->source, "%s", path);
    FILE *f = idm__input_fopen(path, "trajectory file"); /* the input rule: a regular file */
    if (!f)
        return IDM_ERR_IO;
    char *buf = NULL, *fields[MAX_FIELDS];
    size_t bufcap = 0;
    int lineno = 0, nfields = 0, cap = 0, col[N_COLS] = {-1, -1, -1, -1};
    char sep = ',';
    idm_status st = IDM_OK;
    idm_trajectory tr;
    memset(&tr, 0, sizeof tr);
    snprintf(tr.source, sizeof tr.source, "%s", path);
    bool header = false;
    while (getline(&buf, &bufcap, f) >= 0) {
        lineno++;
        buf[strcspn(buf, "\r\n")] = '\0';
        if (blank_or_comment(buf))
            continue;
        if (!header) {
            header = true;
            sep = strchr(buf, ',') ? ',' : strchr(buf, ';') ? ';' : strchr(buf, '\t') ? '\t' : ' ';
            nfields = split(buf, sep, fields, MAX_FIELDS);
            if (nfields > MAX_FIELDS) {
                st = idm_fail(IDM_ERR_FORMAT, "%s:%d: %d columns, at most %d supported", path, lineno, nfields,
                              MAX_FIELDS);
                break;
            }
            for (int k = 0; k < nfields && st == IDM_OK; k++) {
                char original[128];
                snprintf(original, sizeof original, "%s", fields[k]);
                char *unit;
                const int kind = header_kind(fields[k], &unit);
                if (kind < 0)
                    continue;
                if (col[kind] >= 0)
                    st = idm_fail(IDM_ERR_FORMAT, "%s:%d: two columns for %s ('%s' and column %d)", path, lineno,
                                  KINDS[kind].what, trim(original), col[kind] + 1);
                else if (unit && !unit_ok(kind, unit))
                    st = idm_fail(IDM_ERR_FORMAT,
                                  "%s:%d: column '%s' is in '%s': give the %s in SI units (%s), converted first",
                                  path, lineno, trim(original), unit, KINDS[kind].what, KINDS[kind].units[0]);
                col[kind] = k;
            }
            if (st != IDM_OK)
                break;
            for (int k = COL_T; k <= COL_Z; k++)
                if (col[k] < 0) {
                    st = idm_fail(IDM_ERR_FORMAT,
                                  "%s:%d: the header has no column %s (%s; names: t or time, z or depth, "
                                  "optional v, a)", path, lineno, KINDS[k].names[0], KINDS[k].what);
                    break;
                }
            if (st != IDM_OK)
                break;
            continue;
        }
        const int n = split(buf, sep, fields, MAX_FIELDS);
        if (n != nfields) {
            st = idm_fail(IDM_ERR_FORMAT, "%s:%d: %d fields where the header has %d", path, lineno, n, nfields);
            break;
        }
        if (tr.n == cap && !grow(&tr, &cap, col[COL_V] >= 0, col[COL_A] >= 0)) {
            st = idm_fail(IDM_ERR_MEMORY, "%s:%d: no memory for %d rows", path, lineno, 2 * cap);
            break;
        }
        double value[N_COLS] = {0};
        for (int k = 0; k < N_COLS && st == IDM_OK; k++) {
            if (col[k] < 0)
                continue;
            char shown[64];
            snprintf(shown, sizeof shown, "%s", trim(fields[col[k]]));
            if (!parse_field(fields[col[k]], &value[k]))
                st = idm_fail(IDM_ERR_FORMAT, "%s:%d: %s = '%s' is not a finite number", path, lineno,
                              KINDS[k].names[0], shown);
        }
        if (st != IDM_OK)
            break;
        if (tr.n > 0 && !(value[COL_T] > tr.t[tr.n - 1])) {
            st = idm_fail(IDM_ERR_FORMAT, "%s:%d: t = %.9g s is not after t = %.9g s on line %d: times must increase",
                          path, lineno, value[COL_T], tr.t[tr.n - 1], tr.line[tr.n - 1]);
            break;
        }
        if (tr.n > 0 && value[COL_T] - tr.t[0] > IDM_TRAJECTORY_MAX_SPAN) {
            st = idm_fail(IDM_ERR_FORMAT,
                          "%s:%d: t = %.9g s is %.4g s after the first row (line %d): an impact does not last "
                          "%g s; are the times in seconds?",
                          path, lineno, value[COL_T], value[COL_T] - tr.t[0], tr.line[0], IDM_TRAJECTORY_MAX_SPAN);
            break;
        }
        if (fabs(value[COL_Z]) > IDM_TRAJECTORY_MAX_DEPTH) {
            st = idm_fail(IDM_ERR_FORMAT,
                          "%s:%d: z = %.9g m: a depth beyond %g m; are the depths in metres (not mm)?", path,
                          lineno, value[COL_Z], IDM_TRAJECTORY_MAX_DEPTH);
            break;
        }
        tr.t[tr.n] = value[COL_T];
        tr.z[tr.n] = value[COL_Z];
        if (tr.v)
            tr.v[tr.n] = value[COL_V];
        if (tr.a)
            tr.a[tr.n] = value[COL_A];
        tr.line[tr.n] = lineno;
        tr.n++;
    }
    if (st == IDM_OK && ferror(f))
        st = idm_fail(IDM_ERR_IO, "%s:%d: read error: %s", path, lineno + 1, strerror(errno));
    if (st == IDM_OK && !header)
        st = idm_fail(IDM_ERR_FORMAT, "%s: no header line (the column names t, z, ...): the file is empty", path);
    if (st == IDM_OK && tr.n == 0)
        st = idm_fail(IDM_ERR_FORMAT, "%s:%d: no data row after the header", path, lineno);
    free(buf);
    fclose(f);
    if (st != IDM_OK) {
        idm_trajectory_free(&tr);
        snprintf(out->source, sizeof out->source, "%s", path);
        return st;
    }
    *out = tr;
    return IDM_OK;
}
