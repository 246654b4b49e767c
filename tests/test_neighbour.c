/* The Verlet list finds exactly the contacts a brute-force O(N^2) scan
 * finds: on random polydisperse configurations (overlaps allowed), with a
 * body 100 times larger than a grain, and after many steps of motion with
 * rebuilds. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "impactdem/world.h"
#include "util/rng.h"

static int cmp_pair(const void *a, const void *b)
{
    const uint32_t *p = a, *q = b;
    if (p[0] != q[0]) return p[0] < q[0] ? -1 : 1;
    if (p[1] != q[1]) return p[1] < q[1] ? -1 : 1;
    return 0;
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t p = *(const uint32_t *)a, q = *(const uint32_t *)b;
    return p < q ? -1 : (p > q);
}

/* brute force over every pair, by id */
static long brute_contacts(const idm_world *w, uint32_t *pairs, long cap)
{
    long count = 0;
    for (int i = 0; i < w->n; i++)
        for (int j = i + 1; j < w->n; j++) {
            double dx = w->x[i] - w->x[j], dy = w->y[i] - w->y[j], rs = w->r[i] + w->r[j];
            if (dx * dx + dy * dy < rs * rs) {
                assert_true(count < cap);
                uint32_t a = w->id[i], b = w->id[j];
                pairs[2 * count] = a < b ? a : b;
                pairs[2 * count + 1] = a < b ? b : a;
                count++;
            }
        }
    return count;
}

static void compare_with_brute_force(idm_world *w, bool projectile_must_touch)
{
    long cap = 8L * w->n + 64;
    uint32_t *a = malloc((size_t)cap * 2 * sizeof *a), *b = malloc((size_t)cap * 2 * sizeof *b);
    long na = idm_world_list_contacts(w, a, cap);
    long nb = brute_contacts(w, b, cap);
    assert_int_equal(na, nb);
    qsort(a, (size_t)na, 2 * sizeof *a, cmp_pair);
    qsort(b, (size_t)nb, 2 * sizeof *b, cmp_pair);
    assert_memory_equal(a, b, (size_t)na * 2 * sizeof *a);
    if (w->proj.active) {
        uint32_t *pa = malloc((size_t)w->n * sizeof *pa), *pb = malloc((size_t)w->n * sizeof *pb);
        int npa = idm_world_list_projectile_contacts(w, pa, w->n), npb = 0;
        for (int i = 0; i < w->n; i++) {
            double dx = w->proj.x - w->x[i], dy = w->proj.y - w->y[i], rs = w->proj.r + w->r[i];
            if (dx * dx + dy * dy < rs * rs)
                pb[npb++] = w->id[i];
        }
        assert_int_equal(npa, npb);
        if (projectile_must_touch)
            assert_true(npa > 0);
        qsort(pa, (size_t)npa, sizeof *pa, cmp_u32);
        qsort(pb, (size_t)npb, sizeof *pb, cmp_u32);
        assert_memory_equal(pa, pb, (size_t)npa * sizeof *pa);
        free(pa);
        free(pb);
    }
    print_message("%ld contacts agree (%zu listed pairs)\n", na, idm_world_neighbour_pairs(w));
    free(a);
    free(b);
}

static void random_configuration(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    const double dg = 1e-3, width = 60 * dg;
    idm_rng rng;
    idm_rng_seed(&rng, 42);
    for (int trial = 0; trial < 3; trial++) {
        idm_world *w;
        int n = 3000;
        assert_int_equal(idm_world_create(&w, &p, width, width, n), IDM_OK);
        for (int i = 0; i < n; i++) {
            double r = 0.5 * dg * idm_rng_range(&rng, 0.8, 1.2);
            idm_world_add_grain(w, idm_rng_range(&rng, r, width - r), idm_rng_range(&rng, r, 50 * dg), 0, 0, r,
                                (uint32_t)i);
        }
        /* a projectile 100 grains wide sitting on the cloud */
        idm_world_set_projectile(w, 0.5 * width, 45 * dg + 50 * dg * (trial + 1) / 3.0, 0, 0, 100 * dg, 2520);
        compare_with_brute_force(w, true);
        idm_world_destroy(w);
    }
}

static void after_many_steps(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = 2;
    const double dg = 1e-3, width = 150 * dg;
    idm_rng rng;
    idm_rng_seed(&rng, 7);
    idm_world *w;
    int n = 0, cap = 150 * 40;
    assert_int_equal(idm_world_create(&w, &p, width, 60 * dg, cap), IDM_OK);
    const double px = 0.5 * width, py = 40 * 1.25 * dg + 50 * dg - 0.2 * dg, pr = 50 * dg;
    for (int row = 0; row < 40; row++)
        for (int col = 0; col < 120; col++) {
            double r = 0.5 * dg * idm_rng_range(&rng, 0.8, 1.2);
            double x = (col + 0.5) * 1.25 * dg, y = (row + 0.5) * 1.25 * dg;
            if (hypot(x - px, y - py) < pr + r - 0.03 * dg)
                continue;
            idm_world_add_grain(w, x, y, idm_rng_range(&rng, -0.5, 0.5), idm_rng_range(&rng, -0.5, 0.5), r,
                                (uint32_t)n);
            n++;
        }
    idm_world_set_projectile(w, px, py, 0.0, -3.0, 2 * pr, 2520);
    compare_with_brute_force(w, false);
    for (int round = 0; round < 4; round++) {
        assert_int_equal(idm_world_advance(w, 2500), IDM_OK);
        print_message("projectile at y = %.6g m, vy = %.3g m/s, %d contacts\n", w->proj.y, w->proj.vy, w->proj.contacts);
        compare_with_brute_force(w, round == 3);
    }
    assert_true(w->rebuilds > 4);
    idm_world_destroy(w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(random_configuration),
        cmocka_unit_test(after_many_steps),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
