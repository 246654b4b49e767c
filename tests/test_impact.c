/* Impact runs on a small bed: realised v_i, the maximum finder, resume ==
 * uninterrupted (bitwise), the guards, and the summary's keys. */
#include <cJSON.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "impactdem/impact.h"
#include "impactdem/prepare.h"
#include "core/world_internal.h" /* the test corrupts the state */
#include "impactdem/version.h"

static idm_bed bed;
static idm_params params;
static char root[256];

static int setup(void **state)
{
    (void)state;
    idm_params_default(&params);
    params.integration.threads = 1;
    params.bed.seed = 11;
    snprintf(root, sizeof root, "/tmp/idm_test_impact_%d", (int)getpid());
    char cmd[300];
    snprintf(cmd, sizeof cmd, "mkdir -p %s", root);
    if (system(cmd) != 0)
        return -1;
    if (idm_bed_prepare(&params, 0.04, 700, &bed, NULL, NULL) != IDM_OK)
        return -1;
    params.impact.diameter = 6e-3;
    params.impact.density_ratio = 1.0;
    params.impact.impact_speed = 0.5;
    params.impact.max_time = 0.02;
    params.impact.stop_hold = 0.005;
    params.impact.checkpoint_minutes = 0;
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    idm_bed_free(&bed);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", root);
    if (getenv("IDM_KEEP_TEST_FILES")) return 0;
    return system(cmd) == 0 ? 0 : -1;
}

static char *read_file(const char *path, long *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    *size = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)*size + 1);
    if (fread(buf, 1, (size_t)*size, f) != (size_t)*size) {
        free(buf);
        buf = NULL;
    }
    if (buf)
        buf[*size] = '\0';
    fclose(f);
    return buf;
}

static void maximum_of_synthetic_series(void **state)
{
    (void)state;
    /* z = 3 - (t - 2)^2 sampled every 0.1: the maximum 3 at t = 2, then a rise-free tail */
    double t[50], z[50];
    for (int i = 0; i < 50; i++) {
        t[i] = 0.1 * i;
        z[i] = 3.0 - (t[i] - 2.0) * (t[i] - 2.0);
    }
    double delta, ts;
    int k = idm_series_maximum(t, z, 50, &delta, &ts);
    assert_int_equal(k, 20);
    assert_float_equal(delta, 3.0, 1e-12);
    assert_float_equal(ts, 2.0, 1e-12);
}

static void first_stop_of_synthetic_series(void **state)
{
    (void)state;
    /* v = 1 - t every 0.3 from t = 0, z = t - t^2/2: v falls to 0 between the
     * rows at 0.9 and 1.2, at t = 1 exactly by linear interpolation in v
     * (v is linear); z there interpolated between z(0.9) = 0.495 and z(1.2) = 0.48 */
    double t[10], z[10], v[10];
    for (int i = 0; i < 10; i++) {
        t[i] = 0.3 * i;
        v[i] = 1.0 - t[i];
        z[i] = t[i] - 0.5 * t[i] * t[i];
    }
    double ts, zs;
    assert_int_equal(idm_series_first_stop(t, z, v, 10, &ts, &zs), 4);
    assert_float_equal(ts, 1.0, 1e-12);
    assert_float_equal(zs, 0.495 + (1.0 / 3.0) * (0.48 - 0.495), 1e-12);
    /* never stopping: NaN */
    for (int i = 0; i < 10; i++)
        v[i] = 1.0;
    assert_int_equal(idm_series_first_stop(t, z, v, 10, &ts, &zs), -1);
    assert_true(isnan(ts) && isnan(zs));
}

static void realised_speed_and_summary(void **state)
{
    (void)state;
    char dir[300];
    snprintf(dir, sizeof dir, "%s/plain", root);
    idm_impact_options o = {.out_dir = dir, .bed_path = "test-bed", .quiet = true};
    idm_impact_result r;
    assert_int_equal(idm_impact_run(&params, &bed, &o, &r), IDM_OK);
    /* gravity over the gap is accounted for: v at first contact = v_i (to one step of g dt and the contact onset) */
    assert_true(fabs(r.v_i - 0.5) < 1e-3 * 0.5);
    assert_true(r.delta > 0 && r.t_s > 0 && r.rows > 10);
    char path[400];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    long size;
    char *text = read_file(path, &size);
    assert_non_null(text);
    cJSON *j = cJSON_Parse(text);
    assert_non_null(j);
    const char *keys[] = {"delta", "t_s", "v_i", "h", "H", "rise", "d", "rho_ratio", "bed", "parameters", "steps",
                          "t_first_stop", "z_first_stop", "z_contact",
                          "wall_seconds", "ns_per_particle_step", "mass_model", "projectile_mass", "stop_reason"};
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
        if (!cJSON_GetObjectItemCaseSensitive(j, keys[k]))
            fail_msg("summary.json lacks '%s'", keys[k]);
    }
    assert_float_equal(cJSON_GetObjectItem(j, "h")->valuedouble, r.v_i * r.v_i / (2 * 9.8), 1e-12);
    assert_string_equal(cJSON_GetObjectItem(j, "mass_model")->valuestring, "slab");
    cJSON_Delete(j);
    free(text);
}

static void resume_equals_uninterrupted_with(const idm_params *params_in, const char *tag)
{
    const idm_params base = *params_in;
    char a[300], b[300];
    snprintf(a, sizeof a, "%s/straight%s", root, tag);
    snprintf(b, sizeof b, "%s/killed%s", root, tag);
    idm_impact_options o = {.out_dir = a, .quiet = true};
    idm_impact_result ra, rb;
    assert_int_equal(idm_impact_run(&base, &bed, &o, &ra), IDM_OK);
    idm_impact_options k = {.out_dir = b, .quiet = true, .stop_at_step = 40000};
    assert_int_equal(idm_impact_run(&base, &bed, &k, &rb), IDM_ERR_INTERRUPTED);
    k.stop_at_step = 90001; /* a second kill, not on a row boundary */
    k.resume = true;
    idm_params two = base; /* resumed on 2 threads: the thread count changes no bit */
    two.integration.threads = 2;
    assert_int_equal(idm_impact_run(&two, &bed, &k, &rb), IDM_ERR_INTERRUPTED);
    k.stop_at_step = 0;
    assert_int_equal(idm_impact_run(&two, &bed, &k, &rb), IDM_OK);
    char one[80]; /* one binary made both: the resumed run lists it once, from step 0 */
    snprintf(one, sizeof one, "%s@0", idm_source_commit);
    assert_string_equal(ra.program_commits, one);
    assert_string_equal(rb.program_commits, one);
    assert_int_equal(ra.threads, 1);
    assert_int_equal(rb.threads, 2); /* the resume's own count, not the checkpoint's */
    char pa[400], pb[400];
    snprintf(pa, sizeof pa, "%s/series.csv", a);
    snprintf(pb, sizeof pb, "%s/series.csv", b);
    long sa, sb;
    char *ta = read_file(pa, &sa), *tb = read_file(pb, &sb);
    assert_non_null(ta);
    assert_non_null(tb);
    assert_int_equal(sa, sb);
    assert_memory_equal(ta, tb, (size_t)sa);
    assert_memory_equal(&ra.delta, &rb.delta, sizeof ra.delta);
    assert_memory_equal(&ra.t_s, &rb.t_s, sizeof ra.t_s);
    assert_int_equal(ra.rebuilds, rb.rebuilds);
    assert_int_equal(ra.rebuilds_in_place, rb.rebuilds_in_place); /* counted through both checkpoints */
    assert_true(ra.rebuilds_in_place >= 0 && ra.rebuilds_in_place <= (int64_t)ra.rebuilds);
    free(ta);
    free(tb);
}

static void resume_equals_uninterrupted(void **state)
{
    (void)state;
    resume_equals_uninterrupted_with(&params, "");
}

/* With friction the checkpoint carries the spins and the contacts' history:
 * the frictionless bed impacted with friction switched on */
static void resume_with_friction_equals_uninterrupted(void **state)
{
    (void)state;
    idm_params p = params;
    p.friction.mu = 0.4;
    p.friction.mu_roll = 0.05;
    resume_equals_uninterrupted_with(&p, "_friction");
}

/* A stop before the first contact (a signal in the free fall, which the
 * loop once skipped) checkpoints and stops, and the resumed run is the
 * straight one, byte for byte. */
static void stop_in_the_free_fall(void **state)
{
    (void)state;
    char a[300], b[300];
    snprintf(a, sizeof a, "%s/straight2", root);
    snprintf(b, sizeof b, "%s/fall", root);
    idm_impact_options o = {.out_dir = a, .quiet = true};
    idm_impact_result ra, rb;
    assert_int_equal(idm_impact_run(&params, &bed, &o, &ra), IDM_OK);
    idm_impact_options k = {.out_dir = b, .quiet = true, .stop_at_step = 7};
    assert_int_equal(idm_impact_run(&params, &bed, &k, &rb), IDM_ERR_INTERRUPTED);
    assert_int_equal(rb.rows, 0); /* before the first contact: no row yet */
    k.stop_at_step = 0;
    k.resume = true;
    assert_int_equal(idm_impact_run(&params, &bed, &k, &rb), IDM_OK);
    char pa[400], pb[400];
    snprintf(pa, sizeof pa, "%s/series.csv", a);
    snprintf(pb, sizeof pb, "%s/series.csv", b);
    long sa, sb;
    char *ta = read_file(pa, &sa), *tb = read_file(pb, &sb);
    assert_non_null(ta);
    assert_non_null(tb);
    assert_int_equal(sa, sb);
    assert_memory_equal(ta, tb, (size_t)sa);
    assert_memory_equal(&ra.delta, &rb.delta, sizeof ra.delta);
    free(ta);
    free(tb);
}

/* A checkpoint is a whole world: resuming it for a run given another bed
 * (a plan whose bed rules changed) must be refused, not reported as run on
 * the new bed. */
static void resume_on_another_bed_is_refused(void **state)
{
    (void)state;
    char dir[300];
    snprintf(dir, sizeof dir, "%s/other_bed", root);
    idm_impact_options o = {.out_dir = dir, .quiet = true, .stop_at_step = 20000};
    idm_impact_result r;
    assert_int_equal(idm_impact_run(&params, &bed, &o, &r), IDM_ERR_INTERRUPTED);
    idm_bed smaller;
    assert_int_equal(idm_bed_alloc(&smaller, bed.n - 1), IDM_OK);
    smaller.width = bed.width;
    smaller.box_height = bed.box_height;
    smaller.params = bed.params;
    for (int i = 0; i < bed.n - 1; i++) {
        smaller.x[i] = bed.x[i];
        smaller.y[i] = bed.y[i];
        smaller.r[i] = bed.r[i];
        smaller.m[i] = bed.m[i];
        smaller.id[i] = (uint32_t)i;
    }
    o.stop_at_step = 0;
    o.resume = true;
    assert_int_equal(idm_impact_run(&params, &smaller, &o, &r), IDM_ERR_CONFIG);
    if (!strstr(idm_last_error(), "belongs to another bed"))
        fail_msg("message: %s", idm_last_error());
    /* the checkpoint is still there for the right bed */
    assert_int_equal(idm_impact_run(&params, &bed, &o, &r), IDM_OK);
    idm_bed_free(&smaller);
}

static void guard_time_step_too_large(void **state)
{
    (void)state;
    idm_params p = params;
    p.integration.dt = 2e-6; /* ten times the contact time resolution: overlaps run away */
    p.impact.impact_speed = 5.0;
    char dir[300];
    snprintf(dir, sizeof dir, "%s/unstable", root);
    idm_impact_options o = {.out_dir = dir, .quiet = true};
    idm_impact_result r;
    idm_status st = idm_impact_run(&p, &bed, &o, &r);
    assert_int_equal(st, IDM_ERR_UNSTABLE);
    assert_non_null(strstr(idm_last_error(), "integration.dt"));
    char path[400];
    snprintf(path, sizeof path, "%s/failed.json", dir);
    assert_int_equal(access(path, F_OK), 0);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    assert_int_not_equal(access(path, F_OK), 0);
    snprintf(path, sizeof path, "%s/series.csv", dir);
    assert_int_equal(access(path, F_OK), 0); /* what was written so far is kept */
}

static void guard_grain_outside_box(void **state)
{
    (void)state;
    idm_world *w;
    assert_int_equal(idm_world_create(&w, &params, 0.01, 0.01, 2), IDM_OK);
    idm_world_add_grain(w, 0.005, 0.0005, 0, 0, 0.0005, 0);
    idm_world_add_grain(w, 0.0125, 0.002, 0, 0, 0.0005, 1); /* right of the wall at x = 0.01 */
    assert_int_equal(idm_world_advance(w, 10), IDM_ERR_ESCAPED);
    assert_non_null(strstr(idm_last_error(), "grain 1 left the box"));
    idm_world_destroy(w);
}

static void guard_non_finite(void **state)
{
    (void)state;
    idm_world *w;
    assert_int_equal(idm_world_create(&w, &params, 0.01, 0.01, 2), IDM_OK);
    idm_world_add_grain(w, 0.005, 0.002, 0, 0, 0.0005, 0);
    idm_world_add_grain(w, 0.002, 0.002, 0, 0, 0.0005, 7);
    assert_int_equal(idm_world_advance(w, 5), IDM_OK);
    w->vx[w->id[0] == 7 ? 0 : 1] = NAN; /* a corrupted state, as a bad kernel would leave it */
    assert_int_equal(idm_world_advance(w, 5), IDM_ERR_UNSTABLE);
    assert_non_null(strstr(idm_last_error(), "grain 7"));
    idm_world_destroy(w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(maximum_of_synthetic_series), cmocka_unit_test(first_stop_of_synthetic_series),
        cmocka_unit_test(realised_speed_and_summary),
        cmocka_unit_test(resume_equals_uninterrupted),   cmocka_unit_test(stop_in_the_free_fall),
        cmocka_unit_test(resume_with_friction_equals_uninterrupted),
        cmocka_unit_test(resume_on_another_bed_is_refused), cmocka_unit_test(guard_time_step_too_large),
        cmocka_unit_test(guard_grain_outside_box),     cmocka_unit_test(guard_non_finite),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
