/* Bed preparation: a 2000-grain bed comes out with the paper's packing
 * (phi ~ 0.83: asserted in 0.80-0.86), a flat free surface (frictionless
 * grains have no angle of repose: roughness under one d_g) and at rest by
 * the documented criterion; the same seed gives the same bed bit for bit. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "impactdem/prepare.h"

static void two_thousand_grains(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.bed.seed = 5;
    idm_bed bed;
    assert_int_equal(idm_bed_prepare(&p, 0.06, 2000, &bed, NULL, NULL), IDM_OK);
    const idm_bed_properties *b = &bed.props;
    print_message("phi %.4f, surface %.5g m, roughness %.3g m, KE/grain %.3g J, vmax %.3g m/s, coordination %.3f\n",
                  b->packing_fraction, b->surface_y, b->surface_roughness, b->kinetic_energy / bed.n, b->max_speed,
                  b->coordination);
    assert_true(b->packing_fraction > 0.80 && b->packing_fraction < 0.86);
    assert_true(b->surface_roughness < p.material.grain_diameter);
    assert_true(b->kinetic_energy / bed.n < p.bed.rest_kinetic);
    assert_true(b->max_speed < p.bed.rest_speed);
    /* the surface height agrees with the grain count: phi W h ~ N <area> within the measured phi */
    double area = 0;
    for (int i = 0; i < bed.n; i++)
        area += M_PI * bed.r[i] * bed.r[i];
    double h_expected = area / (b->packing_fraction * bed.width);
    assert_true(fabs(b->surface_y - h_expected) < 2e-3);
    for (int i = 0; i < bed.n; i++) {
        assert_true(bed.x[i] - bed.r[i] > -1e-6 && bed.x[i] + bed.r[i] < bed.width + 1e-6 && bed.y[i] > 0);
        assert_true(bed.r[i] >= 0.4e-3 && bed.r[i] <= 0.6e-3);
    }
    idm_bed_free(&bed);
}

static void same_seed_same_bed(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.bed.seed = 9;
    idm_bed a, b;
    assert_int_equal(idm_bed_prepare(&p, 0.02, 250, &a, NULL, NULL), IDM_OK);
    assert_int_equal(idm_bed_prepare(&p, 0.02, 250, &b, NULL, NULL), IDM_OK);
    assert_int_equal(a.n, b.n);
    assert_memory_equal(a.x, b.x, (size_t)a.n * sizeof *a.x);
    assert_memory_equal(a.y, b.y, (size_t)a.n * sizeof *a.y);
    assert_memory_equal(a.vx, b.vx, (size_t)a.n * sizeof *a.vx);
    assert_memory_equal(a.r, b.r, (size_t)a.n * sizeof *a.r);
    idm_bed_free(&b);
    p.bed.seed = 10;
    assert_int_equal(idm_bed_prepare(&p, 0.02, 250, &b, NULL, NULL), IDM_OK);
    assert_true(memcmp(a.x, b.x, (size_t)a.n * sizeof *a.x) != 0);
    idm_bed_free(&a);
    idm_bed_free(&b);
}

/* A callback that returns false stops the preparation: IDM_ERR_INTERRUPTED,
 * no bed, and the stage and steps in the message. */
static bool stop_at_third_report(void *user, const idm_prepare_progress *pr)
{
    int *calls = user;
    assert_true(pr->steps > 0);
    return ++*calls < 3;
}

static void callback_stops_the_preparation(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    idm_bed bed;
    int calls = 0;
    assert_int_equal(idm_bed_prepare(&p, 0.02, 250, &bed, stop_at_third_report, &calls), IDM_ERR_INTERRUPTED);
    assert_int_equal(calls, 3);
    assert_int_equal(bed.n, 0);
    assert_null(bed.x);
    assert_non_null(strstr(idm_last_error(), "sediment stage"));
    idm_bed_free(&bed);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(two_thousand_grains),
        cmocka_unit_test(same_seed_same_bed),
        cmocka_unit_test(callback_stops_the_preparation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
