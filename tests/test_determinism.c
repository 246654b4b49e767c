/* Reproducibility: two runs with the same thread count are bitwise equal;
 * 1 and 2 threads agree to round-off (different summation order only). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "impactdem/world.h"
#include "util/rng.h"

typedef struct state {
    int n;
    double *x, *y, *vx, *vy;
    double px, py, pvy;
} state;

static state run(int threads)
{
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = threads;
    const double dg = 1e-3, width = 80 * dg;
    idm_rng rng;
    idm_rng_seed(&rng, 3);
    idm_world *w;
    assert_int_equal(idm_world_create(&w, &p, width, 40 * dg, 64 * 25), IDM_OK);
    int n = 0;
    for (int row = 0; row < 25; row++)
        for (int col = 0; col < 64; col++) {
            double r = 0.5 * dg * idm_rng_range(&rng, 0.8, 1.2);
            idm_world_add_grain(w, (col + 0.5) * 1.22 * dg + idm_rng_range(&rng, -0.01, 0.01) * dg,
                                (row + 0.5) * 1.21 * dg, idm_rng_range(&rng, -0.3, 0.3),
                                idm_rng_range(&rng, -0.3, 0.3), r, (uint32_t)n);
            n++;
        }
    idm_world_set_projectile(w, 0.5 * width, 25 * 1.21 * dg + 10.5 * dg, 0, -1.0, 20 * dg, 2520);
    assert_int_equal(idm_world_advance(w, 4000), IDM_OK);
    idm_world_sync(w);
    state s = {n, calloc((size_t)n, 8), calloc((size_t)n, 8), calloc((size_t)n, 8), calloc((size_t)n, 8),
               w->proj.x, w->proj.y, w->proj.vy};
    for (int i = 0; i < w->n; i++) {
        uint32_t id = w->id[i];
        s.x[id] = w->x[i];
        s.y[id] = w->y[i];
        s.vx[id] = w->vx[i];
        s.vy[id] = w->vy[i];
    }
    idm_world_destroy(w);
    return s;
}

static void release(state *s)
{
    free(s->x);
    free(s->y);
    free(s->vx);
    free(s->vy);
}

static void same_threads_bitwise(void **st)
{
    (void)st;
    for (int t = 1; t <= 2; t++) {
        state a = run(t), b = run(t);
        assert_memory_equal(a.x, b.x, (size_t)a.n * 8);
        assert_memory_equal(a.y, b.y, (size_t)a.n * 8);
        assert_memory_equal(a.vx, b.vx, (size_t)a.n * 8);
        assert_memory_equal(a.vy, b.vy, (size_t)a.n * 8);
        assert_memory_equal(&a.py, &b.py, 8);
        release(&a);
        release(&b);
    }
}

static void one_and_two_threads_agree(void **st)
{
    (void)st;
    state a = run(1), b = run(2);
    double dmax = 0, vmax = 0;
    for (int i = 0; i < a.n; i++) {
        dmax = fmax(dmax, fmax(fabs(a.x[i] - b.x[i]), fabs(a.y[i] - b.y[i])));
        vmax = fmax(vmax, fmax(fabs(a.vx[i] - b.vx[i]), fabs(a.vy[i] - b.vy[i])));
    }
    print_message("1 vs 2 threads after 4000 steps: |dx| <= %.3g m, |dv| <= %.3g m/s\n", dmax, vmax);
    /* round-off (1e-16 relative of ~0.05 m) amplified by a few thousand collisions stays far below 1 nm */
    assert_true(dmax < 1e-9);
    assert_true(fabs(a.py - b.py) < 1e-9);
    release(&a);
    release(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_threads_bitwise),
        cmocka_unit_test(one_and_two_threads_agree),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
