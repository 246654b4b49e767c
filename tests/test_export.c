/* Exports and pictures: the LAMMPS data file and the VTK file read back to
 * the bed's numbers (LAMMPS's sphere mass from the written density equals
 * the bed's mass), PNGs are real pictures, and failures write nothing. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <cairo.h>
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "impactdem/bed.h"
#include "impactdem/render.h"
#include "impactdem/world.h"

static char dir[64];

static const char *tpath(const char *name)
{
    static char buf[8][128];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

static void make_bed3(idm_bed *b)
{
    assert_int_equal(idm_bed_alloc(b, 3), IDM_OK);
    b->width = 0.01;
    b->box_height = 0.02;
    const double x[3] = {0.002, 0.005, 0.008}, y[3] = {0.0005, 0.0012, 0.00045};
    const double r[3] = {0.5e-3, 0.6e-3, 0.45e-3}, vx[3] = {0.01, -0.02, 0}, vy[3] = {-0.3, 0.125, 1e-5};
    for (int i = 0; i < 3; i++) {
        b->x[i] = x[i];
        b->y[i] = y[i];
        b->r[i] = r[i];
        b->vx[i] = vx[i];
        b->vy[i] = vy[i];
        b->m[i] = idm_params_grain_mass(&b->params, 2 * r[i]); /* slab model: not a sphere's mass */
        b->id[i] = (uint32_t)i;
    }
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    assert_int_equal(fread(s, 1, (size_t)n, f), (size_t)n);
    s[n] = '\0';
    fclose(f);
    return s;
}

static bool exists(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0;
}

static bool temp_files_left(void)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    bool found = false;
    while ((e = readdir(d)))
        if (strstr(e->d_name, ".tmp."))
            found = true;
    closedir(d);
    return found;
}

/* The line after `key` in text, skipping blank lines. */
static char *section(char *text, const char *key)
{
    char *p = strstr(text, key);
    assert_non_null(p);
    p = strchr(p, '\n');
    assert_non_null(p);
    while (*p == '\n')
        p++;
    return p;
}

static void lammps_reads_back(void **st)
{
    (void)st;
    idm_bed b;
    make_bed3(&b);
    const char *path = tpath("bed.data");
    assert_int_equal(idm_bed_export_lammps(&b, path), IDM_OK);
    char *text = slurp(path);
    int atoms = -1, types = -1;
    double xlo, xhi, ylo, yhi, zlo, zhi;
    assert_non_null(strstr(text, " atoms\n"));
    assert_int_equal(sscanf(strstr(text, "\n\n") + 2, "%d atoms\n%d atom types", &atoms, &types), 2);
    assert_int_equal(atoms, 3);
    assert_int_equal(types, 1);
    char *l = strstr(text, "xlo xhi");
    while (l > text && l[-1] != '\n')
        l--;
    assert_int_equal(sscanf(l, "%lf %lf xlo xhi\n%lf %lf ylo yhi\n%lf %lf zlo zhi", &xlo, &xhi, &ylo, &yhi, &zlo, &zhi),
                     6);
    assert_true(xlo == 0 && xhi == b.width);
    assert_true(ylo == 0);
    const double dg = b.params.material.grain_diameter;
    assert_true(zlo == -0.5 * dg && zhi == 0.5 * dg);
    char *p = section(text, "Atoms # sphere");
    for (int i = 0; i < 3; i++) {
        int id, type, used;
        double d, rho, x, y, z;
        assert_int_equal(sscanf(p, "%d %d %lf %lf %lf %lf %lf%n", &id, &type, &d, &rho, &x, &y, &z, &used), 7);
        p = strchr(p + used, '\n') + 1;
        assert_int_equal(id, i + 1);
        assert_int_equal(type, 1);
        assert_true(d == 2 * b.r[i]);
        assert_true(x == b.x[i] && y == b.y[i] && z == 0);
        double lammps_mass = rho * M_PI * d * d * d / 6.0; /* what LAMMPS computes */
        assert_true(fabs(lammps_mass - b.m[i]) <= 1e-12 * b.m[i]);
        assert_true(yhi >= b.y[i] + b.r[i]);
    }
    p = section(text, "Velocities");
    for (int i = 0; i < 3; i++) {
        int id, used;
        double vx, vy, vz, wx, wy, wz;
        assert_int_equal(sscanf(p, "%d %lf %lf %lf %lf %lf %lf%n", &id, &vx, &vy, &vz, &wx, &wy, &wz, &used), 7);
        p = strchr(p + used, '\n') + 1;
        assert_int_equal(id, i + 1);
        assert_true(vx == b.vx[i] && vy == b.vy[i] && vz == 0);
        assert_true(wx == 0 && wy == 0 && wz == 0);
    }
    free(text);
    idm_bed_free(&b);
    unlink(path);
}

/* `count` numbers of the DataArray named `name`. */
static void vtk_array(const char *text, const char *name, int count, double *out)
{
    char key[64];
    snprintf(key, sizeof key, "Name=\"%s\"", name);
    const char *p = strstr(text, key);
    assert_non_null(p);
    p = strchr(p, '>') + 1;
    for (int i = 0; i < count; i++) {
        char *end;
        out[i] = strtod(p, &end);
        assert_true(end != p);
        p = end;
    }
    while (*p == ' ' || *p == '\n')
        p++;
    assert_int_equal(strncmp(p, "</DataArray>", 12), 0); /* exactly `count` values */
}

static void vtk_reads_back(void **st)
{
    (void)st;
    idm_bed b;
    make_bed3(&b);
    const char *path = tpath("bed.vtp");
    assert_int_equal(idm_bed_export_vtk(&b, path), IDM_OK);
    char *text = slurp(path);
    assert_non_null(strstr(text, "<VTKFile type=\"PolyData\""));
    assert_non_null(strstr(text, "NumberOfPoints=\"3\""));
    assert_non_null(strstr(text, "NumberOfVerts=\"3\""));
    double pts[9], rad[3], vel[9], ids[3], speed[3], conn[3], off[3];
    vtk_array(text, "points", 9, pts);
    vtk_array(text, "radius", 3, rad);
    vtk_array(text, "velocity", 9, vel);
    vtk_array(text, "id", 3, ids);
    vtk_array(text, "speed", 3, speed);
    vtk_array(text, "connectivity", 3, conn);
    vtk_array(text, "offsets", 3, off);
    for (int i = 0; i < 3; i++) {
        assert_true(pts[3 * i] == b.x[i] && pts[3 * i + 1] == b.y[i] && pts[3 * i + 2] == 0);
        assert_true(rad[i] == b.r[i]);
        assert_true(vel[3 * i] == b.vx[i] && vel[3 * i + 1] == b.vy[i] && vel[3 * i + 2] == 0);
        assert_true(ids[i] == b.id[i]);
        assert_true(fabs(speed[i] - hypot(b.vx[i], b.vy[i])) <= 1e-15 * (1 + speed[i]));
        assert_true(conn[i] == i && off[i] == i + 1);
    }
    free(text);
    idm_bed_free(&b);
    unlink(path);
}

static void export_failures_write_nothing(void **st)
{
    (void)st;
    idm_bed b;
    make_bed3(&b);
    char path[128];
    snprintf(path, sizeof path, "%s/missing/bed.data", dir);
    assert_int_equal(idm_bed_export_lammps(&b, path), IDM_ERR_IO);
    assert_non_null(strstr(idm_last_error(), path));
    snprintf(path, sizeof path, "%s/missing/bed.vtp", dir);
    assert_int_equal(idm_bed_export_vtk(&b, path), IDM_ERR_IO);
    assert_non_null(strstr(idm_last_error(), path));
    print_message("refused: %s\n", idm_last_error());
    assert_false(temp_files_left());
    idm_bed_free(&b);
}

/* A PNG: signature, IHDR width, size; and, read back, a picture that is
 * neither blank nor full. */
static void check_png(const char *path, int width_px)
{
    char *data = slurp(path);
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    assert_true(sb.st_size > 500);
    assert_memory_equal(data, "\x89PNG\r\n\x1a\n", 8);
    const unsigned char *u = (const unsigned char *)data;
    int w = (u[16] << 24) | (u[17] << 16) | (u[18] << 8) | u[19];
    assert_int_equal(w, width_px);
    free(data);
    cairo_surface_t *s = cairo_image_surface_create_from_png(path);
    assert_int_equal(cairo_surface_status(s), CAIRO_STATUS_SUCCESS);
    int h = cairo_image_surface_get_height(s), stride = cairo_image_surface_get_stride(s);
    const unsigned char *px = cairo_image_surface_get_data(s);
    long colored = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint32_t v;
            memcpy(&v, px + y * stride + 4 * x, 4);
            if ((v & 0xffffff) != 0xffffff)
                colored++;
        }
    double frac = (double)colored / ((double)w * h);
    print_message("%s: %d x %d px, %.1f %% not white\n", path, w, h, 100 * frac);
    assert_true(frac > 0.05 && frac < 0.95);
    cairo_surface_destroy(s);
}

static void render_png(void **st)
{
    (void)st;
    idm_bed b;
    make_bed3(&b);
    const char *path = tpath("bed.png");
    assert_int_equal(idm_render_bed(&b, IDM_COLOR_SPEED, 400, 0, "three grains", path), IDM_OK);
    check_png(path, 400);
    assert_int_equal(idm_render_bed(&b, IDM_COLOR_ID, 300, 0.004, NULL, path), IDM_OK);
    check_png(path, 300);
    assert_int_equal(idm_render_bed(&b, IDM_COLOR_PRESSURE, 256, 0, "pressure \xce\x94", path), IDM_OK);
    check_png(path, 256);

    /* a frame with a projectile and a given pressure */
    const double pressure[3] = {0, 10, 20};
    idm_frame f = {.n = 3, .x = b.x, .y = b.y, .r = b.r, .vx = b.vx, .vy = b.vy, .pressure = pressure,
                   .width = b.width, .view_height = 0.006, .has_projectile = 1, .px = 0.005, .py = 0.004,
                   .pr = 0.0015, .label = "bad utf-8 \xff label"};
    assert_int_equal(idm_render_png(&f, IDM_COLOR_PRESSURE, 500, path), IDM_OK);
    check_png(path, 500);

    /* a world with an active projectile */
    idm_world *w;
    assert_int_equal(idm_bed_to_world(&b, &b.params, &w), IDM_OK);
    idm_world_set_projectile(w, 0.005, 0.003, 0, -1, 0.002, 2520);
    assert_int_equal(idm_render_world(w, IDM_COLOR_PRESSURE, 320, 0, "world", path), IDM_OK);
    check_png(path, 320);
    idm_world_destroy(w);
    unlink(path);

    /* refusals: nothing written */
    assert_int_equal(idm_render_bed(&b, IDM_COLOR_SPEED, 5, 0, NULL, path), IDM_ERR_ARGUMENT);
    assert_false(exists(path));
    f.pressure = NULL;
    assert_int_equal(idm_render_png(&f, IDM_COLOR_PRESSURE, 500, path), IDM_ERR_ARGUMENT);
    assert_false(exists(path));
    char bad[128];
    snprintf(bad, sizeof bad, "%s/missing/bed.png", dir);
    assert_int_equal(idm_render_bed(&b, IDM_COLOR_SPEED, 200, 0, NULL, bad), IDM_ERR_IO);
    assert_non_null(strstr(idm_last_error(), bad));
    assert_false(temp_files_left());
    idm_bed_free(&b);
}

static void color_names(void **st)
{
    (void)st;
    idm_color_mode m;
    assert_true(idm_color_mode_parse("pressure", &m) && m == IDM_COLOR_PRESSURE);
    assert_true(idm_color_mode_parse("id", &m) && m == IDM_COLOR_ID);
    assert_true(idm_color_mode_parse("speed", &m) && m == IDM_COLOR_SPEED);
    assert_false(idm_color_mode_parse("rainbow", &m));
    assert_string_equal(idm_color_mode_name(IDM_COLOR_PRESSURE), "pressure");
}

static int setup(void **st)
{
    (void)st;
    snprintf(dir, sizeof dir, "/tmp/idm_test_export_XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **st)
{
    (void)st;
    DIR *d = opendir(dir);
    struct dirent *e;
    while (d && (e = readdir(d))) {
        char p[512];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        if (e->d_name[0] != '.')
            unlink(p);
    }
    if (d)
        closedir(d);
    rmdir(dir);
    idm_render_release_caches(); /* for LeakSanitizer */
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(lammps_reads_back), cmocka_unit_test(vtk_reads_back),
        cmocka_unit_test(export_failures_write_nothing), cmocka_unit_test(render_png),
        cmocka_unit_test(color_names),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
