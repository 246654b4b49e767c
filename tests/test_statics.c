/* Static equilibrium against Hertz: a grain resting on the floor sinks by
 * xi = (m g / k_wall)^{2/3}; in a vertical column each contact carries the
 * weight of the grains above it, xi = (n m g / k)^{2/3}. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "core/world_internal.h"
#include "impactdem/world.h"

static void grain_on_floor(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = 1;
    idm_world *w;
    assert_int_equal(idm_world_create(&w, &p, 0.01, 0.01, 1), IDM_OK);
    const double r = 0.5e-3;
    idm_world_add_grain(w, 0.005, r, 0, 0, r, 0);
    assert_int_equal(idm_world_advance(w, 20000), IDM_OK);
    idm_world_sync(w);
    const double m = 2520 * M_PI / 6 * 1e-9, g = 9.8;
    const double k_wall = 2.0 / 3.0 * 69e9 * sqrt(2e-3) * sqrt(r / (0.25e-3)); /* R_eff = r for a wall */
    double expect = pow(m * g / k_wall, 2.0 / 3.0);
    double got = r - w->y[0];
    print_message("floor overlap %.6g m, Hertz %.6g m\n", got, expect);
    assert_true(fabs(got / expect - 1.0) < 0.01);
    idm_world_destroy(w);
}

static void column_of_grains(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = 1;
    p.contact.gamma = 0.2; /* faster settling; statics do not depend on gamma */
    const int n = 8;
    const double r = 0.5e-3, m = 2520 * M_PI / 6 * 1e-9, g = 9.8;
    const double k = 2.0 / 3.0 * 69e9 * sqrt(2e-3), k_wall = k * sqrt(2.0);
    idm_world *w;
    assert_int_equal(idm_world_create(&w, &p, 0.01, 0.02, n), IDM_OK);
    for (int i = 0; i < n; i++)
        idm_world_add_grain(w, 0.005, r + 2 * r * i, 0, 0, r, (uint32_t)i);
    assert_int_equal(idm_world_advance(w, 100000), IDM_OK);
    idm_world_sync(w);
    double y[8];
    for (int i = 0; i < n; i++)
        y[w->id[i]] = w->y[i];
    double floor_expect = pow(n * m * g / k_wall, 2.0 / 3.0);
    assert_true(fabs((r - y[0]) / floor_expect - 1.0) < 0.01);
    for (int i = 0; i + 1 < n; i++) {
        double above = n - 1 - i; /* grains resting on contact i, i+1 */
        double expect = pow(above * m * g / k, 2.0 / 3.0);
        double got = 2 * r - (y[i + 1] - y[i]);
        assert_true(fabs(got / expect - 1.0) < 0.01);
    }
    idm_world_destroy(w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(grain_on_floor),
        cmocka_unit_test(column_of_grains),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
