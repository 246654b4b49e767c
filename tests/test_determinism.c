/* Reproducibility: two runs are bitwise equal, and so are runs on 1 and 2
 * threads (each grain sums its own contacts in a fixed order), whatever
 * the partition of the grains between the threads. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "core/neighbour.h"
#include "impactdem/world.h"
#include "util/rng.h"

typedef struct state {
    int n;
    double *x, *y, *vx, *vy;
    double px, py, pvy;
} state;

/* skew: the first thread's share of the pass, or 0 for the default */
static state run_skewed(int threads, double skew)
{
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = threads;
    const double dg = 1e-3, width = 80 * dg;
    idm_rng rng;
    idm_rng_seed(&rng, 3);
    idm_world *w;
    assert_int_equal(idm_world_create(&w, &p, width, 40 * dg, 64 * 25), IDM_OK);
    if (skew > 0) /* kept at each rebuild; the balance may move it after */
        idm__balance_set_shares(w, (double[2]){skew, 1 - skew});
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

static state run(int threads)
{
    return run_skewed(threads, 0);
}

static void release(state *s)
{
    free(s->x);
    free(s->y);
    free(s->vx);
    free(s->vy);
}

static void assert_same(const state *a, const state *b)
{
    assert_int_equal(a->n, b->n);
    assert_memory_equal(a->x, b->x, (size_t)a->n * 8);
    assert_memory_equal(a->y, b->y, (size_t)a->n * 8);
    assert_memory_equal(a->vx, b->vx, (size_t)a->n * 8);
    assert_memory_equal(a->vy, b->vy, (size_t)a->n * 8);
    assert_memory_equal(&a->py, &b->py, 8);
}

static void same_threads_bitwise(void **st)
{
    (void)st;
    for (int t = 1; t <= 2; t++) {
        state a = run(t), b = run(t);
        assert_same(&a, &b);
        release(&a);
        release(&b);
    }
}

/* Each grain sums its own contacts in list order (owner computes), so the
 * thread count changes nothing: 1 and 2 threads agree bit for bit. */
static void one_and_two_threads_agree(void **st)
{
    (void)st;
    state a = run(1), b = run(2);
    assert_same(&a, &b);
    release(&a);
    release(&b);
}

/* The partition (which the balance moves by the threads' speeds) only
 * says who computes a grain: far from even, the bits are the same. */
static void any_partition_agrees(void **st)
{
    (void)st;
    state a = run(1);
    for (int k = 0; k < 2; k++) {
        state b = run_skewed(2, k == 0 ? 0.9 : 0.1);
        assert_same(&a, &b);
        release(&b);
    }
    release(&a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_threads_bitwise),
        cmocka_unit_test(one_and_two_threads_agree),
        cmocka_unit_test(any_partition_agrees),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
