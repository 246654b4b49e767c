/* Bed files: a saved bed loads back bit for bit; a file that is not a
 * complete valid bed is refused whole, with the file and the problem named,
 * and leaves the output bed empty; a failed save never damages the file it
 * was replacing and leaves no temporary file behind.
 *
 * Files are sealed (header, size, whole-file checksum; docs/bed-format.md):
 * the seal tests damage a saved file anywhere and require a refusal by the
 * seal, before HDF5 parses anything. The tests of the checks behind the seal
 * edit a file through HDF5 and then reseal it, as if the damage had been
 * there when the file was written. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <dirent.h>
#include <fcntl.h>
#include <hdf5.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "impactdem/bed.h"
#include "file_edits.h"
#include "io/bed_file_parts.h"
#include "io/io_internal.h"
#include "util/rng.h"

static char dir[64];

static const char *tpath(const char *name)
{
    static char buf[8][128];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

/* A bed with every field set to something a default would not give. */
static void make_bed(idm_bed *b, int n, uint64_t seed)
{
    assert_int_equal(idm_bed_alloc(b, n), IDM_OK);
    idm_rng rng;
    idm_rng_seed(&rng, seed);
    b->width = 0.04;
    b->box_height = 0.08;
    b->params.contact.gamma = 0.0123456789012345;
    b->params.contact.clamp_attraction = true;
    b->params.mass.model = IDM_MASS_SPHERE;
    b->params.integration.threads = 3;
    b->params.bed.seed = 18446744073709551557ULL; /* > 2^53: must survive exactly */
    b->params.impact.impact_speed = 1.0 / 3.0;
    for (int i = 0; i < n; i++)
        b->id[i] = (uint32_t)i;
    for (int i = n - 1; i > 0; i--) { /* shuffled ids: order must be kept */
        int j = (int)(idm_rng_next(&rng) % (uint64_t)(i + 1));
        uint32_t t = b->id[i];
        b->id[i] = b->id[j];
        b->id[j] = t;
    }
    for (int i = 0; i < n; i++) {
        double r = 0.5e-3 * idm_rng_range(&rng, 0.8, 1.2);
        b->r[i] = r;
        b->x[i] = idm_rng_range(&rng, r, b->width - r);
        b->y[i] = idm_rng_range(&rng, r, 0.03);
        b->vx[i] = idm_rng_range(&rng, -1e-3, 1e-3);
        b->vy[i] = idm_rng_range(&rng, -1e-3, 1e-3);
        b->m[i] = idm_params_grain_mass(&b->params, 2 * r);
    }
    b->props = (idm_bed_properties){.packing_fraction = NAN, .surface_y = 0.0291, .surface_roughness = 1.0 / 7.0,
                                    .coordination = 3.987654321, .mean_overlap = 1.5e-7, .max_overlap = 2.5e-6,
                                    .kinetic_energy = 1e-12, .max_speed = 4e-4, .bulk_y_min = 0.003,
                                    .bulk_y_max = 0.026};
    memset(&b->prov, 0, sizeof b->prov);
    snprintf(b->prov.program_version, sizeof b->prov.program_version, "0.1.0-test");
    snprintf(b->prov.created, sizeof b->prov.created, "2024-05-06T07:08:09Z");
    snprintf(b->prov.protocol, sizeof b->prov.protocol, "rain of %d grains; sediment with \xce\x94t = 4e-7 s", n);
    b->prov.seed = 0xfedcba9876543210ULL;
    b->prov.sim_time = 1.25;
    b->prov.steps = 12345678901ULL;
    b->prov.wall_seconds = 42.5;
}

static void assert_beds_identical(const idm_bed *a, const idm_bed *b)
{
    assert_int_equal(a->n, b->n);
    assert_memory_equal(&a->width, &b->width, sizeof a->width);
    assert_memory_equal(&a->box_height, &b->box_height, sizeof a->box_height);
    size_t bytes = (size_t)a->n * sizeof(double);
    if (a->n > 0) {
        assert_memory_equal(a->x, b->x, bytes);
        assert_memory_equal(a->y, b->y, bytes);
        assert_memory_equal(a->vx, b->vx, bytes);
        assert_memory_equal(a->vy, b->vy, bytes);
        assert_memory_equal(a->r, b->r, bytes);
        assert_memory_equal(a->m, b->m, bytes);
        assert_memory_equal(a->id, b->id, (size_t)a->n * sizeof(uint32_t));
    }
    assert_int_equal(a->omega != NULL, b->omega != NULL);
    assert_int_equal(a->n_contacts, b->n_contacts);
    if (a->omega && a->n > 0) {
        assert_memory_equal(a->theta, b->theta, bytes);
        assert_memory_equal(a->omega, b->omega, bytes);
    }
    if (a->n_contacts)
        assert_memory_equal(a->contacts, b->contacts, a->n_contacts * IDM_CONTACT_RECORD * sizeof(double));
    assert_memory_equal(&a->params, &b->params, sizeof a->params);
    assert_memory_equal(&a->props, &b->props, sizeof a->props);
    assert_memory_equal(&a->prov, &b->prov, sizeof a->prov);
}

/* make_bed's, with friction: spins and the history of contacts between
 * neighbours in the arrays and with the walls (values, not a packing) */
static void make_frictional_bed(idm_bed *b, int n, uint64_t seed)
{
    make_bed(b, n, seed);
    b->params.friction.mu = 0.3;
    b->params.friction.mu_roll = 0.01;
    const size_t m = (size_t)n + 2;
    assert_int_equal(idm_bed_alloc_friction(b, m), IDM_OK);
    idm_rng rng;
    idm_rng_seed(&rng, seed + 1);
    for (int i = 0; i < n; i++) {
        b->theta[i] = idm_rng_range(&rng, -10, 10);
        b->omega[i] = idm_rng_range(&rng, -1, 1);
    }
    for (size_t k = 0; k < m; k++) {
        double *q = b->contacts + IDM_CONTACT_RECORD * k;
        const bool wall = k >= (size_t)n;
        q[0] = wall;
        q[1] = (double)(k % (size_t)n);
        q[2] = wall ? (double)(k - (size_t)n) : (double)((k + 1) % (size_t)n);
        q[3] = idm_rng_range(&rng, -1e-8, 1e-8);
        q[4] = idm_rng_range(&rng, -1e-9, 1e-9);
    }
}

static void save_good(const char *path)
{
    idm_bed b;
    make_bed(&b, 500, 7);
    assert_int_equal(idm_bed_save(&b, path), IDM_OK);
    idm_bed_free(&b);
}

static void expect_refused(const char *path, idm_status status, const char *needle)
{
    idm_bed b;
    memset(&b, 0x5a, sizeof b); /* garbage: the loader must not trust or keep it */
    assert_int_equal(idm_bed_load(&b, path), status);
    print_message("refused: %s\n", idm_last_error());
    assert_non_null(strstr(idm_last_error(), path));
    assert_non_null(strstr(idm_last_error(), needle));
    assert_int_equal(b.n, 0);
    assert_null(b.x);
    assert_null(b.y);
    assert_null(b.vx);
    assert_null(b.vy);
    assert_null(b.r);
    assert_null(b.m);
    assert_null(b.id);
    assert_null(b.omega);
    assert_null(b.contacts);
}

static long file_size(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 ? (long)sb.st_size : -1;
}

static bool temp_files_left(void)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    struct dirent *e;
    bool found = false;
    while ((e = readdir(d)))
        if (strstr(e->d_name, ".tmp."))
            found = true;
    closedir(d);
    return found;
}

/* ------------------------------------------------ direct HDF5 edits of a file
 * (each resealed: these test the checks behind the seal) */

static hid_t open_rw(const char *path)
{
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0);
    return f;
}

static void set_int_attr(const char *path, const char *name, long long v)
{
    hid_t f = open_rw(path);
    hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    assert_true(a >= 0);
    assert_true(H5Awrite(a, H5T_NATIVE_LLONG, &v) >= 0);
    H5Aclose(a);
    H5Fclose(f);
    reseal(path);
}

static void set_f64_attr(const char *path, const char *obj, const char *name, double v)
{
    hid_t f = open_rw(path);
    hid_t o = H5Oopen(f, obj, H5P_DEFAULT);
    hid_t a = H5Aopen(o, name, H5P_DEFAULT);
    assert_true(a >= 0);
    assert_true(H5Awrite(a, H5T_NATIVE_DOUBLE, &v) >= 0);
    H5Aclose(a);
    H5Oclose(o);
    H5Fclose(f);
    reseal(path);
}

static void set_str_attr(const char *path, const char *obj, const char *name, const char *value)
{
    hid_t f = open_rw(path);
    hid_t o = H5Oopen(f, obj, H5P_DEFAULT);
    assert_true(o >= 0);
    if (H5Aexists(o, name) > 0)
        assert_true(H5Adelete(o, name) >= 0);
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, strlen(value) + 1);
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(o, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(a >= 0);
    assert_true(H5Awrite(a, t, value) >= 0);
    H5Aclose(a);
    H5Sclose(s);
    H5Tclose(t);
    H5Oclose(o);
    H5Fclose(f);
    reseal(path);
}

/* Change one value of /GROUP/NAME through HDF5; with `fix_checksum` the
 * checksum is recomputed, so that the value checks themselves are tested. */
static void set_dataset_value(const char *path, const char *group, const char *name, size_t i, double v,
                              bool fix_checksum)
{
    hid_t f = open_rw(path);
    char full[64];
    snprintf(full, sizeof full, "/%s/%s", group, name);
    hid_t d = H5Dopen2(f, full, H5P_DEFAULT);
    assert_true(d >= 0);
    hid_t s = H5Dget_space(d);
    const hssize_t n = H5Sget_simple_extent_npoints(s);
    H5Sclose(s);
    bool is_id = strcmp(full, "/grains/id") == 0;
    void *buf = malloc((size_t)n * 8);
    assert_true(H5Dread(d, is_id ? H5T_NATIVE_UINT32 : H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
    if (is_id)
        ((uint32_t *)buf)[i] = (uint32_t)v;
    else
        ((double *)buf)[i] = v;
    assert_true(H5Dwrite(d, is_id ? H5T_NATIVE_UINT32 : H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
    if (fix_checksum) {
        uint64_t sum = is_id ? idm__fnv1a64_u32(buf, (size_t)n) : idm__fnv1a64_f64(buf, (size_t)n);
        hid_t a = H5Aopen(d, "fnv1a64", H5P_DEFAULT);
        assert_true(a >= 0);
        assert_true(H5Awrite(a, H5T_NATIVE_UINT64, &sum) >= 0);
        H5Aclose(a);
    }
    free(buf);
    H5Dclose(d);
    H5Fclose(f);
    reseal(path);
}

static void set_grain_value(const char *path, const char *name, int i, double v, bool fix_checksum)
{
    set_dataset_value(path, "grains", name, (size_t)i, v, fix_checksum);
}

static void copy_prefix(const char *from, const char *to, long bytes)
{
    FILE *in = fopen(from, "rb"), *out = fopen(to, "wb");
    assert_non_null(in);
    assert_non_null(out);
    char *buf = malloc((size_t)bytes);
    assert_int_equal(fread(buf, 1, (size_t)bytes, in), (size_t)bytes);
    assert_int_equal(fwrite(buf, 1, (size_t)bytes, out), (size_t)bytes);
    free(buf);
    fclose(in);
    fclose(out);
}

/* ------------------------------------------------ tests */

static void round_trip_bit_for_bit(void **st)
{
    (void)st;
    idm_bed a, b;
    make_bed(&a, 500, 1);
    const char *path = tpath("round.h5");
    assert_int_equal(idm_bed_save(&a, path), IDM_OK);
    assert_int_equal(idm_bed_load(&b, path), IDM_OK);
    assert_beds_identical(&a, &b);
    assert_int_equal(b.params.bed.seed, 18446744073709551557ULL);
    assert_false(temp_files_left());
    idm_bed_free(&a);
    idm_bed_free(&b);
    unlink(path);
}

/* A frictional bed: its spins and contact history come back bit for bit */
static void frictional_bed_round_trips(void **st)
{
    (void)st;
    idm_bed a, b;
    make_frictional_bed(&a, 300, 3);
    const char *path = tpath("friction.h5");
    assert_int_equal(idm_bed_save(&a, path), IDM_OK);
    assert_int_equal(idm_bed_load(&b, path), IDM_OK);
    assert_non_null(b.omega);
    assert_int_equal(b.n_contacts, 302);
    assert_beds_identical(&a, &b);
    idm_bed_free(&a);
    idm_bed_free(&b);
    make_bed(&a, 300, 3); /* a frictionless bed has none */
    assert_int_equal(idm_bed_save(&a, path), IDM_OK);
    assert_int_equal(idm_bed_load(&b, path), IDM_OK);
    assert_null(b.omega);
    assert_null(b.contacts);
    assert_int_equal(b.n_contacts, 0);
    idm_bed_free(&a);
    idm_bed_free(&b);
    unlink(path);
}

/* A bed written before friction.interpolate_start and
 * friction.reset_with_dashpot existed (both attributes deleted, the file
 * resealed) reads as made with LAMMPS's rules, which it was; an impact on
 * it takes the bed's friction but keeps its own rules. */
static void bed_before_the_friction_rules(void **st)
{
    (void)st;
    idm_bed a, b;
    make_frictional_bed(&a, 300, 5);
    const char *path = tpath("legacy.h5");
    assert_int_equal(idm_bed_save(&a, path), IDM_OK);
    assert_int_equal(idm_bed_load(&b, path), IDM_OK);
    assert_true(b.params.friction.interpolate_start);
    assert_false(b.params.friction.reset_with_dashpot);
    idm_bed_free(&b);
    hid_t f = open_rw(path);
    hid_t g = H5Gopen2(f, "parameters", H5P_DEFAULT);
    assert_true(H5Adelete(g, "friction.interpolate_start") >= 0);
    assert_true(H5Adelete(g, "friction.reset_with_dashpot") >= 0);
    H5Gclose(g);
    /* the metadata checksum without the attributes' terms, as an older
     * version wrote it */
    uint64_t meta;
    hid_t m = H5Aopen(f, "metadata_fnv1a64", H5P_DEFAULT);
    assert_true(m >= 0 && H5Aread(m, H5T_NATIVE_UINT64, &meta) >= 0);
    meta -= idm__bed_meta_term("/parameters", "friction.interpolate_start", "true", 4);
    meta -= idm__bed_meta_term("/parameters", "friction.reset_with_dashpot", "false", 5);
    assert_true(H5Awrite(m, H5T_NATIVE_UINT64, &meta) >= 0);
    H5Aclose(m);
    H5Fclose(f);
    reseal(path);
    assert_int_equal(idm_bed_load(&b, path), IDM_OK);
    assert_false(b.params.friction.interpolate_start);
    assert_true(b.params.friction.reset_with_dashpot);
    idm_params p;
    idm_params_default(&p);
    idm_bed_inherit_params(&b, &p);
    assert_true(p.friction.mu == 0.3);
    assert_true(p.friction.interpolate_start);
    assert_false(p.friction.reset_with_dashpot);
    idm_bed_free(&a);
    idm_bed_free(&b);
    unlink(path);
}

/* Spins or records no frictional bed has, checksums right: refused whole */
static void bad_friction_refused(void **st)
{
    (void)st;
    const char *path = tpath("bad_friction.h5");
    idm_bed b;
    make_frictional_bed(&b, 300, 4);
    const struct {
        const char *name;
        size_t i;
        double v;
        const char *needle;
    } cases[] = {
        {"omega", 7, NAN, "non-finite angle"},
        {"theta", 8, INFINITY, "non-finite angle"},
        {"contacts", 5 * 3 + 0, 7.0, "contact record 3 of 302"},          /* no such kind      */
        {"contacts", 5 * 4 + 2, 300.0, "contact record 4 of 302"},        /* a grain id >= n    */
        {"contacts", 5 * 5 + 2, 5.0, "contact record 5 of 302"},          /* a grain with itself */
        {"contacts", 5 * 301 + 2, 3.0, "contact record 301 of 302"},      /* a wall 3           */
        {"contacts", 5 * 6 + 1, 2.5, "contact record 6 of 302"},          /* not an id          */
        {"contacts", 5 * 9 + 3, NAN, "contact record 9 of 302"},          /* xi                 */
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        assert_int_equal(idm_bed_save(&b, path), IDM_OK);
        set_dataset_value(path, "friction", cases[k].name, cases[k].i, cases[k].v, true);
        expect_refused(path, IDM_ERR_FORMAT, cases[k].needle);
    }
    assert_int_equal(idm_bed_save(&b, path), IDM_OK); /* a frictionless bed's parameters with the arrays */
    set_str_attr(path, "/parameters", "friction.mu", "0");
    set_str_attr(path, "/parameters", "friction.mu_roll", "0");
    expect_refused(path, IDM_ERR_FORMAT, "parameters are frictionless");
    b.contacts[5 * 2] = 2.0; /* the projectile's: no bed has them */
    assert_int_equal(idm_bed_save(&b, path), IDM_ERR_ARGUMENT);
    assert_non_null(strstr(idm_last_error(), "contact record 2 of 302"));
    idm_bed_free(&b);
    unlink(path);
}

static void save_load_save_identical(void **st)
{
    (void)st;
    idm_bed a, b, c;
    make_bed(&a, 500, 2);
    const char *p1 = tpath("first.h5"), *p2 = tpath("second.h5");
    assert_int_equal(idm_bed_save(&a, p1), IDM_OK);
    assert_int_equal(idm_bed_load(&b, p1), IDM_OK);
    assert_int_equal(idm_bed_save(&b, p2), IDM_OK);
    assert_int_equal(idm_bed_load(&c, p2), IDM_OK);
    assert_beds_identical(&b, &c);
    /* no timestamps in the file: the same bed gives the same bytes */
    long n1 = file_size(p1), n2 = file_size(p2);
    assert_true(n1 > 500 * 52);
    assert_int_equal(n1, n2);
    char *f1 = malloc((size_t)n1), *f2 = malloc((size_t)n2);
    FILE *g1 = fopen(p1, "rb"), *g2 = fopen(p2, "rb");
    assert_int_equal(fread(f1, 1, (size_t)n1, g1), (size_t)n1);
    assert_int_equal(fread(f2, 1, (size_t)n2, g2), (size_t)n2);
    fclose(g1);
    fclose(g2);
    assert_memory_equal(f1, f2, (size_t)n1);
    free(f1);
    free(f2);
    idm_bed_free(&a);
    idm_bed_free(&b);
    idm_bed_free(&c);
    unlink(p1);
    unlink(p2);
}

static void empty_bed_round_trips(void **st)
{
    (void)st;
    idm_bed a, b;
    make_bed(&a, 0, 3);
    const char *path = tpath("empty.h5");
    assert_int_equal(idm_bed_save(&a, path), IDM_OK);
    assert_int_equal(idm_bed_load(&b, path), IDM_OK);
    assert_beds_identical(&a, &b);
    idm_bed_free(&a);
    idm_bed_free(&b);
    unlink(path);
}

static void missing_and_foreign_files_refused(void **st)
{
    (void)st;
    expect_refused(tpath("nosuch.h5"), IDM_ERR_IO, "No such file");
    expect_refused(dir, IDM_ERR_IO, "folder");
    const char *text = tpath("text.h5");
    FILE *f = fopen(text, "w");
    fputs("x,y,r\n0.1,0.2,0.001\n", f);
    fclose(f);
    expect_refused(text, IDM_ERR_FORMAT, "not an HDF5 file");
    fclose(fopen(text, "w"));
    expect_refused(text, IDM_ERR_FORMAT, "empty");
    unlink(text);
}

static void truncated_file_refused(void **st)
{
    (void)st;
    const char *good = tpath("good.h5"), *half = tpath("half.h5");
    save_good(good);
    copy_prefix(good, half, file_size(good) / 2);
    expect_refused(half, IDM_ERR_FORMAT, "truncated");
    copy_prefix(good, half, 200); /* the superblock and little else */
    expect_refused(half, IDM_ERR_FORMAT, half);
    unlink(good);
    unlink(half);
}

static void wrong_format_refused(void **st)
{
    (void)st;
    const char *path = tpath("fmt.h5");
    save_good(path);
    set_int_attr(path, "format_version", 99);
    expect_refused(path, IDM_ERR_FORMAT, "format_version 99");
    save_good(path);
    set_str_attr(path, "/", "format", "someone-else");
    expect_refused(path, IDM_ERR_FORMAT, "not an impactdem bed file");
    /* an HDF5 file of something else entirely */
    hid_t f = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    H5Fclose(f);
    expect_refused(path, IDM_ERR_FORMAT, "not an impactdem bed file");
    unlink(path);
}

static void structure_errors_refused(void **st)
{
    (void)st;
    const char *path = tpath("struct.h5");
    save_good(path);
    hid_t f = open_rw(path);
    assert_true(H5Ldelete(f, "/grains/vy", H5P_DEFAULT) >= 0);
    H5Fclose(f);
    reseal(path);
    expect_refused(path, IDM_ERR_FORMAT, "missing dataset /grains/vy");

    save_good(path);
    set_int_attr(path, "n", 501);
    expect_refused(path, IDM_ERR_FORMAT, "has 500 values but the file declares n = 501");

    save_good(path);
    f = open_rw(path);
    assert_true(H5Adelete_by_name(f, "/properties", "max_speed", H5P_DEFAULT) >= 0);
    H5Fclose(f);
    reseal(path);
    expect_refused(path, IDM_ERR_FORMAT, "missing attribute /properties/max_speed");

    save_good(path);
    f = open_rw(path);
    assert_true(H5Adelete_by_name(f, "/grains/r", "fnv1a64", H5P_DEFAULT) >= 0);
    H5Fclose(f);
    reseal(path);
    expect_refused(path, IDM_ERR_FORMAT, "/grains/r/fnv1a64");
    unlink(path);
}

static void checksum_mismatch_refused(void **st)
{
    (void)st;
    const char *path = tpath("flip.h5");
    save_good(path);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    hid_t d = H5Dopen2(f, "/grains/x", H5P_DEFAULT);
    haddr_t off = H5Dget_offset(d);
    H5Dclose(d);
    H5Fclose(f);
    assert_true(off != HADDR_UNDEF);
    int fd = open(path, O_RDWR);
    unsigned char byte;
    assert_int_equal(pread(fd, &byte, 1, (off_t)off + 8 * 123 + 2), 1);
    byte ^= 0x10; /* a tiny change of one position: still inside the box */
    assert_int_equal(pwrite(fd, &byte, 1, (off_t)off + 8 * 123 + 2), 1);
    close(fd);
    expect_refused(path, IDM_ERR_FORMAT, "fails its checksum"); /* the seal, first */
    reseal(path);
    expect_refused(path, IDM_ERR_FORMAT, "checksum mismatch in dataset /grains/x");
    /* the same change made through HDF5 without the checksum: refused too */
    save_good(path);
    set_grain_value(path, "m", 5, 1e-6, false);
    expect_refused(path, IDM_ERR_FORMAT, "checksum mismatch in dataset /grains/m");
    unlink(path);
}

/* Plausible edits of attributes (each passes every range check) are caught
 * by the metadata checksum. */
static void altered_attributes_refused(void **st)
{
    (void)st;
    const char *path = tpath("meta.h5");
    save_good(path);
    set_f64_attr(path, "/properties", "surface_y", 0.0301);
    expect_refused(path, IDM_ERR_FORMAT, "metadata checksum mismatch");
    save_good(path);
    set_f64_attr(path, "/", "width", 0.045);
    expect_refused(path, IDM_ERR_FORMAT, "metadata checksum mismatch");
    save_good(path);
    set_str_attr(path, "/parameters", "contact.gamma", "0.07");
    expect_refused(path, IDM_ERR_FORMAT, "metadata checksum mismatch");
    save_good(path);
    set_str_attr(path, "/provenance", "created", "2025-01-01T00:00:00Z");
    expect_refused(path, IDM_ERR_FORMAT, "metadata checksum mismatch");
    save_good(path); /* a value changed with its dataset checksum updated */
    set_grain_value(path, "x", 10, 0.02, true);
    expect_refused(path, IDM_ERR_FORMAT, "metadata checksum mismatch");
    unlink(path);
}

static void bad_values_refused(void **st)
{
    (void)st;
    const char *path = tpath("values.h5");
    save_good(path);
    set_grain_value(path, "r", 17, 0.0, true);
    expect_refused(path, IDM_ERR_FORMAT, "grain 17");
    expect_refused(path, IDM_ERR_FORMAT, "radius r = 0 <= 0");
    save_good(path);
    set_grain_value(path, "r", 3, -1e-3, true);
    expect_refused(path, IDM_ERR_FORMAT, "radius");
    save_good(path);
    set_grain_value(path, "x", 9, 0.05, true); /* width is 0.04 */
    expect_refused(path, IDM_ERR_FORMAT, "outside the box");
    save_good(path);
    set_grain_value(path, "y", 9, -1e-4, true);
    expect_refused(path, IDM_ERR_FORMAT, "outside the box");
    save_good(path);
    set_grain_value(path, "vy", 2, NAN, true);
    expect_refused(path, IDM_ERR_FORMAT, "non-finite vy");
    save_good(path);
    set_grain_value(path, "m", 2, INFINITY, true);
    expect_refused(path, IDM_ERR_FORMAT, "non-finite m");
    save_good(path);
    set_grain_value(path, "id", 1, 500, true);
    expect_refused(path, IDM_ERR_FORMAT, "ids must be 0..499");
    unlink(path);
}

static void bad_parameters_refused(void **st)
{
    (void)st;
    const char *path = tpath("params.h5");
    save_good(path);
    set_str_attr(path, "/parameters", "contact.gamma", "-1");
    expect_refused(path, IDM_ERR_FORMAT, "out of range");
    save_good(path);
    set_str_attr(path, "/parameters", "mass.model", "cube");
    expect_refused(path, IDM_ERR_FORMAT, "slab or sphere");
    save_good(path);
    set_str_attr(path, "/parameters", "contact.bogus", "1");
    expect_refused(path, IDM_ERR_FORMAT, "unknown parameter /parameters/contact.bogus");
    save_good(path);
    set_str_attr(path, "/parameters", "bed.diameter_min", "1.5"); /* > diameter_max: fails validation */
    expect_refused(path, IDM_ERR_FORMAT, "diameter_max");
    save_good(path);
    hid_t f = open_rw(path);
    assert_true(H5Adelete_by_name(f, "/parameters", "integration.dt", H5P_DEFAULT) >= 0);
    H5Fclose(f);
    reseal(path);
    expect_refused(path, IDM_ERR_FORMAT, "missing attribute /parameters/integration.dt");
    unlink(path);
}

static void save_into_missing_folder(void **st)
{
    (void)st;
    idm_bed b;
    make_bed(&b, 10, 4);
    char path[128];
    snprintf(path, sizeof path, "%s/no/such/folder/bed.h5", dir);
    assert_int_equal(idm_bed_save(&b, path), IDM_ERR_IO);
    print_message("refused: %s\n", idm_last_error());
    assert_non_null(strstr(idm_last_error(), path));
    assert_int_equal(file_size(path), -1);
    idm_bed_free(&b);
}

static void save_refuses_invalid_bed(void **st)
{
    (void)st;
    idm_bed b;
    make_bed(&b, 10, 5);
    b.r[4] = 0.0;
    const char *path = tpath("invalid.h5");
    assert_int_equal(idm_bed_save(&b, path), IDM_ERR_ARGUMENT);
    assert_non_null(strstr(idm_last_error(), "radius"));
    assert_int_equal(file_size(path), -1);
    b.r[4] = 1e-3;
    b.params.contact.gamma = -1; /* a value a load would refuse */
    assert_int_equal(idm_bed_save(&b, path), IDM_ERR_ARGUMENT);
    assert_non_null(strstr(idm_last_error(), "contact.gamma"));
    assert_int_equal(file_size(path), -1);
    assert_false(temp_files_left());
    idm_bed_free(&b);
}

/* A full disk, simulated with a file size limit: the save fails with
 * IDM_ERR_IO and the good file it was to replace is untouched. */
static void failed_save_keeps_old_file(void **st)
{
    (void)st;
    idm_bed good, big, back;
    make_bed(&good, 500, 7);
    const char *path = tpath("keep.h5");
    assert_int_equal(idm_bed_save(&good, path), IDM_OK);
    make_bed(&big, 4000, 8);

    struct rlimit old, lim;
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    void (*prev)(int) = signal(SIGXFSZ, SIG_IGN);
    lim = old;
    lim.rlim_cur = 32768;
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
    idm_status s = idm_bed_save(&big, path);
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
    signal(SIGXFSZ, prev);
    assert_int_equal(s, IDM_ERR_IO);
    print_message("refused: %s\n", idm_last_error());
    assert_non_null(strstr(idm_last_error(), path));
    assert_false(temp_files_left());
    assert_int_equal(idm_bed_load(&back, path), IDM_OK);
    assert_beds_identical(&good, &back);
    idm_bed_free(&back);

    /* the rename fails (a folder has the name): no temporary file is left */
    const char *folder = tpath("taken");
    assert_int_equal(mkdir(folder, 0755), 0);
    assert_int_equal(idm_bed_save(&good, folder), IDM_ERR_IO);
    print_message("refused: %s\n", idm_last_error());
    assert_non_null(strstr(idm_last_error(), folder));
    assert_false(temp_files_left());
    rmdir(folder);

    idm_bed_free(&good);
    idm_bed_free(&big);
    unlink(path);
}

/* ------------------------------------------------ the seal */

/* A copy of the good file `from` with byte `offset` changed. */
static void copy_flipped(const char *from, const char *to, long offset, unsigned char mask)
{
    long size;
    unsigned char *b = read_all(from, &size);
    assert_true(offset >= 0 && offset < size);
    b[offset] ^= mask;
    write_all(to, b, size);
    free(b);
}

static uint64_t le64(const unsigned char *b)
{
    uint64_t v = 0;
    for (int k = 0; k < 8; k++)
        v |= (uint64_t)b[k] << (8 * k);
    return v;
}

/* The header is what docs/bed-format.md says, computed here independently
 * of the library's seal code, and HDF5 still opens the file (a user block). */
static void seal_layout_as_documented(void **st)
{
    (void)st;
    const char *path = tpath("layout.h5");
    save_good(path);
    long size;
    unsigned char *b = read_all(path, &size);
    assert_true(size > 512 + 500 * 52);
    static const char magic[24] = "IMPACTDEM-BED\n"; /* NUL padded */
    assert_memory_equal(b, magic, 24);
    assert_int_equal(le64(b + 24), IDM_BED_FORMAT_VERSION);
    assert_int_equal(IDM_BED_FORMAT_VERSION, 2);
    assert_int_equal(le64(b + 32), (uint64_t)size);
    uint64_t h = 0xcbf29ce484222325ULL; /* FNV-1a 64, bytes 40..47 as zeros */
    for (long i = 0; i < size; i++) {
        h ^= i >= 40 && i < 48 ? 0u : b[i];
        h *= 0x100000001b3ULL;
    }
    assert_int_equal(le64(b + 40), h);
    for (int i = 48; i < 512; i++)
        assert_int_equal(b[i], 0);
    static const unsigned char hdf5_signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    assert_memory_equal(b + 512, hdf5_signature, 8);
    free(b);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    hid_t fcpl = H5Fget_create_plist(f);
    hsize_t userblock = 0;
    assert_true(H5Pget_userblock(fcpl, &userblock) >= 0);
    assert_int_equal(userblock, 512);
    H5Pclose(fcpl);
    H5Fclose(f);
    unlink(path);
}

/* One changed byte anywhere is refused by the seal, before HDF5 parses the
 * file: 20 places spread over the HDF5 part (superblock, object headers,
 * attributes, data, free space) and every field of the header. */
static void flipped_byte_anywhere_refused(void **st)
{
    (void)st;
    const char *good = tpath("flip_good.h5"), *bad = tpath("flip_bad.h5");
    save_good(good);
    long size = file_size(good);
    for (int k = 0; k < 20; k++) {
        long off = 512 + (long)((double)k * (double)(size - 513) / 19.0);
        copy_flipped(good, bad, off, 0x01);
        expect_refused(bad, IDM_ERR_FORMAT, "fails its checksum");
        copy_flipped(good, bad, off, 0xff);
        expect_refused(bad, IDM_ERR_FORMAT, "the file is corrupt");
    }
    struct { long off; const char *needle; } header[] = {
        {0, "not an impactdem bed file"},  /* magic */
        {12, "not an impactdem bed file"}, /* magic */
        {26, "format version 65538"},      /* version 2 + 2^16 */
        {33, "bytes where its header says"}, /* size +- 256 (which, the file's size decides) */
        {45, "fails its checksum"},        /* the checksum itself */
        {300, "fails its checksum"},       /* the zero padding is covered too */
    };
    for (size_t k = 0; k < sizeof header / sizeof header[0]; k++) {
        copy_flipped(good, bad, header[k].off, 0x01);
        expect_refused(bad, IDM_ERR_FORMAT, header[k].needle);
    }
    idm_bed b; /* the good file itself was never touched */
    assert_int_equal(idm_bed_load(&b, good), IDM_OK);
    idm_bed_free(&b);
    unlink(good);
    unlink(bad);
}

static void truncated_anywhere_refused(void **st)
{
    (void)st;
    const char *good = tpath("cut_good.h5"), *bad = tpath("cut_bad.h5");
    save_good(good);
    long size = file_size(good);
    const long cuts[] = {1, 13, 24, 100, 511, 512, 520, size / 3, size / 2, size - 8, size - 1};
    for (size_t k = 0; k < sizeof cuts / sizeof cuts[0]; k++) {
        copy_prefix(good, bad, cuts[k]);
        expect_refused(bad, IDM_ERR_FORMAT, "truncated");
    }
    unlink(good);
    unlink(bad);
}

static void appended_bytes_refused(void **st)
{
    (void)st;
    const char *path = tpath("longer.h5");
    save_good(path);
    FILE *f = fopen(path, "ab");
    fputc(0, f);
    fclose(f);
    expect_refused(path, IDM_ERR_FORMAT, "longer than written");
    save_good(path);
    long size;
    unsigned char *b = read_all(path, &size);
    unsigned char *twice = malloc(2 * (size_t)size);
    memcpy(twice, b, (size_t)size);
    memcpy(twice + size, b, (size_t)size); /* two beds end to end */
    write_all(path, twice, 2 * size);
    expect_refused(path, IDM_ERR_FORMAT, "longer than written");
    free(twice);
    free(b);
    unlink(path);
}

/* Files without the header: what they are is said from their first bytes;
 * HDF5 is not called on them. */
static void headerless_files_refused(void **st)
{
    (void)st;
    const char *good = tpath("hl_good.h5"), *path = tpath("headerless.h5");
    save_good(good);
    long size;
    unsigned char *b = read_all(good, &size);
    write_all(path, b + 512, size - 512); /* the HDF5 part alone: an unsealed bed */
    expect_refused(path, IDM_ERR_FORMAT, "a bed of an older format");
    expect_refused(path, IDM_ERR_FORMAT, "re-run `impactdem prepare`");
    /* a real bed of format version 1, written before beds were sealed */
    const char *v1 = IDM_TEST_DATA_DIR "/bed_v1.h5";
    expect_refused(v1, IDM_ERR_FORMAT, "a bed of an older format");
    expect_refused(v1, IDM_ERR_FORMAT, "re-run `impactdem prepare`");
    /* a plain HDF5 file of another program */
    hid_t f = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(f >= 0);
    H5Fclose(f);
    expect_refused(path, IDM_ERR_FORMAT, "an HDF5 file without the IMPACTDEM-BED header");
    /* a checkpoint's header */
    idm__seal_header(b, (size_t)size, IDM__CHECKPOINT_MAGIC, 2);
    write_all(path, b, size);
    expect_refused(path, IDM_ERR_FORMAT, "is an impactdem checkpoint, not a bed file");
    /* neither header nor HDF5 */
    memset(b, 'x', 600);
    write_all(path, b, 600);
    expect_refused(path, IDM_ERR_FORMAT, "not an HDF5 file, and no IMPACTDEM-BED header");
    free(b);
    unlink(good);
    unlink(path);
}

/* A valid seal of another format version: older ones are to be prepared
 * again, newer ones are not read. */
static void other_version_header_refused(void **st)
{
    (void)st;
    const char *good = tpath("ver_good.h5"), *path = tpath("ver.h5");
    save_good(good);
    long size;
    unsigned char *b = read_all(good, &size);
    const uint64_t versions[] = {1, 0, 3};
    for (int k = 0; k < 3; k++) {
        idm__seal_header(b, (size_t)size, IDM__BED_MAGIC, versions[k]);
        write_all(path, b, size);
        if (versions[k] < IDM_BED_FORMAT_VERSION) {
            char needle[64];
            snprintf(needle, sizeof needle, "older format (format version %d)", (int)versions[k]);
            expect_refused(path, IDM_ERR_FORMAT, needle);
            expect_refused(path, IDM_ERR_FORMAT, "re-run `impactdem prepare`");
        } else {
            expect_refused(path, IDM_ERR_FORMAT, "format version 3, this program reads 2");
        }
    }
    /* and back at the current version the very same bytes load */
    idm__seal_header(b, (size_t)size, IDM__BED_MAGIC, IDM_BED_FORMAT_VERSION);
    write_all(path, b, size);
    idm_bed back;
    assert_int_equal(idm_bed_load(&back, path), IDM_OK);
    idm_bed_free(&back);
    free(b);
    unlink(good);
    unlink(path);
}

/* An edit through HDF5 (or h5py) that is not resealed is refused by the
 * seal, whatever it changed. */
static void edit_without_reseal_refused(void **st)
{
    (void)st;
    const char *path = tpath("edited.h5");
    save_good(path);
    hid_t f = open_rw(path);
    hid_t a = H5Aopen(f, "width", H5P_DEFAULT);
    double w = 0.045;
    assert_true(a >= 0 && H5Awrite(a, H5T_NATIVE_DOUBLE, &w) >= 0);
    H5Aclose(a);
    H5Fclose(f);
    expect_refused(path, IDM_ERR_FORMAT, "fails its checksum");
    reseal(path); /* the check behind the seal still catches this one */
    expect_refused(path, IDM_ERR_FORMAT, "metadata checksum mismatch");
    unlink(path);
}

static int setup(void **st)
{
    (void)st;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    snprintf(dir, sizeof dir, "/tmp/idm_test_bed_XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **st)
{
    (void)st;
    DIR *d = opendir(dir);
    struct dirent *e;
    while (d && (e = readdir(d))) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        char p[512];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        unlink(p);
    }
    if (d)
        closedir(d);
    rmdir(dir);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(round_trip_bit_for_bit),
        cmocka_unit_test(save_load_save_identical),
        cmocka_unit_test(frictional_bed_round_trips),
        cmocka_unit_test(bed_before_the_friction_rules),
        cmocka_unit_test(bad_friction_refused),
        cmocka_unit_test(empty_bed_round_trips),
        cmocka_unit_test(missing_and_foreign_files_refused),
        cmocka_unit_test(truncated_file_refused),
        cmocka_unit_test(wrong_format_refused),
        cmocka_unit_test(structure_errors_refused),
        cmocka_unit_test(checksum_mismatch_refused),
        cmocka_unit_test(altered_attributes_refused),
        cmocka_unit_test(bad_values_refused),
        cmocka_unit_test(bad_parameters_refused),
        cmocka_unit_test(save_into_missing_folder),
        cmocka_unit_test(save_refuses_invalid_bed),
        cmocka_unit_test(failed_save_keeps_old_file),
        cmocka_unit_test(seal_layout_as_documented),
        cmocka_unit_test(flipped_byte_anywhere_refused),
        cmocka_unit_test(truncated_anywhere_refused),
        cmocka_unit_test(appended_bytes_refused),
        cmocka_unit_test(headerless_files_refused),
        cmocka_unit_test(other_version_header_refused),
        cmocka_unit_test(edit_without_reseal_refused),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
