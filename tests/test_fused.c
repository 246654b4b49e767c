/* The fused step (forces and kick/drift in one pass, idm__forces_step) must
 * give the trajectory of the separate scheme (a force pass, then the
 * kick/drift sweep) bit for bit. idm_world_advance(w, 1) never fuses: it is
 * the separate scheme, step by step, so it is the reference here for one
 * long call and for calls of a few steps, with the projectile, drag, the
 * attraction clamp, rebuilds, a grain count that leaves a slice part-empty,
 * and 1 and 2 threads, and with velocities synchronised between calls (as
 * an impact's rows do); and the two root kernels of the pass must agree. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "core/world_internal.h"
#include "impactdem/world.h"
#include "util/rng.h"

enum { COLS = 61, ROWS = 25, STEPS = 3000 };

typedef struct variant {
    int threads;
    double drag;
    bool clamp;
} variant;

static idm_world *make_world_roots(const variant *v, idm_roots roots)
{
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = v->threads;
    p.integration.roots = roots;
    p.contact.clamp_attraction = v->clamp;
    const double dg = 1e-3, width = 76 * dg;
    idm_rng rng;
    idm_rng_seed(&rng, 11);
    idm_world *w;
    assert_int_equal(idm_world_create(&w, &p, width, 40 * dg, COLS * ROWS), IDM_OK);
    int n = 0;
    for (int row = 0; row < ROWS; row++)
        for (int col = 0; col < COLS; col++) {
            double r = 0.5 * dg * idm_rng_range(&rng, 0.8, 1.2);
            assert_int_equal(idm_world_add_grain(w, (col + 0.5) * 1.22 * dg + idm_rng_range(&rng, -0.01, 0.01) * dg,
                                                 (row + 0.5) * 1.21 * dg, idm_rng_range(&rng, -0.5, 0.5),
                                                 idm_rng_range(&rng, -0.5, 0.5), r, (uint32_t)n),
                             IDM_OK);
            n++;
        }
    idm_world_set_projectile(w, 0.5 * width, ROWS * 1.21 * dg + 10.0 * dg, 0.1, -4.0, 20 * dg, 2520);
    w->drag = v->drag;
    return w;
}

static idm_world *make_world(const variant *v)
{
    return make_world_roots(v, IDM_ROOTS_AUTO);
}

static void assert_same_world(const idm_world *a, const idm_world *b)
{
    assert_int_equal(a->n, b->n);
    assert_int_equal(a->step, b->step);
    assert_int_equal(a->rebuilds, b->rebuilds);
    assert_memory_equal(a->id, b->id, (size_t)a->n * sizeof *a->id);
    assert_memory_equal(a->x, b->x, (size_t)a->n * 8);
    assert_memory_equal(a->y, b->y, (size_t)a->n * 8);
    assert_memory_equal(a->vx, b->vx, (size_t)a->n * 8);
    assert_memory_equal(a->vy, b->vy, (size_t)a->n * 8);
    assert_memory_equal(a->fx, b->fx, (size_t)a->n * 8);
    assert_memory_equal(a->fy, b->fy, (size_t)a->n * 8);
    const double pa[6] = {a->proj.x, a->proj.y, a->proj.vx, a->proj.vy, a->proj.fx, a->proj.fy};
    const double pb[6] = {b->proj.x, b->proj.y, b->proj.vx, b->proj.vy, b->proj.fx, b->proj.fy};
    assert_memory_equal(pa, pb, sizeof pa);
    assert_int_equal(a->proj.contacts, b->proj.contacts);
    assert_memory_equal(&a->max_overlap, &b->max_overlap, 8);
}

static void check_variant(const variant *v)
{
    idm_world *ref = make_world(v), *one_call = make_world(v), *chunks = make_world(v), *synced = make_world(v);
    int most_contacts = 0;
    for (int s = 0; s < STEPS; s++) {
        idm_status e = idm_world_advance(ref, 1);
        if (e != IDM_OK)
            print_message("%s\n", idm_last_error());
        assert_int_equal(e, IDM_OK);
        most_contacts = ref->proj.contacts > most_contacts ? ref->proj.contacts : most_contacts;
    }
    assert_int_equal(idm_world_advance(one_call, STEPS), IDM_OK);
    for (int done = 0; done < STEPS;) {
        int k = done + 7 <= STEPS ? 7 : STEPS - done; /* calls of 7 steps, so rebuilds fall mid-call */
        assert_int_equal(idm_world_advance(chunks, (uint64_t)k), IDM_OK);
        /* and velocities synchronised after each call, as an impact does for
         * a row of its series: output must not change the trajectory */
        assert_int_equal(idm_world_advance(synced, (uint64_t)k), IDM_OK);
        idm_world_sync(synced);
        done += k;
    }
    /* the case must exercise what it claims: rebuilds and the projectile in contact */
    assert_true(ref->rebuilds >= 3);
    assert_true(most_contacts >= 2);
    assert_true(ref->n % 8 != 0);
    assert_same_world(ref, one_call);
    assert_same_world(ref, chunks);
    idm_world_sync(ref);
    idm_world_sync(one_call);
    assert_memory_equal(ref->vx, one_call->vx, (size_t)ref->n * 8);
    assert_same_world(ref, synced);
    idm_world_destroy(synced);
    idm_world_destroy(ref);
    idm_world_destroy(one_call);
    idm_world_destroy(chunks);
}

static void fused_equals_separate(void **st)
{
    (void)st;
    check_variant(&(variant){1, 0.0, false});
}

static void fused_equals_separate_two_threads(void **st)
{
    (void)st;
    check_variant(&(variant){2, 0.0, false});
}

static void fused_equals_separate_with_drag_and_clamp(void **st)
{
    (void)st;
    check_variant(&(variant){1, 40.0, true});
}

/* The FMA roots (roots_avx512.h) give the hardware's bits, so a run does
 * not depend on the kernel integration.roots picks, nor on what auto's
 * timing picks. */
static idm_world *world_with_roots(idm_roots roots, const variant *v)
{
    idm_world *w = make_world_roots(v, roots);
    return w;
}

static void root_kernels_give_the_same_bits(void **st)
{
    (void)st;
    const variant v = {2, 0.0, true};
    idm_world *hw = world_with_roots(IDM_ROOTS_HARDWARE, &v), *fma = world_with_roots(IDM_ROOTS_FMA, &v);
    idm_world *autosel = world_with_roots(IDM_ROOTS_AUTO, &v);
    assert_string_equal(idm_world_get_stats(hw).root_kernel, "hardware");
    if (strcmp(idm_world_get_stats(fma).root_kernel, "fma") != 0) {
        idm_world_destroy(hw);
        idm_world_destroy(fma);
        idm_world_destroy(autosel);
        skip(); /* built without AVX-512 F and DQ: one kernel only */
    }
    assert_string_equal(idm_world_get_stats(autosel).root_kernel, "auto");
    int most_contacts = 0;
    for (int done = 0; done < STEPS; done += 10) { /* calls of 10 steps: fused, rebuilds mid-call */
        assert_int_equal(idm_world_advance(hw, 10), IDM_OK);
        assert_int_equal(idm_world_advance(fma, 10), IDM_OK);
        assert_int_equal(idm_world_advance(autosel, 10), IDM_OK);
        most_contacts = hw->proj.contacts > most_contacts ? hw->proj.contacts : most_contacts;
    }
    assert_true(most_contacts >= 2 && hw->rebuilds >= 3);
    assert_same_world(hw, fma);
    assert_same_world(hw, autosel);
    assert_string_not_equal(idm_world_get_stats(autosel).root_kernel, "auto"); /* chosen after its trials */
    idm_world_destroy(hw);
    idm_world_destroy(fma);
    idm_world_destroy(autosel);
}

static void bad_root_choice_is_refused(void **st)
{
    (void)st;
    idm_params p;
    idm_params_default(&p);
    idm_world *w = NULL;
    p.integration.roots = (idm_roots)7;
    const idm_status e = idm_world_create(&w, &p, 0.05, 0.05, 10);
    assert_int_equal(e, IDM_ERR_CONFIG);
    assert_non_null(strstr(idm_last_error(), "integration.roots = 7"));
    idm_world_destroy(w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(fused_equals_separate),
        cmocka_unit_test(fused_equals_separate_two_threads),
        cmocka_unit_test(fused_equals_separate_with_drag_and_clamp),
        cmocka_unit_test(root_kernels_give_the_same_bits),
        cmocka_unit_test(bad_root_choice_is_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
