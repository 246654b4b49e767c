/* A LAMMPS data file (atom_style sphere, 2D) read as a bed: the inverse of
 * idm_bed_export_lammps (export.c), for packings made elsewhere (LAMMPS,
 * LIGGGHTS, particle tracking exported to that format).
 *
 * What the file holds: the box, and per atom its id, type, diameter,
 * density, position and (optionally) velocity. What it does not: the mass
 * model and the material, which come from the caller's parameters and are
 * recorded in the bed's provenance. Masses are the model's, exactly as a
 * world makes them (1 / (1 / m)), so that an exported bed imported with
 * the parameters it was prepared with is the same bed bit for bit; the
 * file's densities must give the same masses (a sphere's, density pi d^3 /
 * 6, as LAMMPS takes them) unless the caller says to ignore them.
 *
 * Validation is strict and every refusal names FILE:LINE: an impact on a
 * packing that is not what the file says would be a wrong result nobody
 * asked for. Overlaps (grain-grain and with the walls) are refused beyond
 * the overlap that the weight of the whole bed would make on one contact:
 * no contact of a bed at rest is pressed harder, and a packing made with
 * softer grains would explode here at the first step.
 */
#include "impactdem/bed.h"

#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "impactdem/version.h"
#include "io/io_internal.h"
#include "util/clock.h"

enum { MAX_TOKENS = 16 };

typedef struct parser {
    const char *path;
    char *text;                /* the whole file, NUL terminated */
    char *next;                /* the next line */
    int line;                  /* number of the current line (1-based) */
} parser;

static idm_status pfail(const parser *ps, int line, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static idm_status pfail(const parser *ps, int line, const char *fmt, ...)
{
    char msg[900];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return idm_fail(IDM_ERR_FORMAT, "%s:%d: %s", ps->path, line, msg);
}

/* The next line, '\n' and '\r' cut; NULL at the end. */
static char *next_line(parser *ps)
{
    if (!ps->next || !*ps->next)
        return NULL;
    char *s = ps->next, *e = strchr(s, '\n');
    if (e) {
        *e = '\0';
        ps->next = e + 1;
    } else {
        ps->next = s + strlen(s);
    }
    size_t n = strlen(s);
    if (n > 0 && s[n - 1] == '\r')
        s[n - 1] = '\0';
    ps->line++;
    return s;
}

/* Split at blanks into tok (at most MAX_TOKENS); the comment after '#'
 * goes to *comment (NULL if none). Returns the count, MAX_TOKENS + 1 if
 * there are more. */
static int split(char *s, char **tok, char **comment)
{
    char *hash = strchr(s, '#');
    if (comment)
        *comment = NULL;
    if (hash) {
        *hash = '\0';
        if (comment) {
            char *c = hash + 1;
            while (*c == ' ' || *c == '\t')
                c++;
            *comment = c;
        }
    }
    int n = 0;
    for (char *t = strtok(s, " \t"); t; t = strtok(NULL, " \t")) {
        if (n == MAX_TOKENS)
            return MAX_TOKENS + 1;
        tok[n++] = t;
    }
    return n;
}

/* A finite number, the whole token. Underflow is no error: a subnormal
 * (written by %.17g from a bed) reads back to itself, though glibc sets
 * ERANGE for it. */
static bool parse_f64(const char *s, double *v)
{
    char *end;
    *v = strtod(s, &end);
    return end != s && *end == '\0' && isfinite(*v);
}

static bool parse_i64(const char *s, int64_t *v)
{
    char *end;
    errno = 0;
    long long x = strtoll(s, &end, 10);
    *v = x;
    return end != s && *end == '\0' && errno != ERANGE;
}

/* Header keywords of topology and of other atom styles: a bed of spheres
 * has none of them, or zero of each. */
static const char *const ZERO_COUNTS[] = {
    "bonds", "angles", "dihedrals", "impropers", "bond types", "angle types", "dihedral types", "improper types",
    "ellipsoids", "lines", "triangles", "bodies", "extra bond per atom", "extra angle per atom",
    "extra dihedral per atom", "extra improper per atom", "extra special per atom", "crossterms"};

/* Atoms as read, by LAMMPS id - 1. */
typedef struct atoms {
    int64_t n;
    double xlo, xhi, ylo, yhi, zlo, zhi;
    int64_t types;
    double *d, *rho, *x, *y, *vx, *vy;
    int *atom_line, *vel_line; /* 0: not seen */
    int64_t type, type_line;   /* the one type of the atoms, and where first seen */
    double max_omega;
    bool velocities;
} atoms;

static void atoms_free(atoms *a)
{
    free(a->d);
    free(a->rho);
    free(a->x);
    free(a->y);
    free(a->vx);
    free(a->vy);
    free(a->atom_line);
    free(a->vel_line);
}

static idm_status atoms_alloc(atoms *a, const parser *ps)
{
    size_t n = (size_t)a->n;
    a->d = malloc(n * sizeof(double));
    a->rho = malloc(n * sizeof(double));
    a->x = malloc(n * sizeof(double));
    a->y = malloc(n * sizeof(double));
    a->vx = calloc(n, sizeof(double));
    a->vy = calloc(n, sizeof(double));
    a->atom_line = calloc(n, sizeof(int));
    a->vel_line = calloc(n, sizeof(int));
    if (!a->d || !a->rho || !a->x || !a->y || !a->vx || !a->vy || !a->atom_line || !a->vel_line)
        return idm_fail(IDM_ERR_MEMORY, "%s: out of memory for %" PRId64 " atoms", ps->path, a->n);
    return IDM_OK;
}

typedef struct header_seen {
    int atoms, types, x, y, z;
    int box_line;              /* the line of 'xlo xhi' */
} header_seen;

/* One header line (tokens tok[0..nt)); *section set when it is not a
 * header line but the first section's keyword. */
static idm_status header_line(const parser *ps, char **tok, int nt, atoms *a, header_seen *seen, bool *section)
{
    *section = false;
    char words[128] = "";
    /* the keyword: every token after the numbers */
    int k = 0;
    while (k < nt && (tok[k][0] == '-' || tok[k][0] == '+' || tok[k][0] == '.' || (tok[k][0] >= '0' && tok[k][0] <= '9')))
        k++;
    if (k == 0) {
        *section = true;
        return IDM_OK;
    }
    if (k == nt)
        return pfail(ps, ps->line, "a line of numbers in the header: no 'Atoms' line before the atoms?");
    for (int i = k; i < nt; i++) {
        if (strlen(words) + strlen(tok[i]) + 2 >= sizeof words)
            break;
        if (i > k)
            strcat(words, " ");
        strcat(words, tok[i]);
    }
    int *once = NULL;
    if (strcmp(words, "atoms") == 0 && k == 1) {
        once = &seen->atoms;
        if (!parse_i64(tok[0], &a->n) || a->n < 1 || a->n > INT_MAX / 8)
            return pfail(ps, ps->line, "'%s atoms': the count must be an integer from 1 to %d", tok[0], INT_MAX / 8);
    } else if (strcmp(words, "atom types") == 0 && k == 1) {
        once = &seen->types;
        if (!parse_i64(tok[0], &a->types) || a->types < 1)
            return pfail(ps, ps->line, "'%s atom types': the count must be a positive integer", tok[0]);
    } else if ((strcmp(words, "xlo xhi") == 0 || strcmp(words, "ylo yhi") == 0 || strcmp(words, "zlo zhi") == 0) &&
               k == 2) {
        double lo, hi;
        if (!parse_f64(tok[0], &lo) || !parse_f64(tok[1], &hi))
            return pfail(ps, ps->line, "'%s': the bounds '%s %s' are not finite numbers", words, tok[0], tok[1]);
        if (!(hi > lo))
            return pfail(ps, ps->line, "'%s': the box is empty (%s >= %s)", words, tok[0], tok[1]);
        if (words[0] == 'x') {
            once = &seen->x;
            seen->box_line = ps->line;
            a->xlo = lo;
            a->xhi = hi;
        } else if (words[0] == 'y') {
            once = &seen->y;
            a->ylo = lo;
            a->yhi = hi;
        } else {
            once = &seen->z;
            a->zlo = lo;
            a->zhi = hi;
        }
    } else if (strcmp(words, "xy xz yz") == 0) {
        return pfail(ps, ps->line, "a triclinic box ('xy xz yz'): a bed's box has upright walls");
    } else {
        for (size_t i = 0; i < sizeof ZERO_COUNTS / sizeof ZERO_COUNTS[0]; i++)
            if (strcmp(words, ZERO_COUNTS[i]) == 0 && k == 1) {
                int64_t c;
                if (!parse_i64(tok[0], &c) || c != 0)
                    return pfail(ps, ps->line, "'%s %s': a bed holds spheres alone, with no %s", tok[0], words, words);
                return IDM_OK;
            }
        return pfail(ps, ps->line, "'%s' is not a header line of an atom_style sphere data file", words);
    }
    if ((*once)++)
        return pfail(ps, ps->line, "'%s' is given twice in the header", words);
    return IDM_OK;
}

/* The Atoms section's style from its comment: "sphere" (LIGGGHTS:
 * "granular"), or none. */
static idm_status atoms_style(const parser *ps, const char *comment)
{
    if (!comment || !*comment)
        return IDM_OK;
    char style[64];
    if (sscanf(comment, "%63s", style) != 1)
        return IDM_OK;
    if (strcmp(style, "sphere") == 0 || strcmp(style, "granular") == 0)
        return IDM_OK;
    return pfail(ps, ps->line,
                 "'Atoms # %s': atom_style %s is not sphere; impactdem reads 'id type diameter density x y z' per "
                 "atom (write_data from a run with atom_style sphere)", style, style);
}

static idm_status atom_line(const parser *ps, char **tok, int nt, atoms *a)
{
    if (nt != 7 && nt != 10)
        return pfail(ps, ps->line,
                     "%d columns where atom_style sphere has 7 (id type diameter density x y z) or 10 (with image "
                     "flags)", nt);
    int64_t id, type;
    if (!parse_i64(tok[0], &id))
        return pfail(ps, ps->line, "atom id '%s' is not an integer", tok[0]);
    if (id < 1 || id > a->n)
        return pfail(ps, ps->line, "atom id %" PRId64 " is not one of 1..%" PRId64 " (the header's %" PRId64
                     " atoms): ids must be 1..N, each once", id, a->n, a->n);
    const int64_t k = id - 1;
    if (a->atom_line[k])
        return pfail(ps, ps->line, "atom id %" PRId64 " appears twice (first at line %d)", id, a->atom_line[k]);
    if (!parse_i64(tok[1], &type) || type < 1 || type > a->types)
        return pfail(ps, ps->line, "atom %" PRId64 ": type '%s' is not one of the header's 1..%" PRId64 " atom types",
                     id, tok[1], a->types);
    if (a->type_line == 0) {
        a->type = type;
        a->type_line = ps->line;
    } else if (type != a->type) {
        return pfail(ps, ps->line, "atom %" PRId64 " has type %" PRId64 ", line %" PRId64 " type %" PRId64
                     ": a bed has one kind of grain (export the grains alone, e.g. write_data of a group)",
                     id, type, a->type_line, a->type);
    }
    static const char *const NAMES[] = {"", "", "diameter", "density", "x", "y", "z"};
    double v[7];
    for (int c = 2; c < 7; c++)
        if (!parse_f64(tok[c], &v[c]))
            return pfail(ps, ps->line, "atom %" PRId64 ": %s '%s' is not a finite number", id, NAMES[c], tok[c]);
    if (!(v[2] > 0) || !(v[3] > 0))
        return pfail(ps, ps->line, "atom %" PRId64 ": diameter %g and density %g must be > 0", id, v[2], v[3]);
    if (v[6] != 0)
        return pfail(ps, ps->line, "atom %" PRId64 ": z = %g: a 2D bed has every atom at z = 0", id, v[6]);
    for (int c = 7; c < nt; c++) {
        int64_t img;
        if (!parse_i64(tok[c], &img) || img != 0)
            return pfail(ps, ps->line, "atom %" PRId64 ": image flag '%s': a bed's box is closed (walls), its image "
                         "flags are 0", id, tok[c]);
    }
    a->atom_line[k] = ps->line;
    a->d[k] = v[2];
    a->rho[k] = v[3];
    a->x[k] = v[4];
    a->y[k] = v[5];
    return IDM_OK;
}

static idm_status velocity_line(const parser *ps, char **tok, int nt, atoms *a)
{
    if (nt != 7)
        return pfail(ps, ps->line, "%d columns where the Velocities of atom_style sphere have 7 (id vx vy vz wx wy wz)",
                     nt);
    int64_t id;
    if (!parse_i64(tok[0], &id))
        return pfail(ps, ps->line, "atom id '%s' is not an integer", tok[0]);
    if (id < 1 || id > a->n)
        return pfail(ps, ps->line, "velocity of atom %" PRId64 ", not one of the 1..%" PRId64 " atoms", id, a->n);
    const int64_t k = id - 1;
    if (a->vel_line[k])
        return pfail(ps, ps->line, "velocity of atom %" PRId64 " given twice (first at line %d)", id, a->vel_line[k]);
    static const char *const NAMES[] = {"", "vx", "vy", "vz", "wx", "wy", "wz"};
    double v[7];
    for (int c = 1; c < 7; c++)
        if (!parse_f64(tok[c], &v[c]))
            return pfail(ps, ps->line, "atom %" PRId64 ": %s '%s' is not a finite number", id, NAMES[c], tok[c]);
    if (v[3] != 0)
        return pfail(ps, ps->line, "atom %" PRId64 ": vz = %g: a 2D bed moves in the x-y plane only", id, v[3]);
    a->vel_line[k] = ps->line;
    a->vx[k] = v[1];
    a->vy[k] = v[2];
    a->max_omega = fmax(a->max_omega, sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6]));
    return IDM_OK;
}

/* Read the sections, from the keyword line at hand (ps->line, tokens). */
static idm_status read_sections(parser *ps, char **tok, int nt, char *comment, atoms *a)
{
    enum { NONE, ATOMS, VELOCITIES } in = NONE;
    int64_t count = 0;
    int section_line = 0;
    bool had_atoms = false;
    for (;;) {
        if (nt > MAX_TOKENS)
            return pfail(ps, ps->line, "more than %d words on a line", MAX_TOKENS);
        if (nt > 0 && !(tok[0][0] == '-' || tok[0][0] == '+' || tok[0][0] == '.' ||
                        (tok[0][0] >= '0' && tok[0][0] <= '9'))) {
            /* a section keyword: the one before must be whole */
            if (in != NONE && count != a->n)
                return pfail(ps, section_line, "the %s section has %" PRId64 " lines, the header %" PRId64 " atoms",
                             in == ATOMS ? "Atoms" : "Velocities", count, a->n);
            section_line = ps->line;
            count = 0;
            if (nt == 1 && strcmp(tok[0], "Atoms") == 0) {
                if (had_atoms)
                    return pfail(ps, ps->line, "a second Atoms section");
                idm_status st = atoms_style(ps, comment);
                if (st != IDM_OK)
                    return st;
                in = ATOMS;
                had_atoms = true;
            } else if (nt == 1 && strcmp(tok[0], "Velocities") == 0) {
                if (a->velocities)
                    return pfail(ps, ps->line, "a second Velocities section");
                in = VELOCITIES;
                a->velocities = true;
            } else {
                char name[96] = "";
                for (int i = 0; i < nt && strlen(name) + strlen(tok[i]) + 2 < sizeof name; i++) {
                    if (i)
                        strcat(name, " ");
                    strcat(name, tok[i]);
                }
                return pfail(ps, ps->line, "section '%s': a bed file holds Atoms (atom_style sphere) and "
                             "Velocities only%s", name,
                             strcmp(name, "Masses") == 0 ? " (atom_style sphere sets masses from the density)" : "");
            }
        } else if (nt > 0) {
            if (in == NONE)
                return pfail(ps, ps->line, "a line of numbers before any section");
            if (count == a->n)
                return pfail(ps, ps->line, "the %s section has more lines than the header's %" PRId64 " atoms",
                             in == ATOMS ? "Atoms" : "Velocities", a->n);
            idm_status st = in == ATOMS ? atom_line(ps, tok, nt, a) : velocity_line(ps, tok, nt, a);
            if (st != IDM_OK)
                return st;
            count++;
        }
        char *s = next_line(ps);
        if (!s)
            break;
        nt = split(s, tok, &comment);
    }
    if (in != NONE && count != a->n)
        return pfail(ps, section_line, "the %s section has %" PRId64 " lines, the header %" PRId64 " atoms",
                     in == ATOMS ? "Atoms" : "Velocities", count, a->n);
    if (!had_atoms)
        return pfail(ps, ps->line, "no Atoms section");
    return IDM_OK;
}

/* What material the file's densities say, for a refusal's message: one
 * density for every atom is spheres of it; a density times the diameter
 * the same for every atom is slabs (m = rho pi d^2 / 4 t written as a
 * sphere's density: 1.5 rho t / d); else neither model. */
static void density_hint(const atoms *a, const idm_params *p, char *out, size_t size)
{
    double lo = INFINITY, hi = 0.0, lo_d = INFINITY, hi_d = 0.0;
    for (int64_t k = 0; k < a->n; k++) {
        lo = fmin(lo, a->rho[k]);
        hi = fmax(hi, a->rho[k]);
        lo_d = fmin(lo_d, a->rho[k] * a->d[k]);
        hi_d = fmax(hi_d, a->rho[k] * a->d[k]);
    }
    const double t = p->mass.slab_factor * p->material.grain_diameter;
    if (hi - lo <= 1e-9 * hi)
        snprintf(out, size, "its densities are spheres' of %.9g kg/m^3: --set mass.model=sphere --set "
                 "material.grain_density=%.9g", lo, lo);
    else if (hi_d - lo_d <= 1e-9 * hi_d)
        snprintf(out, size, "its densities fall as 1/d, slabs' of %.9g kg/m^3 at slab thickness %g m (mass.slab_factor "
                 "x material.grain_diameter): --set mass.model=slab --set material.grain_density=%.9g", lo_d / (1.5 * t),
                 t, lo_d / (1.5 * t));
    else
        snprintf(out, size, "its densities (%.6g to %.6g kg/m^3) fit neither mass model", lo, hi);
}

/* The overlap with which a contact would carry the weight of the whole
 * bed: more than any contact of a bed at rest (see the top). */
static double rest_overlap_bound(const idm_params *p, const idm_bed *b)
{
    double mass = 0.0;
    for (int i = 0; i < b->n; i++)
        mass += b->m[i];
    return pow(mass * p->integration.gravity / idm_params_k_ref(p), 2.0 / 3.0);
}

static idm_status check_overlaps(const parser *ps, const atoms *a, const idm_params *p, const idm_bed *b)
{
    const double bound = rest_overlap_bound(p, b);
    for (int i = 0; i < b->n; i++) {
        const double r = b->r[i];
        const char *wall = NULL;
        double ov = 0.0;
        if (r - b->x[i] > bound) {
            wall = "left wall (x = xlo)";
            ov = r - b->x[i];
        } else if (b->x[i] + r - b->width > bound) {
            wall = "right wall (x = xhi)";
            ov = b->x[i] + r - b->width;
        } else if (r - b->y[i] > bound) {
            wall = "floor (y = ylo)";
            ov = r - b->y[i];
        }
        if (wall)
            return pfail(ps, a->atom_line[i], "atom %d overlaps the %s by %.3g m, more than any contact of a bed at "
                         "rest (the whole bed's weight on one contact presses %.3g m with these contact parameters)",
                         i + 1, wall, ov, bound);
    }
    idm_params wp = *p;
    wp.integration.threads = 1;
    idm_world *w;
    idm_status st = idm_bed_to_world(b, &wp, &w);
    if (st != IDM_OK)
        return st;
    long cap = 8L * b->n + 16, count;
    uint32_t *pairs = malloc((size_t)cap * 2 * sizeof *pairs);
    if (!pairs) {
        idm_world_destroy(w);
        return idm_fail(IDM_ERR_MEMORY, "out of memory checking the overlaps of %d grains", b->n);
    }
    count = idm_world_list_contacts(w, pairs, cap);
    idm_world_destroy(w);
    if (count < 0 || count > cap) {
        free(pairs);
        return count < 0 ? IDM_ERR_MEMORY
                         : pfail(ps, 1, "more than %ld contacts among %d grains: grains on top of one another", cap,
                                 b->n);
    }
    double worst = 0.0;
    long at = -1;
    for (long c = 0; c < count; c++) {
        const uint32_t i = pairs[2 * c], j = pairs[2 * c + 1];
        const double ov = b->r[i] + b->r[j] - hypot(b->x[i] - b->x[j], b->y[i] - b->y[j]);
        if (ov > worst) {
            worst = ov;
            at = c;
        }
    }
    if (at >= 0 && worst > bound) {
        const uint32_t i = pairs[2 * at], j = pairs[2 * at + 1];
        st = pfail(ps, a->atom_line[i] < a->atom_line[j] ? a->atom_line[j] : a->atom_line[i],
                   "atoms %u (line %d) and %u (line %d) overlap by %.3g m, more than any contact of a bed at rest (the "
                   "whole bed's weight on one contact presses %.3g m with these contact parameters): a packing made "
                   "with softer grains, or not at rest",
                   i + 1, a->atom_line[i], j + 1, a->atom_line[j], worst, bound);
    }
    free(pairs);
    return st;
}

idm_status idm_bed_import_lammps(const char *path, const idm_params *p, bool ignore_density, idm_bed *out)
{
    memset(out, 0, sizeof *out);
    const double t0 = idm_clock_seconds();
    idm_status st = idm_params_validate(p);
    if (st != IDM_OK)
        return st;
    size_t size = 0;
    parser ps = {.path = path};
    /* the input rule: a regular file, or refused before a byte is read */
    if ((st = idm__input_read(path, "LAMMPS data file", SIZE_MAX / 2, &ps.text, &size)) != IDM_OK)
        return st;
    if (strlen(ps.text) != size) {
        free(ps.text);
        return idm_fail(IDM_ERR_FORMAT, "%s: a NUL byte: not a text file", path);
    }
    const uint64_t file_sum = idm__fnv1a64_bytes(IDM__FNV_OFFSET, ps.text, size);
    ps.next = ps.text;
    char *s = next_line(&ps), *tok[MAX_TOKENS], *comment;
    if (!s) {
        free(ps.text);
        return idm_fail(IDM_ERR_FORMAT, "%s:1: an empty file", path);
    }
    char title[160];
    snprintf(title, sizeof title, "%s", s);
    atoms a;
    memset(&a, 0, sizeof a);
    header_seen seen = {0};
    bool section = false;
    int nt = 0;
    while (!section && (s = next_line(&ps))) {
        nt = split(s, tok, &comment);
        if (nt == 0)
            continue;
        if (nt > MAX_TOKENS) {
            st = pfail(&ps, ps.line, "more than %d words on a header line", MAX_TOKENS);
            goto done;
        }
        if ((st = header_line(&ps, tok, nt, &a, &seen, &section)) != IDM_OK)
            goto done;
    }
    if (!section) {
        st = pfail(&ps, ps.line, "no Atoms section");
        goto done;
    }
    const char *missing = !seen.atoms ? "N atoms" : !seen.types ? "N atom types" : !seen.x ? "xlo xhi"
                          : !seen.y ? "ylo yhi" : !seen.z ? "zlo zhi" : NULL;
    if (missing) {
        st = pfail(&ps, ps.line, "the header has no '%s' line", missing);
        goto done;
    }
    if (!(a.zlo < 0 && a.zhi > 0)) {
        st = pfail(&ps, ps.line, "zlo zhi = %g %g: a 2D box holds z = 0 strictly inside", a.zlo, a.zhi);
        goto done;
    }
    /* an atom's row is at least 14 bytes ("1 1 1 1 1 1 0\n"): no memory for a count the file cannot hold */
    if (a.n > (int64_t)(size / 14)) {
        st = pfail(&ps, ps.line, "the header's %" PRId64 " atoms cannot be in a file of %zu bytes", a.n, size);
        goto done;
    }
    if ((st = atoms_alloc(&a, &ps)) != IDM_OK)
        goto done;
    if ((st = read_sections(&ps, tok, nt, comment, &a)) != IDM_OK)
        goto done;
    if (a.velocities)
        for (int64_t k = 0; k < a.n; k++)
            if (!a.vel_line[k]) { /* counts matched, ids are unique: cannot happen, but say so if it does */
                st = pfail(&ps, ps.line, "atom %" PRId64 " has no velocity", k + 1);
                goto done;
            }

    /* the bed, checked against the parameters */
    const double dg = p->material.grain_diameter, tol = 1e-9;
    double dmin = INFINITY, dmax = 0.0, area = 0.0;
    for (int64_t k = 0; k < a.n; k++) {
        const int line = a.atom_line[k];
        if (a.x[k] < a.xlo || a.x[k] > a.xhi || a.y[k] < a.ylo || a.y[k] > a.yhi) {
            st = pfail(&ps, line, "atom %" PRId64 " at (%.17g, %.17g) is outside the box [%g, %g] x [%g, %g]", k + 1,
                       a.x[k], a.y[k], a.xlo, a.xhi, a.ylo, a.yhi);
            goto done;
        }
        dmin = fmin(dmin, a.d[k]);
        dmax = fmax(dmax, a.d[k]);
        area += 0.25 * M_PI * a.d[k] * a.d[k];
    }
    /* a bed fills its box; the engine's cell grid covers it (O(box area) cells) */
    const double box_area = (a.xhi - a.xlo) * (a.yhi - a.ylo);
    if (!(box_area <= 100.0 * area)) {
        st = pfail(&ps, seen.box_line, "the box, %g m x %g m, is more than 100 times the area of its %" PRId64
                   " grains (%g m^2): not a bed", a.xhi - a.xlo, a.yhi - a.ylo, a.n, area);
        goto done;
    }
    for (int64_t k = 0; k < a.n; k++) {
        const double rel = a.d[k] / dg;
        if (rel < p->bed.diameter_min * (1 - tol) || rel > p->bed.diameter_max * (1 + tol)) {
            st = pfail(&ps, a.atom_line[k],
                       "atom %" PRId64 ": diameter %g m is %.4g d_g, outside bed.diameter_min..diameter_max = "
                       "%g..%g of material.grain_diameter = %g m; the file's diameters span %g..%g m: give the "
                       "grains' size (--set material.grain_diameter=... --set bed.diameter_min=... "
                       "--set bed.diameter_max=...)",
                       k + 1, a.d[k], rel, p->bed.diameter_min, p->bed.diameter_max, dg, dmin, dmax);
            goto done;
        }
    }
    if ((st = idm_bed_alloc(out, (int)a.n)) != IDM_OK)
        goto done;
    out->params = *p;
    out->width = a.xhi - a.xlo;
    out->box_height = a.yhi - a.ylo;
    for (int64_t k = 0; k < a.n; k++) {
        out->x[k] = a.x[k] - a.xlo;
        out->y[k] = a.y[k] - a.ylo;
        out->vx[k] = a.vx[k];
        out->vy[k] = a.vy[k];
        out->r[k] = 0.5 * a.d[k];
        /* as a world makes it (bed.c: idm_bed_from_world) */
        out->m[k] = 1.0 / (1.0 / idm_params_grain_mass(p, 2.0 * out->r[k]));
        out->id[k] = (uint32_t)k;
        const double m_file = a.rho[k] * M_PI * a.d[k] * a.d[k] * a.d[k] / 6.0;
        if (!ignore_density && !(fabs(m_file / out->m[k] - 1.0) <= tol)) {
            char hint[256];
            density_hint(&a, p, hint, sizeof hint);
            st = pfail(&ps, a.atom_line[k],
                       "atom %" PRId64 ": its density %.6g kg/m^3 gives it a sphere's mass %.6g kg; the mass model "
                       "(mass.model = %s, material.grain_density = %g kg/m^3, mass.slab_factor = %g) gives %.6g kg, "
                       "which the file would write as density %.6g: %s, or --ignore-density to take the model's masses",
                       k + 1, a.rho[k], m_file, idm_mass_model_name(p->mass.model), p->material.grain_density,
                       p->mass.slab_factor, out->m[k], out->m[k] / (M_PI * a.d[k] * a.d[k] * a.d[k] / 6.0), hint);
            goto done;
        }
    }
    if ((st = check_overlaps(&ps, &a, p, out)) != IDM_OK)
        goto done;
    if ((st = idm_bed_measure(out)) != IDM_OK)
        goto done;

    idm_bed_provenance *pv = &out->prov;
    snprintf(pv->program_version, sizeof pv->program_version, "%s", IDM_VERSION_STRING);
    time_t now = time(NULL);
    struct tm tmv;
    gmtime_r(&now, &tmv);
    strftime(pv->created, sizeof pv->created, "%Y-%m-%dT%H:%M:%SZ", &tmv);
    char shift[128] = "", omega[128] = "";
    if (a.xlo != 0 || a.ylo != 0)
        snprintf(shift, sizeof shift, "; positions shifted by (%.17g, %.17g) m to put the walls at x = 0", -a.xlo,
                 -a.ylo);
    if (a.max_omega > 0)
        snprintf(omega, sizeof omega, "; angular velocities dropped (frictionless grains), largest %.3g rad/s",
                 a.max_omega);
    char shown[256];
    snprintf(shown, sizeof shown, "%s", path);
    snprintf(pv->protocol, sizeof pv->protocol,
             "imported from LAMMPS data file '%s' (FNV-1a 64 %016" PRIx64 ", %" PRId64 " atoms, title '%.100s'); "
             "masses from mass.model = %s, material.grain_density = %.17g kg/m^3, mass.slab_factor = %.17g (%s); %s%s%s",
             shown, file_sum, a.n, title, idm_mass_model_name(p->mass.model), p->material.grain_density,
             p->mass.slab_factor, ignore_density ? "the file's densities ignored" : "the file's densities give the same",
             a.velocities ? "velocities from the file" : "no Velocities section: at rest", shift, omega);
    pv->seed = 0;
    pv->sim_time = 0;
    pv->steps = 0;
    pv->wall_seconds = idm_clock_seconds() - t0;
done:
    if (st != IDM_OK)
        idm_bed_free(out);
    atoms_free(&a);
    free(ps.text);
    return st;
}
