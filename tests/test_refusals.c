/* Refusals: every bad input the library reads is refused with the right
 * status and a message naming what is wrong and where (file, line, key,
 * dataset), and changes nothing: parameters untouched, no bed or world
 * handed back, no output file written or damaged. A full disk (a file-size
 * limit) while saving a bed or a checkpoint fails cleanly, keeps the file
 * it was to replace, leaves no temporary file, and the process still exits
 * normally (HDF5 1.10 crashed at exit after a failed flush).
 *
 * Each bad input is one check; the suite prints "N passed, M failed". */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <dirent.h>
#include <hdf5.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cJSON.h>
#include <sys/sysmacros.h>

#include "impactdem/bed.h"
#include "impactdem/params.h"
#include "impactdem/sweep.h"
#include "run/run_folder.h"
#include "io/checkpoint.h"
#include "file_edits.h"
#include "io/io_internal.h"

static char dir[64];
static int n_pass, n_fail;

static const char *tpath(const char *name)
{
    static char buf[8][160];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

/* One bad input: `got` must be `want` and the message must contain every
 * non-NULL needle. Counted; a failure is printed and fails the test at its end. */
static void check(const char *what, idm_status got, idm_status want, const char *n1, const char *n2)
{
    const char *msg = idm_last_error();
    bool ok = got == want && (!n1 || strstr(msg, n1)) && (!n2 || strstr(msg, n2));
    if (ok) {
        n_pass++;
    } else {
        n_fail++;
        print_error("FAIL %s: status %d (want %d), message '%s' (want '%s'%s%s)\n", what, (int)got, (int)want, msg,
                    n1 ? n1 : "", n2 ? "' and '" : "", n2 ? n2 : "");
    }
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

static long file_size(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 ? (long)sb.st_size : -1;
}

static void copy_prefix(const char *from, const char *to, long bytes)
{
    long size;
    unsigned char *b = read_all(from, &size);
    write_all(to, b, bytes < size ? bytes : size);
    free(b);
}

static bool temp_files_left(void)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    bool found = false;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strstr(e->d_name, ".tmp."))
            found = true;
    closedir(d);
    return found;
}

/* ---------------------------------------------------------------- parameters */

static void ini_refused(const char *text, const char *line, const char *needle)
{
    idm_params p, before;
    memset(&p, 0, sizeof p);
    idm_params_default(&p);
    p.contact.gamma = 0.123; /* a refused file must not touch it */
    before = p;
    const char *path = tpath("bad.ini");
    write_text(path, text);
    char where[200];
    snprintf(where, sizeof where, "%s:%s", path, line);
    idm_status st = idm_params_load_ini(&p, path);
    check(text, st, IDM_ERR_CONFIG, line ? where : path, needle);
    if (memcmp(&p, &before, sizeof p) != 0) {
        n_fail++;
        print_error("FAIL %s: a refused file changed the parameters\n", text);
    }
    unlink(path);
}

static void ini_files_refused(void **st)
{
    (void)st;
    int before = n_fail;
    ini_refused("[nosuch]\na = 1\n", "2", "unknown section [nosuch]");
    ini_refused("[contact]\ngama = 1\n", "2", "unknown key 'gama'");
    ini_refused("gamma = 1\n", "1", "unknown section []");
    ini_refused("[contact]\ngamma = fast\n", "2", "contact.gamma = 'fast' is not a number");
    ini_refused("[contact]\ngamma = 0.1 kg/s\n", "2", "is not a number");
    ini_refused("[contact]\ngamma =\n", "2", "is not a number");
    ini_refused("[contact]\nclamp_attraction = maybe\n", "2", "is not a boolean");
    ini_refused("[mass]\nmodel = cube\n", "2", "must be slab or sphere");
    ini_refused("[contact]\nstiffness = linear\n", "2", "must be hertz or constant");
    ini_refused("[contact]\ngamma = nan\n", "2", "contact.gamma = 'nan' is not finite");
    ini_refused("[contact]\nk = inf\n", "2", "contact.k = 'inf' is not finite");
    ini_refused("[integration]\ngravity = -inf\n", "2", "not finite");
    ini_refused("[integration]\ndt = 1e999\n", "2", "is not a number");
    ini_refused("[contact]\ngamma = -1\n", "2", "contact.gamma = -1 is out of range");
    ini_refused("[integration]\ndt = 0\n", "2", "integration.dt = 0 is out of range: must be > 0");
    ini_refused("[material]\ngrain_diameter = 0\n", "2", "material.grain_diameter = 0 is out of range");
    ini_refused("[material]\ngrain_density = -2520\n", "2", "out of range");
    ini_refused("[impact]\nx0 = 1.5\n", "2", "impact.x0 = 1.5 is out of range");
    ini_refused("[integration]\nthreads = 5000\n", "2", "integration.threads = 5000 is out of range");
    ini_refused("[bed]\ngrains = 2.5\n", "2", "bed.grains = '2.5' must be an integer");
    ini_refused("[bed]\nseed = -1\n", "2", "bed.seed = -1 is out of range");
    ini_refused("[bed]\nfill_fraction = 0.01\n", "2", "bed.fill_fraction = 0.01 is out of range");
    ini_refused("[contact]\ngamma 0.1\n", "2", "malformed line");
    ini_refused("[contact\ngamma = 0.1\n", "1", "malformed line");
    ini_refused("; fine\n[contact]\ngamma = 0.05\n\n[impact]\ndiameter = -3\n", "6", "impact.diameter = -3");
    /* a line longer than libinih's buffer: its tail would be read as a
     * continuation line that silently replaces the value (0.05 -> 0.07) */
    char long_line[400];
    snprintf(long_line, sizeof long_line, "[contact]\ngamma = 0.05%*s0.07\n", 250, "");
    ini_refused(long_line, "2", "line longer than");
    snprintf(long_line, sizeof long_line, "; %0300d\n[contact]\ngamma = 0.05\n", 0);
    ini_refused(long_line, "1", "line longer than");

    /* what libinih would give a meaning silently (src/core/ini_file.c) */
    ini_refused("[contact]\ngamma = 0.05\n  0.07\n", "3", "indented line after 'gamma' (line 2)");
    ini_refused("[contact]\ngamma = 0.05\n\n; a note\n\t0.07\n", "5", "it would be read as a new value of 'gamma'");
    ini_refused("[contact]\ngamma = 0.05\n  [impact]\n", "3", "indented line after 'gamma'");
    ini_refused("[contact]\ngamma = 0.05\ngamma = 0.07\n", "3", "'gamma' is given twice in [contact] (first at line 2)");
    ini_refused("[contact]\ngamma = 0.05\n[impact]\nx0 = 0.5\n[contact]\nk = 0\n", "5",
                "section [contact] is given twice (first at line 1)");
    ini_refused("[bed]\nseed = 18446744073709551616\n", "2", "bed.seed = 18446744073709551616 is out of range");
    ini_refused("[bed]\nseed = 1e3\n", "2", "bed.seed = '1e3' must be an integer");
    ini_refused("[bed]\ngrains = 0x10\n", "2", "bed.grains = '0x10' must be an integer");
    ini_refused("[integration]\nthreads = 99999999999999999999\n", "2", "out of range");
    {
        static const char nul[] = "[contact]\ngamma = 0.05\0 0.07\n";
        idm_params q, q0;
        memset(&q, 0, sizeof q);
        idm_params_default(&q);
        q0 = q;
        write_all(tpath("nul.ini"), nul, (long)sizeof nul - 1);
        check("a NUL byte", idm_params_load_ini(&q, tpath("nul.ini")), IDM_ERR_CONFIG, "nul.ini:2: a NUL byte at column 13",
              NULL);
        if (memcmp(&q, &q0, sizeof q) != 0) {
            n_fail++;
            print_error("FAIL a NUL byte: the parameters changed\n");
        }
    }
    /* accepted, and exactly: an integer beyond 2^53, the largest seed, an indented first key */
    idm_params p;
    idm_params_default(&p);
    write_text(tpath("ok.ini"), "[bed]\nseed = 9007199254740993\n[contact]\n  gamma = 0.05\n");
    assert_int_equal(idm_params_load_ini(&p, tpath("ok.ini")), IDM_OK);
    assert_true(p.bed.seed == 9007199254740993ULL);
    assert_true(p.contact.gamma == 0.05);
    assert_int_equal(idm_params_set(&p, "bed.seed=18446744073709551615"), IDM_OK);
    assert_true(p.bed.seed == UINT64_MAX);
    unlink(tpath("ok.ini"));
    unlink(tpath("nul.ini"));
    idm_params_default(&p);
    check("missing INI file", idm_params_load_ini(&p, tpath("missing.ini")), IDM_ERR_CONFIG,
          "cannot open configuration file", "missing.ini");
    /* cross-checks: accepted one by one, refused together */
    idm_params_default(&p);
    p.bed.diameter_min = 1.5;
    check("diameter_min > diameter_max", idm_params_validate(&p), IDM_ERR_CONFIG, "bed.diameter_min = 1.5",
          "bed.diameter_max");
    idm_params_default(&p);
    p.integration.dt = 1e-5;
    check("dt too large for the contacts", idm_params_validate(&p), IDM_ERR_CONFIG, "integration.dt = 1e-05", NULL);
    assert_int_equal(n_fail, before);
}

static void set_refused(const char *assignment, const char *needle)
{
    idm_params p, before;
    memset(&p, 0, sizeof p);
    idm_params_default(&p);
    before = p;
    check(assignment, idm_params_set(&p, assignment), IDM_ERR_CONFIG, "--set", needle);
    if (memcmp(&p, &before, sizeof p) != 0) {
        n_fail++;
        print_error("FAIL --set %s: a refused assignment changed the parameters\n", assignment);
    }
}

static void set_strings_refused(void **st)
{
    (void)st;
    int before = n_fail;
    set_refused("gamma", "expected section.key=value");
    set_refused("contact.gamma", "expected section.key=value");
    set_refused("contact.gamma=", "expected section.key=value");
    set_refused(".gamma=1", "expected section.key=value");
    set_refused("contact.=1", "expected section.key=value");
    set_refused("=1", "expected section.key=value");
    set_refused("gamma=0.1.2", "expected section.key=value");
    set_refused("", "expected section.key=value");
    set_refused("nope.x=1", "unknown section [nope]");
    set_refused("contact.nope=1", "unknown key 'nope'");
    set_refused("contact.gamma=abc", "is not a number");
    set_refused("contact.gamma=1=2", "is not a number");
    set_refused("contact.gamma=inf", "not finite");
    set_refused("contact.gamma=nan", "not finite");
    set_refused("contact.gamma=-0.5", "out of range");
    set_refused("integration.dt=0", "out of range");
    set_refused("impact.diameter=-0.004", "out of range");
    set_refused("integration.threads=1.5", "must be an integer");
    char long_set[700];
    memset(long_set, 'a', sizeof long_set - 1);
    long_set[sizeof long_set - 1] = '\0';
    memcpy(long_set, "contact.gamma=", 14);
    set_refused(long_set, "too long");
    assert_int_equal(n_fail, before);
}

/* ------------------------------------------ the file rules (io/file_rules.h) */

static void make_bed(idm_bed *b, int n);

static void files_not_regular_refused(void **st)
{
    (void)st;
    int before = n_fail;
    char fifo[200], folder[200], symlink_path[200], dev[200], in[200]; /* tpath's buffers rotate */
    snprintf(fifo, sizeof fifo, "%s", tpath("fifo"));
    snprintf(folder, sizeof folder, "%s", tpath("folder"));
    snprintf(symlink_path, sizeof symlink_path, "%s", tpath("link"));
    snprintf(dev, sizeof dev, "%s", tpath("dev"));
    snprintf(in, sizeof in, "%s", tpath("input.h5"));
    assert_int_equal(mkfifo(fifo, 0600), 0);
    assert_int_equal(mkdir(folder, 0700), 0);
    write_text(tpath("target.txt"), "a file\n");
    assert_int_equal(symlink("target.txt", symlink_path), 0);
    /* a character device of this test's own, with /dev/null's numbers: harmless if written */
    const bool have_dev = mknod(dev, S_IFCHR | 0600, makedev(1, 3)) == 0;
    if (!have_dev)
        print_message("note: mknod refused (not root?): the device cases are left out\n");
    /* inputs: refused before a byte is read (a FIFO would block the open) */
    idm_params p;
    idm_params_default(&p);
    check("a FIFO as configuration", idm_params_load_ini(&p, fifo), IDM_ERR_CONFIG, "configuration file", "is a FIFO");
    check("a folder as configuration", idm_params_load_ini(&p, folder), IDM_ERR_CONFIG, "is a folder", NULL);
    idm_bed bed;
    check("a FIFO as bed", idm_bed_load(&bed, fifo), IDM_ERR_IO, "is a FIFO, not a regular file", NULL);
    idm_world *w = NULL;
    idm__run_state rs;
    check("a FIFO as checkpoint", idm__checkpoint_load(fifo, &p, &w, &rs), IDM_ERR_IO, "a FIFO", NULL);
    idm_sweep_plan plan;
    check("a FIFO as plan", idm_sweep_plan_load(fifo, &plan), IDM_ERR_CONFIG, "plan", "is a FIFO");
    check("a folder as plan", idm_sweep_plan_load(folder, &plan), IDM_ERR_CONFIG, "plan", "is a folder");
    check("a FIFO as summary", idm__summary_verify(fifo), IDM_ERR_FORMAT, "is a FIFO", NULL);
    if (have_dev)
        check("a device as configuration", idm_params_load_ini(&p, dev), IDM_ERR_CONFIG, "is a character device", NULL);
    /* outputs: never over anything but a regular file */
    check("output over a FIFO", idm__output_check(fifo, "--out", NULL), IDM_ERR_ARGUMENT, "exists and is a FIFO", NULL);
    check("output over a folder", idm__output_check(folder, "--out", NULL), IDM_ERR_ARGUMENT, "is a folder", NULL);
    check("output over a symbolic link", idm__output_check(symlink_path, "--out", NULL), IDM_ERR_ARGUMENT,
          "is a symbolic link", NULL);
    if (have_dev)
        check("output over a device", idm__output_check(dev, "--out", NULL), IDM_ERR_ARGUMENT, "is a character device",
              NULL);
    /* and at the rename too, whoever calls it: the FIFO is still a FIFO, no temporary file is left */
    check("bytes written over a FIFO", idm__temp_write_bytes(fifo, "test file", "x", 1), IDM_ERR_IO, "is a FIFO", NULL);
    make_bed(&bed, 20);
    check("a bed saved over a FIFO", idm_bed_save(&bed, fifo), IDM_ERR_IO, "is a FIFO", NULL);
    if (have_dev)
        check("a bed saved over a device", idm_bed_save(&bed, dev), IDM_ERR_IO, "is a character device", NULL);
    idm_bed_free(&bed);
    struct stat sb;
    assert_int_equal(lstat(fifo, &sb), 0);
    assert_true(S_ISFIFO(sb.st_mode));
    assert_int_equal(lstat(symlink_path, &sb), 0);
    assert_true(S_ISLNK(sb.st_mode));
    if (have_dev) {
        assert_int_equal(lstat(dev, &sb), 0);
        assert_true(S_ISCHR(sb.st_mode));
    }
    assert_false(temp_files_left());
    /* an output that is an input, by identity and not by spelling */
    write_text(in, "the input\n");
    char other[200], missing_a[200], missing_b[200];
    snprintf(other, sizeof other, "%s/./input.h5", dir);
    const idm__input_ref inputs[] = {{"the bed file", in}, {NULL, NULL}};
    check("output = input", idm__output_check(in, "--lammps", inputs), IDM_ERR_ARGUMENT, "is the same file as the bed file",
          NULL);
    check("output = input, spelt otherwise", idm__output_check(other, "--lammps", inputs), IDM_ERR_ARGUMENT,
          "is the same file as", NULL);
    assert_int_equal(link(in, tpath("hard.h5")), 0);
    check("output = input by a hard link", idm__output_check(tpath("hard.h5"), "--lammps", inputs), IDM_ERR_ARGUMENT,
          "is the same file as", NULL);
    snprintf(missing_a, sizeof missing_a, "%s/new.h5", dir);
    snprintf(missing_b, sizeof missing_b, "%s/folder/../new.h5", dir);
    const idm__input_ref ckpt[] = {{"--checkpoint", missing_b}, {NULL, NULL}};
    check("two outputs, one file not there yet", idm__output_check(missing_a, "--out", ckpt), IDM_ERR_ARGUMENT,
          "is the same file as --checkpoint", NULL);
    const idm__input_ref elsewhere[] = {{"--checkpoint", tpath("other.h5")}, {NULL, NULL}};
    assert_int_equal(idm__output_check(missing_a, "--out", elsewhere), IDM_OK); /* and two files are two */
    assert_int_equal(idm__output_check(in, "--out", NULL), IDM_OK);
    unlink(fifo);
    unlink(symlink_path);
    unlink(dev);
    unlink(in);
    unlink(tpath("hard.h5"));
    unlink(tpath("target.txt"));
    rmdir(folder);
    assert_int_equal(n_fail, before);
}

/* -------------------------------------- summaries and run folders (run/run_folder.h) */

static const char LEGACY[] = "{\"delta\": 0.01, \"t_s\": 0.05, \"v_i\": 0.5, \"h\": 0.0127, \"H\": 0.0227, "
                             "\"rise\": 0, \"d\": 0.01, \"rho_ratio\": 1, \"grain_density\": 2520, "
                             "\"grain_diameter\": 0.001, \"gravity\": 9.8, \"projectile_mass\": 0.001, "
                             "\"steps\": 1000, \"stop_reason\": \"rest\", \"program_version\": \"0.1.0\", "
                             "\"parameters\": {}}";

/* A copy of `text` with the first `from` replaced by `to`. */
static void write_replaced(const char *path, const char *text, const char *from, const char *to)
{
    const char *at = strstr(text, from);
    assert_non_null(at);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "%.*s%s%s", (int)(at - text), text, to, at + strlen(from));
    assert_int_equal(fclose(f), 0);
}

static void state_is(const char *what, const char *folder, idm__folder_state want)
{
    char why[1200];
    const idm__folder_state got = idm__run_folder_state(folder, why, sizeof why);
    if (got == want) {
        n_pass++;
    } else {
        n_fail++;
        print_error("FAIL %s: state %s (want %s): %s\n", what, idm__run_state_name(got), idm__run_state_name(want), why);
    }
}

static void summaries_and_folders(void **st)
{
    (void)st;
    int before = n_fail;
    /* a sealed summary, as a run writes it */
    const char *sealed = tpath("sealed.json");
    cJSON *o = cJSON_Parse(LEGACY);
    assert_non_null(o);
    assert_int_equal(idm__write_json_sealed(sealed, o, "run summary"), IDM_OK);
    cJSON_Delete(o);
    assert_int_equal(idm__summary_verify(sealed), IDM_OK);
    long size;
    char *text = (char *)read_all(sealed, &size);
    text = realloc(text, (size_t)size + 1);
    text[size] = '\0';
    const char *bad = tpath("bad.json");
    write_replaced(bad, text, "0.01", "0.02");
    check("a sealed summary with a value changed", idm__summary_verify(bad), IDM_ERR_FORMAT, "fails its checksum", NULL);
    write_replaced(bad, text, "\"delta\"", "\"Delta\"");
    check("a sealed summary with a key changed", idm__summary_verify(bad), IDM_ERR_FORMAT, "fails its checksum", NULL);
    write_all(bad, text, size / 2);
    check("a truncated summary", idm__summary_verify(bad), IDM_ERR_FORMAT, "is not a JSON object", NULL);
    write_replaced(bad, text, "\n}", "\n} trailing");
    check("a summary with junk after it", idm__summary_verify(bad), IDM_ERR_FORMAT, "is not a JSON object", NULL);
    write_replaced(bad, text, "\"fnv1a64:", "\"fnv1a64:0");
    check("a summary with its checksum altered", idm__summary_verify(bad), IDM_ERR_FORMAT, "fails its checksum", NULL);
    write_text(bad, "{\"checksum\": \"fnv1a64:0000000000000000\", \"delta\": 1}");
    check("a checksum that is not the last member", idm__summary_verify(bad), IDM_ERR_FORMAT, "fails its checksum", NULL);
    write_text(bad, "[1, 2]");
    check("a summary that is an array", idm__summary_verify(bad), IDM_ERR_FORMAT, "is not a JSON object", NULL);
    /* unsealed (written before summaries were sealed): complete, or refused */
    write_text(bad, LEGACY);
    assert_int_equal(idm__summary_verify(bad), IDM_OK);
    write_replaced(bad, LEGACY, "\"steps\": 1000, ", "");
    check("an unsealed summary without steps", idm__summary_verify(bad), IDM_ERR_FORMAT, "no finite number 'steps'", NULL);
    write_replaced(bad, LEGACY, "\"delta\": 0.01", "\"delta\": null");
    check("an unsealed summary with delta null", idm__summary_verify(bad), IDM_ERR_FORMAT, "'delta'", NULL);
    write_replaced(bad, LEGACY, ", \"parameters\": {}", "");
    check("an unsealed summary without parameters", idm__summary_verify(bad), IDM_ERR_FORMAT, "'parameters'", NULL);
    write_replaced(bad, LEGACY, "\"stop_reason\": \"rest\", ", "");
    check("an unsealed summary without stop_reason", idm__summary_verify(bad), IDM_ERR_FORMAT, "'stop_reason'", NULL);
    /* the states of a run folder */
    char run[200], p2[300];
    snprintf(run, sizeof run, "%s/run", dir);
    state_is("no folder", run, IDM__RUN_NONE);
    assert_int_equal(mkdir(run, 0700), 0);
    state_is("an empty folder", run, IDM__RUN_NONE);
    snprintf(p2, sizeof p2, "%s/series.csv", run);
    write_text(p2, "t,z\n");
    state_is("series.csv alone", run, IDM__RUN_STARTED);
    snprintf(p2, sizeof p2, "%s/checkpoint.h5", run);
    write_text(p2, "x");
    state_is("a checkpoint", run, IDM__RUN_INTERRUPTED);
    snprintf(p2, sizeof p2, "%s/failed.json", run);
    write_text(p2, "{}");
    state_is("a failure record", run, IDM__RUN_FAILED);
    snprintf(p2, sizeof p2, "%s/summary.json", run);
    write_all(p2, text, size);
    state_is("a sealed summary", run, IDM__RUN_FINISHED);
    write_all(p2, text, size - 10);
    state_is("a truncated summary", run, IDM__RUN_DAMAGED);
    unlink(p2);
    assert_int_equal(mkdir(p2, 0700), 0);
    state_is("summary.json a folder", run, IDM__RUN_BLOCKED);
    rmdir(p2);
    free(text);
    const char *names[] = {"series.csv", "checkpoint.h5", "failed.json"};
    for (int k = 0; k < 3; k++) {
        snprintf(p2, sizeof p2, "%s/%s", run, names[k]);
        unlink(p2);
    }
    rmdir(run);
    unlink(sealed);
    unlink(bad);
    assert_int_equal(n_fail, before);
}

/* ---------------------------------------------------------------- bed files */

static void make_bed(idm_bed *b, int n)
{
    assert_int_equal(idm_bed_alloc(b, n), IDM_OK);
    idm_params_default(&b->params);
    b->width = 0.02;
    b->box_height = 0.04;
    for (int i = 0; i < n; i++) {
        b->id[i] = (uint32_t)i;
        b->r[i] = 0.5e-3;
        b->x[i] = 0.5e-3 + 1e-3 * (i % 20);
        b->y[i] = 0.5e-3 + 1e-3 * (i / 20);
        b->m[i] = idm_params_grain_mass(&b->params, 1e-3);
    }
    b->props.surface_y = 1e-3 * (n / 20 + 1);
    snprintf(b->prov.program_version, sizeof b->prov.program_version, "test");
    snprintf(b->prov.created, sizeof b->prov.created, "2024-01-01T00:00:00Z");
    snprintf(b->prov.protocol, sizeof b->prov.protocol, "lattice");
}

/* Open PATH read-write, skipping an HDF5 error print. */
static hid_t h5_open_rw(const char *path)
{
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0);
    return f;
}

static void h5_set_attr(const char *path, const char *obj, const char *name, hid_t mtype, const void *v)
{
    hid_t f = h5_open_rw(path);
    hid_t o = H5Oopen(f, obj, H5P_DEFAULT);
    assert_true(o >= 0);
    hid_t a = H5Aopen(o, name, H5P_DEFAULT);
    assert_true(a >= 0);
    assert_true(H5Awrite(a, mtype, v) >= 0);
    H5Aclose(a);
    H5Oclose(o);
    H5Fclose(f);
}

/* The file offset of dataset `name`'s contiguous data. */
static long h5_data_offset(const char *path, const char *name)
{
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    assert_true(d >= 0);
    haddr_t off = H5Dget_offset(d);
    H5Dclose(d);
    H5Fclose(f);
    assert_true(off != HADDR_UNDEF);
    return (long)off;
}

/* Replace dataset `name` by one of `n` doubles that stores nothing (a
 * small file declaring a big array). */
static void h5_hollow_dataset(const char *path, const char *name, hsize_t n)
{
    hid_t f = h5_open_rw(path);
    assert_true(H5Ldelete(f, name, H5P_DEFAULT) >= 0);
    hid_t sp = H5Screate_simple(1, &n, NULL);
    hid_t d = H5Dcreate2(f, name, H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(d >= 0);
    H5Dclose(d);
    H5Sclose(sp);
    H5Fclose(f);
}

static void flip_byte(const char *path, long offset)
{
    long size;
    unsigned char *b = read_all(path, &size);
    assert_true(offset < size);
    b[offset] ^= 0x5a;
    write_all(path, b, size);
    free(b);
}

static void bed_refused(const char *what, const char *path, idm_status want, const char *needle)
{
    idm_bed b;
    memset(&b, 0x7f, sizeof b);
    idm_status st = idm_bed_load(&b, path);
    check(what, st, want, path, needle);
    if (st != IDM_OK && (b.n != 0 || b.x || b.id)) {
        n_fail++;
        print_error("FAIL %s: a refused bed file left a half-loaded bed\n", what);
    }
    if (st == IDM_OK)
        idm_bed_free(&b);
}

static void bed_files_refused(void **st)
{
    (void)st;
    int before = n_fail;
    idm_bed good;
    make_bed(&good, 60);
    const char *gp = tpath("good.h5"), *p = tpath("bad.h5");
    assert_int_equal(idm_bed_save(&good, gp), IDM_OK);
    long size = file_size(gp);

    bed_refused("missing bed file", tpath("missing.h5"), IDM_ERR_IO, "No such file");
    bed_refused("a folder as bed file", dir, IDM_ERR_IO, "it is a folder");
    write_text(p, "");
    bed_refused("empty bed file", p, IDM_ERR_FORMAT, "the file is empty");
    write_text(p, "grain,x,y\n1,0.1,0.2\n");
    bed_refused("CSV as bed file", p, IDM_ERR_FORMAT, "not an HDF5 file");
    long cuts[] = {7, 100, 2000, size / 2, size - 1};
    for (int k = 0; k < 5; k++) {
        copy_prefix(gp, p, cuts[k]);
        char what[64];
        snprintf(what, sizeof what, "bed file cut at %ld of %ld bytes", cuts[k], size);
        bed_refused(what, p, IDM_ERR_FORMAT, NULL);
    }
    /* the seal */
    copy_prefix(gp, p, size);
    flip_byte(p, size / 2);
    bed_refused("bed file with one byte changed", p, IDM_ERR_FORMAT, "fails its checksum");
    copy_prefix(gp, p, size);
    FILE *f = fopen(p, "ab");
    fputs("tail", f);
    fclose(f);
    bed_refused("bed file with bytes appended", p, IDM_ERR_FORMAT, "longer than written");
    {
        long sz;
        unsigned char *b = read_all(gp, &sz);
        write_all(p, b + 512, sz - 512); /* the HDF5 part alone: a format-1 (unsealed) bed */
        free(b);
    }
    bed_refused("bed file without its header (format 1)", p, IDM_ERR_FORMAT, "re-run `impactdem prepare`");
    /* behind a valid seal (each edit resealed): what the seal cannot catch */
    copy_prefix(gp, p, size);
    int32_t version = 3;
    h5_set_attr(p, "/", "format_version", H5T_NATIVE_INT32, &version);
    reseal(p);
    bed_refused("bed format_version 3", p, IDM_ERR_FORMAT, "format_version 3 is not supported");
    copy_prefix(gp, p, size);
    version = 0;
    h5_set_attr(p, "/", "format_version", H5T_NATIVE_INT32, &version);
    reseal(p);
    bed_refused("bed format_version 0", p, IDM_ERR_FORMAT, "format_version 0 is not supported");
    copy_prefix(gp, p, size);
    flip_byte(p, h5_data_offset(p, "/grains/x") + 13);
    reseal(p);
    bed_refused("flipped byte in /grains/x", p, IDM_ERR_FORMAT, "checksum mismatch in dataset /grains/x");
    copy_prefix(gp, p, size);
    flip_byte(p, h5_data_offset(p, "/grains/id") + 4);
    reseal(p);
    bed_refused("flipped byte in /grains/id", p, IDM_ERR_FORMAT, "checksum mismatch in dataset /grains/id");
    copy_prefix(gp, p, size);
    int64_t n = 61;
    h5_set_attr(p, "/", "n", H5T_NATIVE_INT64, &n);
    reseal(p);
    bed_refused("bed n = 61 for 60 grains", p, IDM_ERR_FORMAT, "has 60 values but the file declares n = 61");
    copy_prefix(gp, p, size);
    n = -1;
    h5_set_attr(p, "/", "n", H5T_NATIVE_INT64, &n);
    reseal(p);
    bed_refused("bed n = -1", p, IDM_ERR_FORMAT, "grain count n = -1 is out of range");
    copy_prefix(gp, p, size);
    h5_hollow_dataset(p, "/grains/vx", 60);
    reseal(p);
    bed_refused("bed /grains/vx declared but not stored", p, IDM_ERR_FORMAT, "declares 60 values but does not store");
    copy_prefix(gp, p, size);
    double w = 0.03;
    h5_set_attr(p, "/", "width", H5T_NATIVE_DOUBLE, &w);
    reseal(p);
    bed_refused("bed width altered", p, IDM_ERR_FORMAT, "metadata checksum mismatch");
    copy_prefix(gp, p, size);
    w = -0.02;
    h5_set_attr(p, "/", "width", H5T_NATIVE_DOUBLE, &w);
    reseal(p);
    bed_refused("bed width negative", p, IDM_ERR_FORMAT, "box width -0.02");
    copy_prefix(gp, p, size);
    uint64_t sum = 12345;
    h5_set_attr(p, "/", "metadata_fnv1a64", H5T_NATIVE_UINT64, &sum);
    reseal(p);
    bed_refused("bed metadata checksum altered", p, IDM_ERR_FORMAT, "metadata checksum mismatch");
    unlink(p);

    /* nothing written over a good file by a bad save, nor in a missing folder */
    good.r[3] = -1;
    check("save a bed with a negative radius", idm_bed_save(&good, p), IDM_ERR_ARGUMENT, "radius", NULL);
    good.r[3] = 0.5e-3;
    assert_int_equal(file_size(p), -1);
    check("save a bed into /proc/forbidden", idm_bed_save(&good, "/proc/forbidden/bed.h5"), IDM_ERR_IO,
          "/proc/forbidden/bed.h5", NULL);
    char under_file[200];
    snprintf(under_file, sizeof under_file, "%s/bed.h5", gp); /* a file where a folder should be */
    check("save a bed under a file", idm_bed_save(&good, under_file), IDM_ERR_IO, under_file, "Not a directory");
    check("save a bed over a folder", idm_bed_save(&good, dir), IDM_ERR_IO, dir, NULL);
    assert_false(temp_files_left());
    assert_int_equal(file_size(gp), size);
    idm_bed_free(&good);
    unlink(gp);
    assert_int_equal(n_fail, before);
}

/* ---------------------------------------------------------------- checkpoints */

static idm_params ckpt_params(void)
{
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = 1;
    return p;
}

/* A world of nx * ny grains on a square lattice and a projectile above,
 * a few steps into its run (so that the neighbour references exist). */
static idm_world *make_world(int nx, int ny)
{
    idm_params p = ckpt_params();
    idm_world *w;
    assert_int_equal(idm_world_create(&w, &p, nx * 1e-3, 0.05, nx * ny), IDM_OK);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++)
            assert_int_equal(idm_world_add_grain(w, 0.5e-3 + 1e-3 * i, 0.5e-3 + 1e-3 * j, 0, 0, 0.5e-3,
                                                 (uint32_t)(j * nx + i)),
                             IDM_OK);
    idm_world_set_projectile(w, 0.5 * nx * 1e-3, ny * 1e-3 + 3e-3, 0, -0.3, 3e-3, p.material.grain_density);
    assert_int_equal(idm_world_advance(w, 20), IDM_OK);
    return w;
}

static idm__run_state run_state(void)
{
    idm__run_state s;
    memset(&s, 0, sizeof s);
    s.z_max = -INFINITY;
    s.surface_y = 3e-3;
    s.x0 = 5e-3;
    s.series_bytes = 60;
    s.rows = 1;
    return s;
}

/* Write `v` at `index` of dataset `name`, optionally fixing its checksum. */
static void ckpt_set_value(const char *path, const char *name, int index, double v, bool fix_checksum)
{
    hid_t f = h5_open_rw(path);
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    assert_true(d >= 0);
    hid_t sp = H5Dget_space(d);
    hsize_t n;
    H5Sget_simple_extent_dims(sp, &n, NULL);
    H5Sclose(sp);
    bool is_id = strcmp(name, "id") == 0 || strcmp(name, "lone_leads") == 0;
    void *data = malloc((size_t)n * 8);
    assert_true(H5Dread(d, is_id ? H5T_NATIVE_UINT32 : H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0);
    if (is_id)
        ((uint32_t *)data)[index] = (uint32_t)v;
    else
        ((double *)data)[index] = v;
    assert_true(H5Dwrite(d, is_id ? H5T_NATIVE_UINT32 : H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0);
    if (fix_checksum) {
        uint64_t sum = is_id ? idm__fnv1a64_u32(data, (size_t)n) : idm__fnv1a64_f64(data, (size_t)n);
        hid_t a = H5Aopen(d, "checksum", H5P_DEFAULT);
        assert_true(a >= 0);
        assert_true(H5Awrite(a, H5T_NATIVE_UINT64, &sum) >= 0);
        H5Aclose(a);
    }
    free(data);
    H5Dclose(d);
    H5Fclose(f);
}

static void ckpt_refused(const char *what, const char *path, const idm_params *p, idm_status want, const char *needle)
{
    idm_world *w = (idm_world *)&w;
    idm__run_state s = run_state(), before = s;
    idm_status st = idm__checkpoint_load(path, p, &w, &s);
    check(what, st, want, path, needle);
    if (st != IDM_OK && (w != NULL || memcmp(&s, &before, sizeof s) != 0)) {
        n_fail++;
        print_error("FAIL %s: a refused checkpoint left a world or changed the run state\n", what);
    }
    if (st == IDM_OK)
        idm_world_destroy(w);
}

/* A copy of the good checkpoint with one header attribute rewritten, resealed. */
static void ckpt_with_attr(const char *good, const char *path, const char *name, hid_t mtype, const void *v)
{
    long size;
    unsigned char *b = read_all(good, &size);
    write_all(path, b, size);
    free(b);
    h5_set_attr(path, "/", name, mtype, v);
    reseal(path);
}

static void checkpoint_files_refused(void **st)
{
    (void)st;
    int before = n_fail;
    idm_params p = ckpt_params();
    idm_world *w = make_world(10, 3);
    idm__run_state rs = run_state();
    const char *gp = tpath("good_ckpt.h5"), *bp = tpath("bad_ckpt.h5");
    assert_int_equal(idm__checkpoint_save(gp, w, &rs), IDM_OK);
    long size = file_size(gp);
    {
        idm_world *back;
        idm__run_state s2;
        assert_int_equal(idm__checkpoint_load(gp, &p, &back, &s2), IDM_OK);
        assert_int_equal(back->n, w->n);
        assert_memory_equal(back->x, w->x, (size_t)w->n * sizeof *w->x);
        idm_world_destroy(back);
    }

    ckpt_refused("missing checkpoint", tpath("missing_ckpt.h5"), &p, IDM_ERR_IO, "No such file");
    write_text(bp, "");
    ckpt_refused("empty checkpoint", bp, &p, IDM_ERR_FORMAT, "not an impactdem checkpoint");
    write_text(bp, "t,z,v\n0,0,1\n");
    ckpt_refused("CSV as checkpoint", bp, &p, IDM_ERR_FORMAT, "not an impactdem checkpoint");
    idm_bed bed;
    make_bed(&bed, 20);
    assert_int_equal(idm_bed_save(&bed, bp), IDM_OK);
    idm_bed_free(&bed);
    ckpt_refused("bed file as checkpoint", bp, &p, IDM_ERR_FORMAT, "not an impactdem checkpoint");
    long cuts[] = {100, 511, 600, size / 2, size - 1};
    for (int k = 0; k < 5; k++) {
        copy_prefix(gp, bp, cuts[k]);
        char what[64];
        snprintf(what, sizeof what, "checkpoint cut at %ld of %ld bytes", cuts[k], size);
        ckpt_refused(what, bp, &p, IDM_ERR_FORMAT, "truncated");
    }
    copy_prefix(gp, bp, size);
    FILE *f = fopen(bp, "ab");
    fputs("tail", f);
    fclose(f);
    ckpt_refused("checkpoint with bytes appended", bp, &p, IDM_ERR_FORMAT, "longer than written");
    /* header fields */
    long sz;
    unsigned char *b = read_all(gp, &sz);
    b[24] = 1; /* format version 1 */
    write_all(bp, b, sz);
    reseal(bp);
    ckpt_refused("checkpoint format version 1", bp, &p, IDM_ERR_FORMAT, "format version 1, this program reads 2");
    b[24] = 2;
    b[40] ^= 1; /* the checksum itself */
    write_all(bp, b, sz);
    ckpt_refused("checkpoint checksum field altered", bp, &p, IDM_ERR_FORMAT, "fails its checksum");
    b[40] ^= 1;
    b[sz / 2] ^= 0x10; /* one bit inside the HDF5 part */
    write_all(bp, b, sz);
    ckpt_refused("checkpoint with one bit flipped", bp, &p, IDM_ERR_FORMAT, "fails its checksum");
    b[sz / 2] ^= 0x10;
    write_all(bp, b + 512, sz - 512); /* the HDF5 part alone: a version-1-style file */
    ckpt_refused("checkpoint without its header", bp, &p, IDM_ERR_FORMAT, "not an impactdem checkpoint");
    free(b);

    /* values, behind a valid seal: what the seal cannot catch */
    idm_params other = p;
    other.integration.dt = 5e-8;
    ckpt_refused("checkpoint of another dt", gp, &other, IDM_ERR_FORMAT, "integration.dt = 1e-07 s");
    uint64_t u = 31;
    ckpt_with_attr(gp, bp, "n", H5T_NATIVE_UINT64, &u);
    ckpt_refused("checkpoint n = 31 for 30 grains", bp, &p, IDM_ERR_FORMAT, "dataset 'x' is missing or does not have n = 31");
    u = 1000000000000ULL;
    ckpt_with_attr(gp, bp, "n", H5T_NATIVE_UINT64, &u);
    ckpt_refused("checkpoint n = 1e12", bp, &p, IDM_ERR_FORMAT, "grain count n = 1000000000000 is out of range");
    u = 0;
    ckpt_with_attr(gp, bp, "n", H5T_NATIVE_UINT64, &u);
    ckpt_refused("checkpoint n = 0", bp, &p, IDM_ERR_FORMAT, "grain count n = 0");
    u = 2;
    ckpt_with_attr(gp, bp, "format_version", H5T_NATIVE_UINT64, &u);
    u = 7;
    h5_set_attr(bp, "/", "format_version", H5T_NATIVE_UINT64, &u);
    reseal(bp);
    ckpt_refused("checkpoint attribute format_version 7", bp, &p, IDM_ERR_FORMAT, "format version 7");
    u = 5000;
    ckpt_with_attr(gp, bp, "threads", H5T_NATIVE_UINT64, &u);
    ckpt_refused("checkpoint threads = 5000", bp, &p, IDM_ERR_FORMAT, "threads 5000");
    u = 7;
    ckpt_with_attr(gp, bp, "kick_pending", H5T_NATIVE_UINT64, &u);
    ckpt_refused("checkpoint kick_pending = 7", bp, &p, IDM_ERR_FORMAT, "kick_pending 7");
    double d = -0.01;
    ckpt_with_attr(gp, bp, "width", H5T_NATIVE_DOUBLE, &d);
    ckpt_refused("checkpoint width < 0", bp, &p, IDM_ERR_FORMAT, "width -0.01");
    d = NAN;
    ckpt_with_attr(gp, bp, "time", H5T_NATIVE_DOUBLE, &d);
    ckpt_refused("checkpoint time NaN", bp, &p, IDM_ERR_FORMAT, "time nan");
    struct { const char *name; int index; double v; bool fix; const char *needle; } edits[] = {
        {"x", 4, 0.0011, false, "dataset 'x' fails its checksum"},
        {"x", 4, NAN, true, "x[4] = nan is not finite"},
        {"vy", 2, INFINITY, true, "vy[2] = inf is not finite"},
        {"x", 4, -1.0, true, "grain 4 at (-1, "},
        {"y", 7, 1e300, true, "is outside the box"},
        {"x_ref", 1, 1e300, true, "reference"},
        {"r", 3, 0.0, true, "grain 3 has radius 0 m"},
        {"r", 3, -5e-4, true, "grain 3 has radius -0.0005 m"},
        {"r", 3, 1.0, true, "grain 3 has radius 1 m"},
        {"id", 5, 4, true, "has id 4: ids must be 0..29, each once"},
        {"id", 5, 30, true, "has id 30"},
        {"projectile", 0, 0.5, true, "the projectile (active 0.5"},
        {"projectile", 6, 0.0, true, "mass 0 kg"},
        {"projectile", 5, -1.0, true, "radius -1 m"},
        {"projectile", 2, NAN, true, "projectile[2] = nan"},
        {"run_state", 8, -1.0, true, "run_state[8] = -1: rows must be a row count"},
        {"run_state", 7, 0.5, true, "series_bytes must be a byte count"},
        {"run_state", 15, 1e12, true, "the projectile's contacts"},
        {"run_state", 0, 2.0, true, "contact_started must be 0 or 1"},
        {"run_state", 12, NAN, true, "run_state[12] = nan is not finite"},
        {"lone_leads", 0, 5, true, "dataset 'lone_leads' does not hold its count"},
        {"lone_leads", 0, 5, false, "dataset 'lone_leads' fails its checksum"},
    };
    for (size_t k = 0; k < sizeof edits / sizeof edits[0]; k++) {
        copy_prefix(gp, bp, size);
        ckpt_set_value(bp, edits[k].name, edits[k].index, edits[k].v, edits[k].fix);
        reseal(bp);
        char what[96];
        snprintf(what, sizeof what, "checkpoint %s[%d] = %g%s", edits[k].name, edits[k].index, edits[k].v,
                 edits[k].fix ? "" : " (stale checksum)");
        ckpt_refused(what, bp, &p, IDM_ERR_FORMAT, edits[k].needle);
    }
    /* a dataset missing altogether */
    copy_prefix(gp, bp, size);
    {
        hid_t h = h5_open_rw(bp);
        assert_true(H5Ldelete(h, "fy", H5P_DEFAULT) >= 0);
        H5Fclose(h);
    }
    reseal(bp);
    ckpt_refused("checkpoint without dataset fy", bp, &p, IDM_ERR_FORMAT, "dataset 'fy' is missing");
    copy_prefix(gp, bp, size);
    h5_hollow_dataset(bp, "vx", 30);
    reseal(bp);
    ckpt_refused("checkpoint vx declared but not stored", bp, &p, IDM_ERR_FORMAT, "dataset 'vx' is missing or does not");
    unlink(bp);

    /* unwritable places: refused, the good checkpoint untouched */
    check("checkpoint into /proc/forbidden", idm__checkpoint_save("/proc/forbidden/checkpoint.h5", w, &rs), IDM_ERR_IO,
          "/proc/forbidden/checkpoint.h5", NULL);
    char under_file[200];
    snprintf(under_file, sizeof under_file, "%s/checkpoint.h5", gp);
    check("checkpoint under a file", idm__checkpoint_save(under_file, w, &rs), IDM_ERR_IO, under_file,
          "Not a directory");
    check("checkpoint over a folder", idm__checkpoint_save(dir, w, &rs), IDM_ERR_IO, dir, NULL);
    assert_false(temp_files_left());
    assert_int_equal(file_size(gp), size);
    idm_world_destroy(w);
    unlink(gp);
    assert_int_equal(n_fail, before);
}

/* The binaries that made a run: the list grows by one entry for each new
 * commit, not for the same one going on, and goes through a checkpoint; a
 * checkpoint without it (written before it was kept) gives "unknown@0". */
static void run_commits_through_checkpoints(void **st)
{
    (void)st;
    char c[40] = "";
    assert_true(idm__run_commits_add(c, sizeof c, "aaa", 0));
    assert_string_equal(c, "aaa@0");
    assert_true(idm__run_commits_add(c, sizeof c, "aaa", 50));
    assert_string_equal(c, "aaa@0");
    assert_true(idm__run_commits_add(c, sizeof c, "bbb", 100));
    assert_true(idm__run_commits_add(c, sizeof c, "bb", 150)); /* a prefix of the last is another commit */
    assert_string_equal(c, "aaa@0,bbb@100,bb@150");
    assert_false(idm__run_commits_add(c, sizeof c, "cccccccccccccccccccc", 200)); /* would not fit */
    assert_string_equal(c, "aaa@0,bbb@100,bb@150");

    idm_params p = ckpt_params();
    idm_world *w = make_world(10, 3);
    idm__run_state rs = run_state();
    const char *cp = tpath("commits_ckpt.h5");
    snprintf(rs.commits, sizeof rs.commits, "%s", c);
    assert_int_equal(idm__checkpoint_save(cp, w, &rs), IDM_OK);
    idm_world *back_w;
    idm__run_state back;
    assert_int_equal(idm__checkpoint_load(cp, &p, &back_w, &back), IDM_OK);
    assert_string_equal(back.commits, "aaa@0,bbb@100,bb@150");
    idm_world_destroy(back_w);
    rs.commits[0] = '\0'; /* as a checkpoint from before the list was kept */
    assert_int_equal(idm__checkpoint_save(cp, w, &rs), IDM_OK);
    assert_int_equal(idm__checkpoint_load(cp, &p, &back_w, &back), IDM_OK);
    assert_string_equal(back.commits, "unknown@0");
    idm_world_destroy(back_w);
    idm_world_destroy(w);
    unlink(cp);
}

/* ---------------------------------------------------------------- full disk */

/* In a child process (so that a crash at exit is seen): with the file size
 * limited to `limit` bytes, `save` must fail with IDM_ERR_IO naming `path`;
 * the child exits 0 if so, 3 if not. */
static int full_disk_child(int (*save)(const char *path), const char *path, rlim_t limit)
{
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit lim;
        getrlimit(RLIMIT_FSIZE, &lim);
        lim.rlim_cur = limit;
        if (setrlimit(RLIMIT_FSIZE, &lim) != 0)
            _exit(4);
        int rc = save(path);
        fprintf(stderr, "  full disk: %s\n", idm_last_error());
        exit(rc); /* exit(), not _exit(): HDF5's atexit handlers run */
    }
    int status;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    if (WIFSIGNALED(status))
        return 128 + WTERMSIG(status);
    return WEXITSTATUS(status);
}

static int save_big_bed(const char *path)
{
    idm_bed big;
    make_bed(&big, 6000); /* ~500 kB */
    big.box_height = 0.4;
    idm_status st = idm_bed_save(&big, path);
    idm_bed_free(&big);
    return st == IDM_ERR_IO && strstr(idm_last_error(), path) ? 0 : 3;
}

static int save_big_checkpoint(const char *path)
{
    idm_world *w = make_world(100, 40); /* ~350 kB */
    idm__run_state s = run_state();
    idm_status st = idm__checkpoint_save(path, w, &s);
    idm_world_destroy(w);
    return st == IDM_ERR_IO && strstr(idm_last_error(), path) && strstr(idm_last_error(), "previous checkpoint is kept")
               ? 0
               : 3;
}

static void full_disk_keeps_old_files(void **st)
{
    (void)st;
    int before = n_fail;
    /* bed */
    idm_bed good;
    make_bed(&good, 60);
    const char *bp = tpath("keep.h5");
    assert_int_equal(idm_bed_save(&good, bp), IDM_OK);
    long size;
    unsigned char *orig = read_all(bp, &size);
    int rc = full_disk_child(save_big_bed, bp, 65536);
    check(rc == 0 ? "bed save on a full disk" : "bed save on a full disk (child failed or crashed)",
          rc == 0 ? IDM_ERR_IO : IDM_OK, IDM_ERR_IO, NULL, NULL);
    long size2;
    unsigned char *now = read_all(bp, &size2);
    assert_int_equal(size2, size);
    assert_memory_equal(now, orig, (size_t)size);
    free(now);
    free(orig);
    idm_bed back;
    assert_int_equal(idm_bed_load(&back, bp), IDM_OK);
    assert_int_equal(back.n, 60);
    idm_bed_free(&back);
    idm_bed_free(&good);
    assert_false(temp_files_left());
    unlink(bp);

    /* checkpoint */
    idm_params p = ckpt_params();
    idm_world *w = make_world(10, 3);
    idm__run_state rs = run_state();
    const char *cp = tpath("keep_ckpt.h5");
    assert_int_equal(idm__checkpoint_save(cp, w, &rs), IDM_OK);
    orig = read_all(cp, &size);
    rc = full_disk_child(save_big_checkpoint, cp, 65536);
    if (rc != 0)
        print_error("checkpoint save on a full disk: child exited %d (>128: killed by signal %d)\n", rc, rc - 128);
    check(rc == 0 ? "checkpoint save on a full disk" : "checkpoint save on a full disk (child failed or crashed)",
          rc == 0 ? IDM_ERR_IO : IDM_OK, IDM_ERR_IO, NULL, NULL);
    now = read_all(cp, &size2);
    assert_int_equal(size2, size);
    assert_memory_equal(now, orig, (size_t)size);
    free(now);
    free(orig);
    idm_world *back_w;
    idm__run_state back_s;
    assert_int_equal(idm__checkpoint_load(cp, &p, &back_w, &back_s), IDM_OK);
    idm_world_destroy(back_w);
    idm_world_destroy(w);
    assert_false(temp_files_left());
    unlink(cp);
    assert_int_equal(n_fail, before);
}

static int setup(void **st)
{
    (void)st;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    snprintf(dir, sizeof dir, "/tmp/idm_test_refusals_%d", (int)getpid());
    return mkdir(dir, 0755);
}

static int teardown(void **st)
{
    (void)st;
    return rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(ini_files_refused),
        cmocka_unit_test(files_not_regular_refused),
        cmocka_unit_test(summaries_and_folders),
        cmocka_unit_test(set_strings_refused),
        cmocka_unit_test(bed_files_refused),
        cmocka_unit_test(checkpoint_files_refused),
        cmocka_unit_test(run_commits_through_checkpoints),
        cmocka_unit_test(full_disk_keeps_old_files),
    };
    int failed = cmocka_run_group_tests(tests, setup, teardown);
    printf("test_refusals: %d distinct bad inputs: %d passed, %d failed\n", n_pass + n_fail, n_pass, n_fail);
    return failed || n_fail ? 1 : 0;
}
