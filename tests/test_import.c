/* LAMMPS import: export then import gives the same bed bit for bit (a
 * synthetic bed of awkward doubles, and a prepared one), the file's
 * variants that LAMMPS and LIGGGHTS write are read, and every class of bad
 * input is refused with FILE:LINE: and an empty bed. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "impactdem/bed.h"
#include "impactdem/prepare.h"

static char dir[64];

static const char *tpath(const char *name)
{
    static char buf[8][128];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

static char *slurp(const char *path, long *size)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    *size = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)*size + 1);
    assert_int_equal(fread(s, 1, (size_t)*size, f), (size_t)*size);
    s[*size] = '\0';
    fclose(f);
    return s;
}

static void assert_same_bed(const idm_bed *a, const idm_bed *b)
{
    assert_int_equal(a->n, b->n);
    assert_memory_equal(&a->width, &b->width, sizeof a->width);
    assert_memory_equal(&a->box_height, &b->box_height, sizeof a->box_height);
    const size_t n = (size_t)a->n;
    assert_memory_equal(a->x, b->x, n * sizeof *a->x);
    assert_memory_equal(a->y, b->y, n * sizeof *a->y);
    assert_memory_equal(a->vx, b->vx, n * sizeof *a->vx);
    assert_memory_equal(a->vy, b->vy, n * sizeof *a->vy);
    assert_memory_equal(a->r, b->r, n * sizeof *a->r);
    assert_memory_equal(a->m, b->m, n * sizeof *a->m);
    assert_memory_equal(a->id, b->id, n * sizeof *a->id);
    const char *sa, *ka, *sb, *kb;
    char va[64], vb[64];
    int i = 0;
    for (; idm_params_entry(&a->params, i, &sa, &ka, va, sizeof va); i++) {
        assert_true(idm_params_entry(&b->params, i, &sb, &kb, vb, sizeof vb));
        assert_string_equal(va, vb);
    }
    assert_false(idm_params_entry(&b->params, i, &sb, &kb, vb, sizeof vb));
    assert_memory_equal(&a->props, &b->props, sizeof a->props);
}

/* A bed of 48 grains on a loose lattice, each number carrying all 53 bits
 * (and velocities of -0, a subnormal, a huge exponent), masses by the model
 * as a world makes them. */
static void awkward_bed(idm_bed *b)
{
    assert_int_equal(idm_bed_alloc(b, 48), IDM_OK);
    b->width = 0.0200000000000000004; /* not a short decimal */
    b->box_height = 0.0300000000000000017;
    uint64_t s = 0x9e3779b97f4a7c15ULL;
    for (int i = 0; i < 48; i++) {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        const double u = (double)(s >> 11) / 9007199254740992.0;
        b->r[i] = 1e-3 * (0.41 + 0.18 * u) ;
        b->x[i] = 0.0014 + 0.0024 * (i % 8) + 1e-5 * u;
        b->y[i] = 0.0007 + 0.0024 * (i / 8) + 3e-5 * u;
        b->vx[i] = (u - 0.5) * 0.731;
        b->vy[i] = i == 0 ? -0.0 : i == 1 ? 4.9406564584124654e-324 : i == 2 ? 2.5e-310 : -u / 3.0;
        b->m[i] = 1.0 / (1.0 / idm_params_grain_mass(&b->params, 2.0 * b->r[i]));
        b->id[i] = (uint32_t)i;
    }
    assert_int_equal(idm_bed_measure(b), IDM_OK);
}

static void export_import_is_bit_for_bit(void **state)
{
    (void)state;
    idm_bed a, b, c;
    awkward_bed(&a);
    assert_int_equal(idm_bed_export_lammps(&a, tpath("a.data")), IDM_OK);
    assert_int_equal(idm_bed_import_lammps(tpath("a.data"), &a.params, false, &b), IDM_OK);
    assert_same_bed(&a, &b);
    assert_non_null(strstr(b.prov.protocol, "imported from LAMMPS data file"));
    assert_non_null(strstr(b.prov.protocol, "mass.model = slab"));
    assert_non_null(strstr(b.prov.protocol, "velocities from the file"));
    /* and it is a bed file like any other: saved, loaded, exported again to the same text */
    assert_int_equal(idm_bed_save(&b, tpath("b.h5")), IDM_OK);
    assert_int_equal(idm_bed_load(&c, tpath("b.h5")), IDM_OK);
    assert_same_bed(&a, &c);
    assert_string_equal(c.prov.protocol, b.prov.protocol);
    assert_int_equal(idm_bed_export_lammps(&c, tpath("c.data")), IDM_OK);
    long na, nc;
    char *ta = slurp(tpath("a.data"), &na), *tc = slurp(tpath("c.data"), &nc);
    assert_int_equal(na, nc);
    assert_memory_equal(ta, tc, (size_t)na);
    free(ta);
    free(tc);
    idm_bed_free(&a);
    idm_bed_free(&b);
    idm_bed_free(&c);
}

static void prepared_bed_round_trip(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = 1;
    p.bed.seed = 3;
    p.material.grain_density = 2500; /* not the default: the parameters go with the import */
    p.mass.model = IDM_MASS_SPHERE;
    idm_bed a, b;
    assert_int_equal(idm_bed_prepare(&p, 0.02, 120, &a, NULL, NULL), IDM_OK);
    assert_int_equal(idm_bed_export_lammps(&a, tpath("p.data")), IDM_OK);
    assert_int_equal(idm_bed_import_lammps(tpath("p.data"), &a.params, false, &b), IDM_OK);
    assert_same_bed(&a, &b);
    assert_non_null(strstr(b.prov.protocol, "mass.model = sphere, material.grain_density = 2500"));
    idm_bed_free(&b);
    /* with the default material the file's densities give other masses: refused, named */
    idm_params q;
    idm_params_default(&q);
    assert_int_equal(idm_bed_import_lammps(tpath("p.data"), &q, false, &b), IDM_ERR_FORMAT);
    assert_non_null(strstr(idm_last_error(), "p.data:"));
    assert_non_null(strstr(idm_last_error(), "--set mass.model=sphere --set material.grain_density=2500"));
    assert_non_null(strstr(idm_last_error(), "its densities are spheres' of 2500 kg/m^3"));
    print_message("refused: %s\n", idm_last_error());
    assert_int_equal(b.n, 0);
    /* or taken with the model's masses, when asked */
    assert_int_equal(idm_bed_import_lammps(tpath("p.data"), &q, true, &b), IDM_OK);
    assert_memory_equal(a.x, b.x, (size_t)a.n * sizeof *a.x);
    assert_true(b.m[0] == 1.0 / (1.0 / idm_params_grain_mass(&q, 2 * b.r[0])));
    assert_non_null(strstr(b.prov.protocol, "densities ignored"));
    idm_bed_free(&a);
    idm_bed_free(&b);
}

/* The lines of a small valid file: 3 atoms, 1-based line numbers below. */
enum { LINES = 20 };
static char base[LINES + 1][160];

static void make_base(void)
{
    idm_params p;
    idm_params_default(&p);
    const double d[3] = {0.001, 0.0012, 0.0009};
    double rho[3];
    for (int i = 0; i < 3; i++)
        rho[i] = idm_params_grain_mass(&p, d[i]) / (M_PI * d[i] * d[i] * d[i] / 6.0);
    const char *fixed[LINES + 1] = {
        NULL, "LAMMPS data file, three grains", "", "3 atoms", "1 atom types", "",
        "0 0.01 xlo xhi", "0 0.02 ylo yhi", "-0.0005 0.0005 zlo zhi", "", "Atoms # sphere", "",
        NULL, NULL, NULL, "", "Velocities", "", "1 0.01 -0.3 0 0 0 0", "2 -0.02 0.125 0 0 0 0",
        "3 0 1e-5 0 0 0 0"};
    for (int l = 1; l <= LINES; l++)
        if (fixed[l])
            snprintf(base[l], sizeof base[l], "%s", fixed[l]);
    snprintf(base[12], sizeof base[12], "1 1 0.001 %.17g 0.002 0.0005 0", rho[0]);
    snprintf(base[13], sizeof base[13], "2 1 0.0012 %.17g 0.005 0.0006 0", rho[1]);
    snprintf(base[14], sizeof base[14], "3 1 0.0009 %.17g 0.008 0.00045 0", rho[2]);
}

typedef struct edit {
    int line;                  /* 1..LINES, 0: none */
    const char *text;          /* NULL: the line is left out */
} edit;

/* Write the base file with edits e[0..ne); `eol` ends each line. */
static const char *write_edits(const char *name, const edit *e, int ne, const char *eol)
{
    const char *path = tpath(name);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    for (int l = 1; l <= LINES; l++) {
        const char *text = base[l];
        for (int k = 0; k < ne; k++)
            if (e[k].line == l)
                text = e[k].text;
        if (text)
            fprintf(f, "%s%s", text, eol);
    }
    fclose(f);
    return path;
}

static const char *write_variant(const char *name, edit e1, edit e2, const char *eol)
{
    const edit e[2] = {e1, e2};
    return write_edits(name, e, 2, eol);
}

/* The density written on line l of the base file. */
static double base_density(int l)
{
    double rho;
    assert_int_equal(sscanf(base[l], "%*d %*d %*g %lg", &rho), 1);
    return rho;
}

static void variants_are_read(void **state)
{
    (void)state;
    make_base();
    idm_params p;
    idm_params_default(&p);
    idm_bed b;
    const edit none = {0, NULL};
    /* as written: three grains, ids 1..3 -> 0..2, velocities */
    assert_int_equal(idm_bed_import_lammps(write_variant("ok.data", none, none, "\n"), &p, false, &b), IDM_OK);
    assert_int_equal(b.n, 3);
    assert_true(b.width == 0.01 && b.box_height == 0.02);
    assert_true(b.x[1] == 0.005 && b.y[1] == 0.0006 && b.r[1] == 0.0006 && b.vx[1] == -0.02 && b.vy[1] == 0.125);
    idm_bed_free(&b);
    /* CRLF, comments, LIGGGHTS's style name, image flags of 0 */
    char line12[200];
    snprintf(line12, sizeof line12, "%s 0 0 0   # a comment", base[12]);
    assert_int_equal(idm_bed_import_lammps(write_variant("crlf.data", (edit){10, "Atoms # granular"},
                                                          (edit){12, line12}, "\r\n"), &p, false, &b), IDM_OK);
    assert_int_equal(b.n, 3);
    assert_true(b.x[0] == 0.002 && b.vy[0] == -0.3);
    idm_bed_free(&b);
    /* no Velocities section: at rest */
    const edit cut[] = {{15, NULL}, {16, NULL}, {17, NULL}, {18, NULL}, {19, NULL}, {20, NULL}};
    assert_int_equal(idm_bed_import_lammps(write_edits("still.data", cut, 6, "\n"), &p, false, &b), IDM_OK);
    assert_true(b.vx[0] == 0 && b.vy[2] == 0);
    assert_non_null(strstr(b.prov.protocol, "no Velocities section: at rest"));
    idm_bed_free(&b);
    /* a box from x = 1: moved to put the walls at 0, and recorded */
    char l12[160], l13[160], l14[160];
    snprintf(l12, sizeof l12, "1 1 0.001 %.17g 1.002 0.0005 0", base_density(12));
    snprintf(l13, sizeof l13, "2 1 0.0012 %.17g 1.005 0.0006 0", base_density(13));
    snprintf(l14, sizeof l14, "3 1 0.0009 %.17g 1.008 0.00045 0", base_density(14));
    const edit shift[] = {{6, "1 1.01 xlo xhi"}, {12, l12}, {13, l13}, {14, l14}};
    assert_int_equal(idm_bed_import_lammps(write_edits("shift.data", shift, 4, "\n"), &p, false, &b), IDM_OK);
    assert_true(fabs(b.width - 0.01) < 1e-15 && fabs(b.x[0] - 0.002) < 1e-15 && fabs(b.x[2] - 0.008) < 1e-15);
    assert_non_null(strstr(b.prov.protocol, "positions shifted by (-1, -0) m"));
    idm_bed_free(&b);
    /* angular velocities: dropped (frictionless grains), recorded */
    assert_int_equal(idm_bed_import_lammps(write_variant("spin.data", (edit){18, "1 0.01 -0.3 0 0 0 2.5"}, none,
                                                          "\n"), &p, false, &b), IDM_OK);
    assert_non_null(strstr(b.prov.protocol, "angular velocities dropped (frictionless grains), largest 2.5 rad/s"));
    idm_bed_free(&b);
}

typedef struct refusal {
    edit e1, e2;
    int line;                  /* expected in the message */
    const char *says;
} refusal;

static void bad_inputs_are_refused(void **state)
{
    (void)state;
    make_base();
    char nan_x[160], inf_d[160], x_out[160], left[160], floor_[160], overlap[160], z[160], img[160], type2[160],
        big[160], dens[160], junk[160];
    const double rho[3] = {base_density(12), base_density(13), base_density(14)};
    snprintf(nan_x, sizeof nan_x, "2 1 0.0012 %.17g nan 0.0006 0", rho[1]);
    snprintf(inf_d, sizeof inf_d, "2 1 inf %.17g 0.005 0.0006 0", rho[1]);
    snprintf(x_out, sizeof x_out, "2 1 0.0012 %.17g 0.011 0.0006 0", rho[1]);
    snprintf(left, sizeof left, "1 1 0.001 %.17g 0.0003 0.0005 0", rho[0]);
    snprintf(floor_, sizeof floor_, "1 1 0.001 %.17g 0.002 0.0003 0", rho[0]);
    snprintf(overlap, sizeof overlap, "2 1 0.0012 %.17g 0.0025 0.0012 0", rho[1]);
    snprintf(z, sizeof z, "1 1 0.001 %.17g 0.002 0.0005 1e-4", rho[0]);
    snprintf(img, sizeof img, "1 1 0.001 %.17g 0.002 0.0005 0 0 1 0", rho[0]);
    snprintf(type2, sizeof type2, "2 2 0.0012 %.17g 0.005 0.0006 0", rho[1]);
    snprintf(big, sizeof big, "1 1 0.002 %.17g 0.002 0.0011 0", rho[0] / 8);
    snprintf(dens, sizeof dens, "3 1 0.0009 2500 0.008 0.00045 0");
    snprintf(junk, sizeof junk, "2 1 0.0012 %.17g 0.005abc 0.0006 0", rho[1]);
    const edit none = {0, NULL};
    const refusal cases[] = {
        {{3, "4 atoms"}, none, 10, "the Atoms section has 3 lines, the header 4 atoms"},
        {{3, "2 atoms"}, none, 14, "more lines than the header's 2 atoms"},
        {{3, "0 atoms"}, none, 3, "the count must be an integer from 1"},
        {{7, ""}, none, 10, "no 'ylo yhi' line"},
        {{4, NULL}, none, 9, "no 'N atom types' line"}, /* a line left out: Atoms moves up */
        {{6, "0.01 0 xlo xhi"}, none, 6, "the box is empty"},
        {{6, "0 1e90 xlo xhi"}, none, 6, "is more than 100 times the area of its 3 grains"},
        {{8, "0 0.001 zlo zhi"}, none, 10, "a 2D box holds z = 0 strictly inside"},
        {{9, "0 0 0 xy xz yz"}, none, 9, "triclinic"},
        {{9, "2 bonds"}, none, 9, "a bed holds spheres alone"},
        {{9, "7 widgets"}, none, 9, "'widgets' is not a header line"},
        {{7, "0 0.02 ylo yhi"}, {9, "0 0.02 ylo yhi"}, 9, "given twice"},
        {{10, "Atoms # atomic"}, none, 10, "atom_style atomic is not sphere"},
        {{10, "Atoms # ellipsoid"}, none, 10, "atom_style ellipsoid is not sphere"},
        {{12, "1 1 0.001 0.002 0.0005"}, none, 12, "5 columns where atom_style sphere has 7"},
        {{13, "2 1 0.0012 1 0.005 0.0006 0 0 0 0 0 0 0 0 0 0 0 0"}, none, 13, "more than 16 words on a line"},
        {{16, "Velocities a b c d e f g h i j k l m n o p q"}, none, 16, "more than 16 words on a line"},
        {{14, "4 1 0.0009 1 0.008 0.00045 0"}, none, 14, "atom id 4 is not one of 1..3"},
        {{14, "2 1 0.0009 1 0.008 0.00045 0"}, none, 14, "atom id 2 appears twice (first at line 13)"},
        {{13, nan_x}, none, 13, "x 'nan' is not a finite number"},
        {{13, junk}, none, 13, "x '0.005abc' is not a finite number"},
        {{13, inf_d}, none, 13, "diameter 'inf' is not a finite number"},
        {{13, x_out}, none, 13, "is outside the box"},
        {{12, left}, none, 12, "overlaps the left wall (x = xlo) by"},
        {{12, floor_}, none, 12, "overlaps the floor (y = ylo) by"},
        {{13, overlap}, none, 13, "atoms 1 (line 12) and 2 (line 13) overlap by"},
        {{12, z}, none, 12, "z = 0.0001: a 2D bed"},
        {{12, img}, none, 12, "image flag '1'"},
        {{4, "2 atom types"}, {13, type2}, 13, "atom 2 has type 2, line 12 type 1"},
        {{13, type2}, none, 13, "type '2' is not one of the header's 1..1 atom types"},
        {{12, big}, none, 12, "outside bed.diameter_min..diameter_max"},
        {{14, dens}, none, 14, "its density 2500 kg/m^3 gives it a sphere's mass"},
        {{18, "1 0.01 -0.3 0.1 0 0 0"}, none, 18, "vz = 0.1: a 2D bed"},
        {{20, "5 0 1e-5 0 0 0 0"}, none, 20, "velocity of atom 5, not one of the 1..3 atoms"},
        {{20, "1 0 1e-5 0 0 0 0"}, none, 20, "velocity of atom 1 given twice (first at line 18)"},
        {{19, "2 -0.02 0.125 0 0 0"}, none, 19, "6 columns where the Velocities"},
        {{16, "Masses"}, none, 16, "section 'Masses'"},
        {{16, "Bonds"}, none, 16, "section 'Bonds'"},
        {{11, "1 1 0.001 1 0.002 0.0005 0"}, {10, ""}, 11, "a line of numbers in the header: no 'Atoms' line"},
        {{10, NULL}, {12, NULL}, 11, "a line of numbers in the header: no 'Atoms' line"},
    };
    idm_params p;
    idm_params_default(&p);
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const refusal *c = &cases[k];
        char name[32];
        snprintf(name, sizeof name, "bad%zu.data", k);
        const char *path = write_variant(name, c->e1, c->e2, "\n");
        idm_bed b;
        memset(&b, 0xab, sizeof b);
        idm_status st = idm_bed_import_lammps(path, &p, false, &b);
        char want[200];
        snprintf(want, sizeof want, "%s:%d: ", path, c->line);
        if (st != IDM_ERR_FORMAT || strncmp(idm_last_error(), want, strlen(want)) != 0 ||
            !strstr(idm_last_error(), c->says))
            fail_msg("case %zu: status %d, message '%s'; wanted '%s...%s'", k, (int)st, idm_last_error(), want,
                     c->says);
        assert_int_equal(b.n, 0);
        assert_null(b.x);
        assert_null(b.id);
    }
    /* and whole-file problems */
    idm_bed b;
    FILE *f = fopen(tpath("empty.data"), "wb");
    fclose(f);
    assert_int_equal(idm_bed_import_lammps(tpath("empty.data"), &p, false, &b), IDM_ERR_FORMAT);
    assert_non_null(strstr(idm_last_error(), "empty.data:1: an empty file"));
    f = fopen(tpath("header.data"), "wb");
    for (int l = 1; l <= 9; l++)
        fprintf(f, "%s\n", base[l]);
    fclose(f);
    assert_int_equal(idm_bed_import_lammps(tpath("header.data"), &p, false, &b), IDM_ERR_FORMAT);
    assert_non_null(strstr(idm_last_error(), "no Atoms section"));
    assert_int_equal(idm_bed_import_lammps(tpath("missing.data"), &p, false, &b), IDM_ERR_IO);
    assert_non_null(strstr(idm_last_error(), "missing.data"));
}

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/idm_test_import_%d", (int)getpid());
    return mkdir(dir, 0777);
}

static int teardown(void **state)
{
    (void)state;
    if (getenv("IDM_KEEP_TEST_FILES"))
        return 0;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    return system(cmd) == 0 ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(export_import_is_bit_for_bit),
        cmocka_unit_test(prepared_bed_round_trip),
        cmocka_unit_test(variants_are_read),
        cmocka_unit_test(bad_inputs_are_refused),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
