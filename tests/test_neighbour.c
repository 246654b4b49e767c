/* The Verlet list finds exactly the contacts a brute-force O(N^2) scan
 * finds: on random polydisperse configurations (overlaps allowed), with a
 * body 100 times larger than a grain, after many steps of motion with
 * rebuilds, and with lone grains in flight let cover their clearance
 * between rebuilds (also through a checkpoint), and with lists rebuilt in
 * place for the grains that moved (also through a checkpoint). The force pass gives the
 * forces of a brute-force sum of the contact law over every pair in long
 * double, on any thread count. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "impactdem/contact.h"
#include "core/world_hooks.h"
#include "impactdem/world.h"
#include "core/neighbour.h"
#include "run/checkpoint.h"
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
        int npa = idm__world_list_projectile_contacts(w, pa, w->n), npb = 0;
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
    print_message("%ld contacts agree (%zu listed pairs)\n", na, idm_world_get_stats(w).neighbour_pairs);
    free(a);
    free(b);
}

/* n grains of diameter uniform in 0.8-1.2 d_g at random in [0, width] x
 * [0, top], overlaps allowed */
static void random_cloud(idm_world *w, idm_rng *rng, int n, double width, double top)
{
    const double dg = 1e-3;
    for (int i = 0; i < n; i++) {
        double r = 0.5 * dg * idm_rng_range(rng, 0.8, 1.2);
        idm_world_add_grain(w, idm_rng_range(rng, r, width - r), idm_rng_range(rng, r, top), 0, 0, r, (uint32_t)i);
    }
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
        random_cloud(w, &rng, n, width, 50 * dg);
        /* a projectile 100 grains wide sitting on the cloud */
        idm_world_set_projectile(w, 0.5 * width, 45 * dg + 50 * dg * (trial + 1) / 3.0, 0, 0, 100 * dg, 2520);
        compare_with_brute_force(w, true);
        idm_world_destroy(w);
    }
}

/* Four times as crowded (overlaps everywhere): grains with more than the 8
 * half-list candidates a rebuild stages per grain, so the list is made by
 * the second scan; the same contacts as brute force. */
static void crowded_configuration(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    const double dg = 1e-3, width = 30 * dg;
    idm_rng rng;
    idm_rng_seed(&rng, 7);
    idm_world *w;
    const int n = 3000;
    assert_int_equal(idm_world_create(&w, &p, width, width, n), IDM_OK);
    random_cloud(w, &rng, n, width, 25 * dg);
    compare_with_brute_force(w, false);
    /* the most grains within the skin of one grain, by brute force: the
     * half stencil holds about half of them, so more than 3 x 8 puts some
     * grain's half list past the 8 a rebuild stages */
    int most = 0;
    for (int i = 0; i < n; i++) {
        int c = 0;
        for (int j = 0; j < n; j++) {
            double dx = w->x[i] - w->x[j], dy = w->y[i] - w->y[j], cut = w->r[i] + w->r[j] + p.integration.skin * dg;
            c += j != i && dx * dx + dy * dy < cut * cut;
        }
        most = c > most ? c : most;
    }
    print_message("at most %d candidates within the skin of a grain\n", most);
    assert_true(most > 3 * 8);
    idm_world_destroy(w);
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

/* Grains in flight (lone grains: no neighbour, two skins and more of room)
 * may cover their clearance, not half a skin, between rebuilds. Six of them
 * at 25 m/s over a gas of slower grains, no gravity: two at the side walls,
 * two head-on at each other, one at the projectile, one into the gas, one
 * across the box. At every call of 1 or 3 steps the listed contacts are the
 * brute force's, and each flyer meets what it was thrown at. The half-skin
 * rule alone rebuilds once per half skin (75 um) the fastest grain flies:
 * the flyers keep over 23 m/s throughout, 2.3 um a step, so at least once
 * per 33 steps, 97 times in 3200 (107 measured); here, less than half that,
 * and in the first 1600 steps (before any flyer is near what it was thrown
 * at), less than a quarter.
 * With partners, each flyer flies with a second grain 0.3 skins beside it
 * (the one at the projectile with a third, touching), and the one across
 * the box with a partner drifting off at 1 m/s: no flyer is lone, but each
 * group is a lone cluster, and the same holds. */
enum { FLYERS = 7, FREE_FLIGHT = 1600 /* steps before the first flyer, at the right wall, is within 2 skins of anything */ };
static const double FLYER_SPEED = 25.0;

/* rows x cols grains on a square lattice of `pitch` d_g, the first column
 * x0 pitches from the left wall, diameters uniform in 0.8-dmax d_g,
 * velocities uniform in +-vmax; ids from 0; returns how many. */
static int add_lattice(idm_world *w, idm_rng *rng, int rows, int cols, double pitch, double x0, double dmax,
                       double vmax)
{
    const double dg = 1e-3;
    int n = 0;
    for (int row = 0; row < rows; row++)
        for (int col = 0; col < cols; col++) {
            const double r = 0.5 * dg * idm_rng_range(rng, 0.8, dmax);
            assert_int_equal(idm_world_add_grain(w, (col + x0) * pitch * dg, (row + 0.5) * pitch * dg,
                                                 idm_rng_range(rng, -vmax, vmax), idm_rng_range(rng, -vmax, vmax), r,
                                                 (uint32_t)n),
                             IDM_OK);
            n++;
        }
    return n;
}

/* The box of lone_grains_in_flight, the flyers alone or with partners;
 * returns the id of the first flyer (flyer k has id first + k). */
static uint32_t flyers_world(idm_params *p, idm_world **out, bool partners)
{
    idm_params_default(p);
    p->integration.gravity = 0.0;
    const double dg = 1e-3, width = 60 * dg, v = FLYER_SPEED;
    idm_rng rng;
    idm_rng_seed(&rng, 11);
    idm_world *w;
    assert_int_equal(idm_world_create(&w, p, width, 60 * dg, 1024), IDM_OK);
    int n = add_lattice(w, &rng, 12, 47, 1.25, 0.7, 1.2, 0.5);
    idm_world_set_projectile(w, 30 * dg, 40 * dg, 0, 0, 10 * dg, 2520);
    const double fly[FLYERS][4] = {
        {5, 50, -v, 0},  /* 0: left wall        */
        {55, 50, v, 0},  /* 1: right wall       */
        {24, 55, v, 0},  /* 2: head-on with 3   */
        {36, 55, -v, 0}, /* 3                   */
        {30, 52, 0, -v}, /* 4: the projectile   */
        {45, 22, 0, -v}, /* 5: into the gas     */
        {12, 32, 0.7 * v, 0.7 * v}, /* 6: across the box */
    };
    const uint32_t first = (uint32_t)n;
    for (int k = 0; k < FLYERS; k++)
        assert_int_equal(idm_world_add_grain(w, fly[k][0] * dg, fly[k][1] * dg, fly[k][2], fly[k][3], 0.5 * dg,
                                             first + (uint32_t)k),
                         IDM_OK);
    uint32_t id = first + FLYERS;
    for (int k = 0; partners && k < FLYERS; k++) {
        /* beside the flyer, across its path: 0.3 skins apart (listed, not
         * touching); the third of flyer 4 touching it on the other side */
        const double speed = hypot(fly[k][2], fly[k][3]), ux = -fly[k][3] / speed, uy = fly[k][2] / speed;
        const double gap = 0.3 * p->integration.skin * dg, drift = k == 6 ? 1.0 : 0.0;
        assert_int_equal(idm_world_add_grain(w, fly[k][0] * dg + ux * (dg + gap), fly[k][1] * dg + uy * (dg + gap),
                                             fly[k][2] + drift * ux, fly[k][3] + drift * uy, 0.5 * dg, id++),
                         IDM_OK);
        if (k == 4)
            assert_int_equal(idm_world_add_grain(w, fly[k][0] * dg - ux * (dg - 1e-6), fly[k][1] * dg - uy * (dg - 1e-6),
                                                 fly[k][2], fly[k][3], 0.5 * dg, id++),
                             IDM_OK);
    }
    *out = w;
    return first;
}

/* 3200 steps of the box, in calls of 1 and 3, the lists against brute
 * force after each; then each flyer has met what it was thrown at, with
 * fewer than half the rebuilds of the half-skin rule. */
static void flyers_fly(bool partners)
{
    idm_params p;
    idm_world *w;
    const uint32_t first = flyers_world(&p, &w, partners);
    const double width = w->width, v = FLYER_SPEED;
    long steps = 0;
    uint64_t in_free_flight = 0;
    for (int call = 0; steps < 3200; call++) {
        const int chunk = call % 2 ? 3 : 1;
        assert_int_equal(idm_world_advance(w, (uint64_t)chunk), IDM_OK);
        steps += chunk;
        if (steps <= FREE_FLIGHT)
            in_free_flight = w->rebuilds;
        long cap = 8L * w->n + 64;
        uint32_t *a = malloc((size_t)cap * 2 * sizeof *a), *b = malloc((size_t)cap * 2 * sizeof *b);
        long na = idm_world_list_contacts(w, a, cap), nb = brute_contacts(w, b, cap);
        assert_int_equal(na, nb);
        qsort(a, (size_t)na, 2 * sizeof *a, cmp_pair);
        qsort(b, (size_t)nb, 2 * sizeof *b, cmp_pair);
        assert_memory_equal(a, b, (size_t)na * 2 * sizeof *a);
        free(a);
        free(b);
        int npb = 0;
        for (int i = 0; i < w->n; i++) {
            double dx = w->proj.x - w->x[i], dy = w->proj.y - w->y[i], rs = w->proj.r + w->r[i];
            npb += dx * dx + dy * dy < rs * rs;
        }
        uint32_t ids[64];
        assert_int_equal(idm__world_list_projectile_contacts(w, ids, 64), npb);
    }
    double vx[FLYERS], vy[FLYERS];
    for (int i = 0; i < w->n; i++) {
        if (w->id[i] >= first && w->id[i] < first + FLYERS) {
            vx[w->id[i] - first] = w->vx[i];
            vy[w->id[i] - first] = w->vy[i];
        }
        if (w->id[i] >= first)
            assert_true(w->x[i] > 0 && w->x[i] < width);
    }
    int clusters = 0;
    for (int k = 0; k < w->nb->lone_n; k++)
        clusters += w->nb->lone[k].count > 1;
    print_message("%s: %llu rebuilds in %ld steps (%llu in the first %d), %d lone clusters at the last; flyers' vx: "
                  "%.3g %.3g %.3g %.3g, vy: %.3g %.3g\n", partners ? "with partners" : "alone",
                  (unsigned long long)w->rebuilds, steps, (unsigned long long)in_free_flight, FREE_FLIGHT, clusters,
                  vx[0], vx[1], vx[2], vx[3], vy[4], vy[5]);
    assert_true(vx[0] > 0.5 * v && vx[1] < -0.5 * v); /* back off the walls */
    assert_true(vx[2] < 0 && vx[3] > 0);             /* through each other they would keep their signs */
    assert_true(vy[4] > 0.5 * v);                    /* off the projectile, 100 times heavier */
    assert_true(vy[5] > -0.9 * v);                   /* slowed by the gas */
    assert_true(w->rebuilds < 97 / 2);
    /* until the first flyer nears what it was thrown at, the half-skin rule
     * needs at least FREE_FLIGHT / 33 rebuilds */
    assert_true(in_free_flight < FREE_FLIGHT / 33 / 4);
    idm_world_destroy(w);
}

static void lone_grains_in_flight(void **state)
{
    (void)state;
    flyers_fly(false);
}

static void lone_clusters_in_flight(void **state)
{
    (void)state;
    flyers_fly(true);
}

/* World a saved to a checkpoint and loaded again. */
static idm_world *through_checkpoint(const idm_world *a, const idm_params *p)
{
    char path[64];
    snprintf(path, sizeof path, "/tmp/idm_test_lone_%d.h5", (int)getpid());
    idm__run_state rs = {0};
    idm_world *b;
    assert_int_equal(idm__checkpoint_save(path, a, &rs), IDM_OK);
    assert_int_equal(idm__checkpoint_load(path, p, &b, &rs), IDM_OK);
    remove(path);
    return b;
}

/* the same grains, bit for bit, in the same order */
static void assert_same_grains(const idm_world *a, const idm_world *b)
{
    assert_int_equal(a->n, b->n);
    const size_t bytes = (size_t)a->n * sizeof(double);
    assert_memory_equal(a->x, b->x, bytes);
    assert_memory_equal(a->y, b->y, bytes);
    assert_memory_equal(a->vx, b->vx, bytes);
    assert_memory_equal(a->vy, b->vy, bytes);
    assert_memory_equal(a->id, b->id, (size_t)a->n * sizeof *a->id);
}

/* A checkpoint taken while grains are lone holds their build positions (not
 * the followed ones of x_ref): the world loaded from it rebuilds the same
 * lists with the same lone grains and goes on bit for bit. */
static void resume_bitwise(bool partners)
{
    idm_params p;
    idm_world *a, *b;
    flyers_world(&p, &a, partners);
    /* on until a lone grain has flown a skin from its build position, more
     * than the half skin the bed's test allows */
    bool far = false;
    for (int s = 0; s < 3000 && !far; s++) {
        assert_int_equal(idm_world_advance(a, 1), IDM_OK);
        for (int k = 0; k < a->nb->lone_n; k++)
            far |= a->nb->lone[k].moved > a->nb->skin && (a->nb->lone[k].count > 1) == partners;
    }
    assert_true(far);
    b = through_checkpoint(a, &p);
    const uint64_t rebuilds = a->rebuilds;
    assert_int_equal(b->rebuilds, rebuilds);
    for (int round = 0; round < 60; round++) { /* a rebuild the other has not made shows at once */
        assert_int_equal(idm_world_advance(a, 25), IDM_OK);
        assert_int_equal(idm_world_advance(b, 25), IDM_OK);
        assert_int_equal(a->rebuilds, b->rebuilds);
    }
    print_message("%llu rebuilds before the checkpoint, %llu after 1500 steps more\n",
                  (unsigned long long)rebuilds, (unsigned long long)(a->rebuilds - rebuilds));
    assert_int_equal(a->rebuilds, b->rebuilds);
    assert_int_equal(a->n, b->n);
    assert_same_grains(a, b);
    idm_world_destroy(a);
    idm_world_destroy(b);
}

static void lone_grains_resume_bitwise(void **state)
{
    (void)state;
    resume_bitwise(false);
}

/* the same with the flyers' partners: lone clusters through a checkpoint */
static void lone_clusters_resume_bitwise(void **state)
{
    (void)state;
    resume_bitwise(true);
}

/* The lone grains are the fastest of those without a neighbour at the
 * build; a checkpoint saves the speeds of a later step, by which two may
 * have swapped ranks. 31 grains at 3 m/s across the box, and two, P rising
 * at 2 m/s and Q falling at 1.9998 m/s, for the 32nd place: P takes it at
 * the build, and gravity has put Q ahead 300 steps later, with no rebuild
 * between. The world loaded from a checkpoint then has the same lone
 * grains (P, not Q), so it goes on as the one never stopped. */
static void lone_grains_resume_when_their_speeds_cross(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    const double dg = 1e-3;
    idm_world *a, *b;
    assert_int_equal(idm_world_create(&a, &p, 100 * dg, 100 * dg, 64), IDM_OK);
    enum { FAST = 31, P = 31, Q = 32 };
    for (int k = 0; k < FAST + 2; k++) {
        const double x = (10 + 8 * (k % 11)) * dg, y = (20 + 8 * (k / 11)) * dg;
        const double vx = k < FAST ? (k % 2 ? 3.0 : -3.0) : 0.0, vy = k == P ? 2.0 : k == Q ? -1.9998 : 0.0;
        assert_int_equal(idm_world_add_grain(a, x, y, vx, vy, 0.5 * dg, (uint32_t)k), IDM_OK);
    }
    assert_int_equal(idm_world_advance(a, 300), IDM_OK);
    assert_int_equal(a->rebuilds, 1);
    double sp = 0, sq = 0;
    for (int i = 0; i < a->n; i++) {
        if (a->id[i] == P) sp = hypot(a->vx[i], a->vy[i]);
        if (a->id[i] == Q) sq = hypot(a->vx[i], a->vy[i]);
    }
    assert_true(sq > sp); /* the ranks have crossed */
    b = through_checkpoint(a, &p);
    uint32_t lone_a[64], lone_b[64];
    assert_int_equal(a->nb->lone_n, FAST + 1);
    assert_int_equal(b->nb->lone_n, a->nb->lone_n);
    for (int k = 0; k < a->nb->lone_n; k++) {
        lone_a[k] = a->id[a->nb->lone[k].i];
        lone_b[k] = b->id[b->nb->lone[k].i];
    }
    qsort(lone_a, (size_t)a->nb->lone_n, sizeof *lone_a, cmp_u32);
    qsort(lone_b, (size_t)b->nb->lone_n, sizeof *lone_b, cmp_u32);
    assert_int_equal(lone_a[FAST], P);
    assert_memory_equal(lone_a, lone_b, (size_t)a->nb->lone_n * sizeof *lone_a);
    for (int round = 0; round < 20; round++) {
        assert_int_equal(idm_world_advance(a, 50), IDM_OK);
        assert_int_equal(idm_world_advance(b, 50), IDM_OK);
        assert_int_equal(a->rebuilds, b->rebuilds);
    }
    assert_memory_equal(a->x, b->x, (size_t)a->n * sizeof(double));
    assert_memory_equal(a->vy, b->vy, (size_t)a->n * sizeof(double));
    idm_world_destroy(a);
    idm_world_destroy(b);
}

/* The dissipative Hertz force on a from b (long double), as in contact.h. */
static void brute_pair(long double xa, long double ya, long double vxa, long double vya, long double xb,
                       long double yb, long double vxb, long double vyb, long double rs, long double k,
                       long double gamma, bool clamp, long double *fx, long double *fy, long double *mag)
{
    long double dx = xa - xb, dy = ya - yb, dist = sqrtl(dx * dx + dy * dy);
    if (dist >= rs)
        return;
    long double nx = dx / dist, ny = dy / dist, ov = rs - dist;
    long double rate = (vxb - vxa) * nx + (vyb - vya) * ny;
    long double f = k * ov * sqrtl(ov) + gamma * rate;
    if (clamp && f < 0)
        f = 0;
    *fx += f * nx;
    *fy += f * ny;
    *mag += fabsl(f);
}

/* A jittered lattice of polydisperse grains, all overlapping their
 * neighbours by up to ~0.09 d_g, pressed on the three walls, moving at
 * random, with a projectile embedded in it; n is not a multiple of
 * the kernel's 8 lanes. */
static idm_world *pressed_lattice(const idm_params *p, idm_rng *rng, int cols, int rows)
{
    const double dg = 1e-3, width = cols * 0.96 * dg;
    idm_world *w;
    assert_int_equal(idm_world_create(&w, p, width, 2.0 * rows * dg, cols * rows), IDM_OK);
    const double pr = 5 * dg, px = 0.5 * width, py = 0.55 * rows * 0.96 * dg;
    int n = 0;
    for (int row = 0; row < rows; row++)
        for (int col = 0; col < cols; col++) {
            if ((row * cols + col) % 37 == 5)
                continue; /* holes, and an n that is not a multiple of 8 */
            double r = dg * idm_rng_range(rng, 0.47, 0.51);
            double x = (col + 0.5) * 0.96 * dg + dg * idm_rng_range(rng, -0.01, 0.01);
            double y = (row + 0.5) * 0.96 * dg + dg * idm_rng_range(rng, -0.01, 0.01);
            if (col == 0) x = r - 0.01 * dg;
            if (col == cols - 1) x = width - r + 0.01 * dg;
            if (row == 0) y = r - 0.01 * dg;
            if (hypot(x - px, y - py) < pr + 1.5 * dg)
                continue; /* room for the projectile and a ring of grains around it */
            assert_int_equal(idm_world_add_grain(w, x, y, idm_rng_range(rng, -0.5, 0.5), idm_rng_range(rng, -0.5, 0.5),
                                                 r, (uint32_t)n), IDM_OK);
            n++;
        }
    /* the ring: every grain pressed 0.02 d_g into the projectile */
    const int ring = (int)(2 * M_PI * (pr + 0.49 * dg) / dg);
    for (int k = 0; k < ring; k++) {
        double r = dg * idm_rng_range(rng, 0.47, 0.51), a = 2 * M_PI * k / ring, d = pr + r - 0.02 * dg;
        assert_int_equal(idm_world_add_grain(w, px + d * cos(a), py + d * sin(a), idm_rng_range(rng, -0.5, 0.5),
                                             idm_rng_range(rng, -0.5, 0.5), r, (uint32_t)n), IDM_OK);
        n++;
    }
    assert_true(n % 8 != 0);
    idm_world_set_projectile(w, px, py, 0.1, -1.0, 2 * pr, 2520);
    return w;
}

static void check_forces(const idm_params *p, int threads)
{
    idm_params q = *p;
    q.integration.threads = threads;
    idm_rng rng;
    idm_rng_seed(&rng, 11);
    idm_world *w = pressed_lattice(&q, &rng, 61, 23);
    assert_int_equal(idm_world_compute_forces(w), IDM_OK);
    const double dg = q.material.grain_diameter;
    const long double k_ref = (long double)idm_params_k_ref(&q) * w->k_scale;
    const long double gamma = q.contact.gamma;
    const bool clamp = q.contact.clamp_attraction;
    const idm_stiffness_model model = q.contact.stiffness;
    long double pfx = 0, pfy = 0, pmag = 0;
    double worst = 0.0;
    int touching = 0;
    long double *err = calloc((size_t)w->n, sizeof *err), *sum = calloc((size_t)w->n, sizeof *sum);
    long double total = 0;
    for (int i = 0; i < w->n; i++) {
        long double fx = 0, fy = 0, mag = 0;
        for (int j = 0; j < w->n; j++) {
            if (j == i)
                continue;
            double k = idm_pair_stiffness((double)k_ref, dg / 4, model, w->r[i], w->r[j]);
            brute_pair(w->x[i], w->y[i], w->vx[i], w->vy[i], w->x[j], w->y[j], w->vx[j], w->vy[j],
                       (long double)w->r[i] + w->r[j], k, gamma, clamp, &fx, &fy, &mag);
        }
        const double kw = idm_pair_stiffness((double)k_ref, dg / 4, model, w->r[i], INFINITY);
        /* the walls: left x = 0, right x = width, bottom y = 0 */
        long double ov = w->r[i] - w->x[i];
        if (ov > 0) { long double f = kw * ov * sqrtl(ov) - gamma * w->vx[i]; if (clamp && f < 0) f = 0; fx += f; mag += fabsl(f); }
        ov = w->x[i] + w->r[i] - w->width;
        if (ov > 0) { long double f = kw * ov * sqrtl(ov) + gamma * w->vx[i]; if (clamp && f < 0) f = 0; fx -= f; mag += fabsl(f); }
        ov = w->r[i] - w->y[i];
        if (ov > 0) { long double f = kw * ov * sqrtl(ov) - gamma * w->vy[i]; if (clamp && f < 0) f = 0; fy += f; mag += fabsl(f); }
        /* the projectile */
        long double gx = 0, gy = 0, gm = 0;
        double kp = idm_pair_stiffness((double)k_ref, dg / 4, model, w->proj.r, w->r[i]);
        brute_pair(w->x[i], w->y[i], w->vx[i], w->vy[i], w->proj.x, w->proj.y, w->proj.vx, w->proj.vy,
                   (long double)w->proj.r + w->r[i], kp, gamma, clamp, &gx, &gy, &gm);
        fx += gx;
        fy += gy;
        mag += gm;
        pfx -= gx;
        pfy -= gy;
        pmag += gm;
        if (mag > 0)
            touching++;
        err[i] = fabsl(fx - w->fx[i]) + fabsl(fy - w->fy[i]);
        sum[i] = mag;
        total += mag;
    }
    /* relative to the grain's own sum of |f| plus the mean force: a contact
     * barely touching carries the absolute round-off of its overlap */
    const long double mean = total / touching;
    for (int i = 0; i < w->n; i++)
        worst = fmax(worst, (double)(err[i] / (sum[i] + mean)));
    free(err);
    free(sum);
    double perr = (double)((fabsl(pfx - w->proj.fx) + fabsl(pfy - w->proj.fy)) / pmag);
    print_message("%d threads, clamp %d: %d grains, %d touching, worst relative force error %.3g, projectile (%d contacts) %.3g\n",
                  threads, clamp, w->n, touching, worst, w->proj.contacts, perr);
    assert_true(touching > w->n * 9 / 10);
    assert_true(w->proj.contacts > 25);
    /* double precision: a few ulps of the largest term of each sum */
    assert_true(worst < 1e-12);
    assert_true(perr < 1e-12);
    idm_world_destroy(w);
}

static void forces_match_brute_force(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    check_forces(&p, 1);
    check_forces(&p, 2);
    p.contact.clamp_attraction = true;
    check_forces(&p, 1);
    p.contact.clamp_attraction = false;
    p.contact.stiffness = IDM_STIFFNESS_CONSTANT;
    check_forces(&p, 1);
}

/* Each grain sums its own contacts in a fixed order: 1 and 2 threads give
 * the same forces bit for bit. */
static void forces_independent_of_threads(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    idm_world *w[2];
    for (int t = 0; t < 2; t++) {
        p.integration.threads = t + 1;
        idm_rng rng;
        idm_rng_seed(&rng, 5);
        w[t] = pressed_lattice(&p, &rng, 90, 30);
        assert_int_equal(idm_world_compute_forces(w[t]), IDM_OK);
    }
    assert_int_equal(w[0]->n, w[1]->n);
    assert_memory_equal(w[0]->fx, w[1]->fx, (size_t)w[0]->n * sizeof(double));
    assert_memory_equal(w[0]->fy, w[1]->fy, (size_t)w[0]->n * sizeof(double));
    assert_memory_equal(&w[0]->proj.fy, &w[1]->proj.fy, sizeof(double));
    idm_world_destroy(w[0]);
    idm_world_destroy(w[1]);
}

/* Pairs at the edge of contact: d2 < (r_i + r_j)^2 may round to a distance
 * >= r_i + r_j, and an overlap of -1e-19 m must not reach a square root
 * (a NaN found preparing a 30,000-grain bed). Thousands of pairs placed
 * within a few ulps of contact, in every lane of a slice: every force is
 * finite and no larger than the law allows for an overlap of a few ulps. */
static void barely_touching_pairs_are_finite(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    const double dg = 1e-3;
    idm_rng rng;
    idm_rng_seed(&rng, 3);
    int nonfinite = 0;
    double worst = 0.0;
    for (int trial = 0; trial < 200; trial++) {
        idm_world *w;
        assert_int_equal(idm_world_create(&w, &p, 82 * dg, 10 * dg, 32), IDM_OK);
        for (int k = 0; k < 16; k++) {
            /* pairs 5 d_g apart, each within ~4 ulps of contact */
            double ra = dg * idm_rng_range(&rng, 0.4, 0.6), rb = dg * idm_rng_range(&rng, 0.4, 0.6);
            double a = idm_rng_range(&rng, 0, 2 * M_PI), rs = ra + rb;
            double d = rs * (1.0 - idm_rng_range(&rng, -4, 4) * 1.1e-16);
            double xa = (5.0 * k + 2.5) * dg, ya = 5 * dg;
            assert_int_equal(idm_world_add_grain(w, xa, ya, 0, 0, ra, (uint32_t)(2 * k)), IDM_OK);
            assert_int_equal(idm_world_add_grain(w, xa + d * cos(a), ya + d * sin(a), 0, 0, rb, (uint32_t)(2 * k + 1)),
                             IDM_OK);
        }
        idm_status st = idm_world_compute_forces(w);
        if (st != IDM_OK)
            print_message("%s\n", idm_last_error());
        assert_int_equal(st, IDM_OK);
        for (int i = 0; i < w->n; i++) {
            if (!isfinite(w->fx[i]) || !isfinite(w->fy[i]))
                nonfinite++;
            else
                worst = fmax(worst, hypot(w->fx[i], w->fy[i]));
        }
        idm_world_destroy(w);
    }
    /* an overlap of 8 ulps of 1 mm (1.8e-18 m) carries k xi^1.5 < 1e-17 N */
    print_message("3200 grains at the edge of contact: %d non-finite forces, largest |f| %.3g N\n", nonfinite, worst);
    assert_int_equal(nonfinite, 0);
    assert_true(worst < 1e-15);
}

/* One grain thrown at a wall from 3 skins away, integrated in 1D by the
 * world's scheme (velocity Verlet with the pending half kick, the damping
 * on the half-step velocity, the centre's coordinate stepped as the world
 * steps it, so that the contact starts at the same step): the reference
 * for the world's grains, whose walls are only tested in slices marked
 * near a wall at the last rebuild. A margin too small loses the contact
 * (the grain leaves the box) or its first steps. wall: 0 left, 1 right,
 * 2 floor; u0 > 0 is the speed towards the wall. */
static void wall_reference(const idm_params *p, int wall, double width, double k, double inv_m, double r, double c0,
                           double u0, long steps, double *c_end, double *u_end)
{
    const double dt = p->integration.dt, hdt = 0.5 * dt, gamma = p->contact.gamma;
    double c = c0, u = wall == 1 ? u0 : -u0; /* the centre's coordinate and velocity along the wall's normal axis */
    double a = 0.0;
    for (long s = 0; s < steps; s++) {
        u = (u + hdt * a) + hdt * a; /* close the pending half kick, open the next */
        c = c + dt * u;
        const double ov = wall == 1 ? (c + r) - width : r - c;
        double f = 0.0;
        if (ov > 0.0) {
            f = k * ov * sqrt(ov) + gamma * (wall == 1 ? u : -u); /* repulsion along the wall's inward normal */
            if (p->contact.clamp_attraction && f < 0.0)
                f = 0.0;
        }
        a = (wall == 1 ? -f : f) * inv_m;
    }
    *c_end = c;
    *u_end = u;
}

static void walls_met_between_rebuilds(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.integration.gravity = 0.0;
    const double dg = 1e-3, width = 30 * dg, skin = p.integration.skin * dg, gap = 3.0 * skin, v0 = 1.0;
    const long steps = 6000; /* 4500 to reach the wall, a few to bounce */
    idm_world *w;
    assert_int_equal(idm_world_create(&w, &p, width, 30 * dg, 24), IDM_OK);
    idm_rng rng;
    idm_rng_seed(&rng, 5);
    double radius[24], start[24];
    for (int k = 0; k < 8; k++) { /* 8 at each wall, 3 d_g apart */
        for (int wall = 0; wall < 3; wall++) {
            const int id = 3 * k + wall;
            const double r = radius[id] = 0.5 * dg * idm_rng_range(&rng, 0.8, 1.2), along = (4.0 + 3.0 * k) * dg;
            const double x = wall == 0 ? r + gap : wall == 1 ? width - r - gap : along;
            const double y = wall == 2 ? r + gap : along;
            start[id] = wall == 2 ? y : x;
            const double vx = wall == 0 ? -v0 : wall == 1 ? v0 : 0.0, vy = wall == 2 ? -v0 : 0.0;
            assert_int_equal(idm_world_add_grain(w, x, y, vx, vy, r, (uint32_t)id), IDM_OK);
        }
    }
    idm_status st = idm_world_advance(w, (uint64_t)steps);
    if (st != IDM_OK)
        print_message("%s\n", idm_last_error());
    assert_int_equal(st, IDM_OK);
    const double k_ref = idm_params_k_ref(&p) * w->k_scale;
    for (int i = 0; i < w->n; i++) {
        const int id = (int)w->id[i], wall = id % 3;
        const double r = radius[id];
        const double k = idm_pair_stiffness(k_ref, dg / 4.0, p.contact.stiffness, r, INFINITY);
        double c, u;
        wall_reference(&p, wall, width, k, w->inv_m[i], r, start[id], v0, steps, &c, &u);
        /* it came back, at the reference's speed */
        const double got_c = wall == 2 ? w->y[i] : w->x[i], got_u = wall == 2 ? w->vy[i] : w->vx[i];
        assert_true(wall == 1 ? u < -0.5 * v0 : u > 0.5 * v0);
        assert_float_equal(got_u, u, 1e-12 * v0);
        assert_float_equal(got_c, c, 1e-15);
    }
    /* lone at first (3 skins of clearance, the wall's; 3 d_g apart, so
     * none limits another's: a rebuild once each is near its wall), then a
     * rebuild per half skin travelled */
    print_message("%llu rebuilds\n", (unsigned long long)w->rebuilds);
    assert_true(w->rebuilds >= 3);
    idm_world_destroy(w);
}

/* Rebuilds in place (neighbour.h): a still lattice of 1,800 grains, no
 * gravity, each drifting at up to 0.05 m/s, and a projectile of 20 d_g
 * driven in at 10 m/s. Most rebuilds leave most grains their build
 * positions, so they are made in place; the bed is sorted again every
 * IDM__SORT_EVERY of them. */
static idm_world *still_lattice(idm_params *p)
{
    idm_params_default(p);
    p->integration.gravity = 0.0;
    const double dg = 1e-3, width = 60 * 1.1 * dg;
    idm_rng rng;
    idm_rng_seed(&rng, 11);
    idm_world *w;
    assert_int_equal(idm_world_create(&w, p, width, 60 * dg, 60 * 30), IDM_OK);
    add_lattice(w, &rng, 30, 60, 1.1, 0.5, 1.0, 0.05);
    idm_world_set_projectile(w, 0.5 * width, 30 * 1.1 * dg + 10.2 * dg, 0.0, -10.0, 20 * dg, 5 * 2520);
    return w;
}

/* Each grain's neighbours in the lists, in order, are the grains within
 * r_i + r_j + skin of it at the build positions (brute force over every
 * pair): first those that touch it there (closer than r_i + r_j), then the
 * others, each group ascending; the projectile's, those within
 * R + r_j + skin of its build position: what makes a restore's lists the
 * running world's. */
static void lists_are_those_of_the_build_positions(const idm_world *w)
{
    const idm__neighbour *nb = w->nb;
    const int n = w->n;
    double *x = malloc((size_t)n * sizeof *x), *y = malloc((size_t)n * sizeof *y);
    idm__world_reference_positions(w, x, y);
    for (int i = 0; i < n; i++) {
        const uint32_t s = (uint32_t)i / IDM__LANES, l = (uint32_t)i % IDM__LANES;
        uint32_t q = nb->slice_row[s];
        for (int touching = 1; touching >= 0; touching--)
            for (int j = 0; j < n; j++) {
                const double dx = x[i] - x[j], dy = y[i] - y[j], rs = w->r[i] + w->r[j], cut = rs + nb->skin;
                const double d2 = dx * dx + dy * dy;
                if (j == i || !(d2 < cut * cut) || (d2 < rs * rs) != touching)
                    continue;
                assert_true(q < nb->slice_row[s] + nb->deg[i]);
                assert_int_equal(nb->ell_rec[(size_t)q * IDM__LANES + l], 4 * j); /* the record offset */
                assert_true(nb->ell_rs[(size_t)q * IDM__LANES + l] == rs);
                q++;
            }
        assert_int_equal(q, nb->slice_row[s] + nb->deg[i]);
    }
    double px, py;
    idm__world_projectile_reference(w, &px, &py);
    int listed = 0;
    for (int j = 0; j < n; j++) {
        const double dx = px - x[j], dy = py - y[j], cut = w->proj.r + w->r[j] + nb->skin;
        if (!(dx * dx + dy * dy < cut * cut))
            continue;
        bool found = false;
        for (int q = 0; q < nb->proj_n; q++)
            found |= nb->proj_j[q] == (uint32_t)j;
        assert_true(found);
        listed++;
    }
    assert_int_equal(listed, nb->proj_n);
    free(x);
    free(y);
}

static void rebuilds_in_place_match_brute_force(void **state)
{
    (void)state;
    idm_params p;
    idm_world *w = still_lattice(&p);
    compare_with_brute_force(w, false);
    for (int call = 0; call < 200; call++) {
        assert_int_equal(idm_world_advance(w, call % 2 ? 13 : 7), IDM_OK);
        compare_with_brute_force(w, false);
    }
    lists_are_those_of_the_build_positions(w);
    print_message("%llu rebuilds in 2000 steps, %llu in place; projectile at vy = %.3g m/s, %d contacts\n",
                  (unsigned long long)w->rebuilds, (unsigned long long)w->rebuilds_in_place, w->proj.vy, w->proj.contacts);
    assert_true(w->proj.vy > -9.9); /* it has ploughed into the lattice */
    /* more rebuilds than one sort's worth of them, most in place */
    assert_true(w->rebuilds > IDM__SORT_EVERY + 2);
    assert_true(w->rebuilds_in_place > w->rebuilds / 2 && w->rebuilds_in_place < w->rebuilds);
    idm_world_destroy(w);
}

/* A checkpoint taken between sorts, with build positions of many ages,
 * resumes bit for bit: the same rebuilds, in place and sorted, and the same
 * state. */
static void rebuilds_in_place_resume_bitwise(void **state)
{
    (void)state;
    idm_params p;
    idm_world *a = still_lattice(&p), *b;
    assert_int_equal(idm_world_advance(a, 900), IDM_OK);
    while (a->nb->since_sort < 3)
        assert_int_equal(idm_world_advance(a, 1), IDM_OK);
    b = through_checkpoint(a, &p);
    lists_are_those_of_the_build_positions(b);
    const uint64_t rebuilds = a->rebuilds, in_place = a->rebuilds_in_place;
    assert_int_equal(b->nb->since_sort, a->nb->since_sort);
    assert_int_equal(b->rebuilds_in_place, a->rebuilds_in_place); /* the count goes through too */
    for (int round = 0; round < 60; round++) {
        assert_int_equal(idm_world_advance(a, 25), IDM_OK);
        assert_int_equal(idm_world_advance(b, 25), IDM_OK);
        assert_int_equal(a->rebuilds, b->rebuilds);
        assert_int_equal(a->rebuilds_in_place, b->rebuilds_in_place);
    }
    print_message("%llu rebuilds (%llu in place) before the checkpoint, %llu (%llu) in 1500 steps after\n",
                  (unsigned long long)rebuilds, (unsigned long long)in_place,
                  (unsigned long long)(a->rebuilds - rebuilds), (unsigned long long)(a->rebuilds_in_place - in_place));
    assert_true(a->rebuilds_in_place - in_place > 2 && b->rebuilds_in_place > 2);
    assert_true(a->rebuilds - rebuilds > a->rebuilds_in_place - in_place); /* a sort among them */
    assert_same_grains(a, b);
    assert_true(a->proj.y == b->proj.y && a->proj.vy == b->proj.vy);
    idm_world_destroy(a);
    idm_world_destroy(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(random_configuration),
        cmocka_unit_test(crowded_configuration),
        cmocka_unit_test(after_many_steps),
        cmocka_unit_test(forces_match_brute_force),
        cmocka_unit_test(forces_independent_of_threads),
        cmocka_unit_test(barely_touching_pairs_are_finite),
        cmocka_unit_test(walls_met_between_rebuilds),
        cmocka_unit_test(lone_grains_in_flight),
        cmocka_unit_test(lone_clusters_in_flight),
        cmocka_unit_test(lone_grains_resume_bitwise),
        cmocka_unit_test(lone_clusters_resume_bitwise),
        cmocka_unit_test(lone_grains_resume_when_their_speeds_cross),
        cmocka_unit_test(rebuilds_in_place_match_brute_force),
        cmocka_unit_test(rebuilds_in_place_resume_bitwise),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
