/* Bed preparation: a 2000-grain bed comes out with the paper's packing
 * (phi ~ 0.83: asserted in 0.80-0.86), a flat free surface (frictionless
 * grains have no angle of repose: roughness under one d_g) and at rest by
 * the documented criterion; the same seed gives the same bed bit for bit. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "impactdem/prepare.h"
#include "impactdem/world.h"
#include "run/checkpoint.h"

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

/* The contact forces on every grain of a bed, its weight added, against
 * its weight: 0 for a packing in equilibrium (the mean over the grains) */
static double force_imbalance(const idm_bed *bed, bool with_history)
{
    idm_bed b = *bed;
    if (!with_history)
        b.n_contacts = 0;
    idm_params p = bed->params;
    p.integration.threads = 1;
    idm_world *w;
    assert_int_equal(idm_bed_to_world(&b, &p, &w), IDM_OK);
    assert_int_equal(idm_world_compute_forces(w), IDM_OK);
    const idm_world_state ws = idm_world_get_state(w);
    double off = 0.0, weight = 0.0;
    for (int i = 0; i < ws.n; i++) {
        const double mg = p.integration.gravity / ws.inv_m[i];
        off += hypot(ws.fx[i], ws.fy[i] - mg);
        weight += mg;
    }
    idm_world_destroy(w);
    return off / weight;
}

/* With friction (mu = 0.5) the rain of a frictionless bed settles looser
 * (a higher surface) with fewer contacts, toward the isostatic count of
 * frictional discs, 3, from the frictionless 4; the bed keeps each grain's
 * spin and the history of every touching contact (each grain pair twice),
 * and is in equilibrium with that history (Newton: the forces balance the
 * weights, here to 0.1 %), not without it (off by more than the weights).
 * Both beds are brought to a quieter rest than the default's (grains below
 * 3e-5 m/s): at 5e-3 m/s a bed still rings with amplitudes of its overlaps,
 * and its inertial forces are a fifth of the weights. */
static void frictional_bed_keeps_its_history(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = 1;
    p.bed.seed = 2;
    p.bed.rest_speed = 3e-5;
    idm_bed plain, rough;
    assert_int_equal(idm_bed_prepare(&p, 0.02, 250, &plain, NULL, NULL), IDM_OK);
    p.friction.mu = 0.5;
    assert_int_equal(idm_bed_prepare(&p, 0.02, 250, &rough, NULL, NULL), IDM_OK);
    print_message("surface %.5g m and coordination %.3f without friction, %.5g m and %.3f at mu = 0.5\n",
                  plain.props.surface_y, plain.props.coordination, rough.props.surface_y, rough.props.coordination);
    assert_null(plain.omega);
    assert_non_null(rough.omega);
    assert_true(rough.props.surface_y > plain.props.surface_y + 0.2 * p.material.grain_diameter);
    assert_true(rough.props.coordination < plain.props.coordination - 0.3);
    assert_true(plain.props.coordination < 4.0 && rough.props.coordination < 3.5);
    size_t pairs = 0;
    for (size_t k = 0; k < rough.n_contacts; k++)
        pairs += rough.contacts[IDM_CONTACT_RECORD * k] == 0;
    assert_int_equal(pairs, (size_t)lround(rough.props.coordination * rough.n));
    const double kept = force_imbalance(&rough, true), lost = force_imbalance(&rough, false);
    print_message("forces off balance by %.3g of the weights with the history, %.3g without\n", kept, lost);
    assert_true(kept < 0.01);
    assert_true(lost > 0.5);
    idm_bed_free(&plain);
    idm_bed_free(&rough);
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

/* ---- resumable preparation: a bed stopped and resumed any number of
 * times, in any stage, or resumed from a periodic checkpoint (as after a
 * kill), is bitwise the bed of a preparation never stopped. */

static void assert_same_bed(const idm_bed *a, const idm_bed *b)
{
    assert_int_equal(a->n, b->n);
    const size_t bytes = (size_t)a->n * sizeof(double);
    assert_memory_equal(a->x, b->x, bytes);
    assert_memory_equal(a->y, b->y, bytes);
    assert_memory_equal(a->vx, b->vx, bytes);
    assert_memory_equal(a->vy, b->vy, bytes);
    assert_memory_equal(a->r, b->r, bytes);
    assert_memory_equal(a->id, b->id, (size_t)a->n * sizeof *a->id);
    assert_true(a->prov.steps == b->prov.steps);
    assert_true(a->prov.sim_time == b->prov.sim_time);
    assert_string_equal(a->prov.protocol, b->prov.protocol);
}

static int stage_index(const char *stage)
{
    /* a stage's name, or a message that goes on after it */
    return strncmp(stage, "sediment", 8) == 0 ? 0 : strncmp(stage, "harden", 6) == 0 ? 1 : 2;
}

typedef struct stopper {
    int calls;          /* reports in this invocation              */
    int every;          /* stop after this many reports            */
    bool stopped_in[3]; /* stages already interrupted at least once */
} stopper;

/* Stops at the first report of a stage not yet interrupted, else every
 * `every` reports; keeps asking once it has asked. */
static bool stop_often(void *user, const idm_prepare_progress *pr)
{
    stopper *s = user;
    ++s->calls;
    return s->stopped_in[stage_index(pr->stage)] && s->calls < s->every;
}

static char *temp_dir(void)
{
    static char dir[64];
    snprintf(dir, sizeof dir, "/tmp/idm_prep_XXXXXX");
    assert_non_null(mkdtemp(dir));
    return dir;
}

static void stopped_and_resumed_is_the_same_bed(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.bed.seed = 9;
    idm_bed ref, bed;
    assert_int_equal(idm_bed_prepare(&p, 0.02, 250, &ref, NULL, NULL), IDM_OK);
    char path[128];
    snprintf(path, sizeof path, "%s/bed.prep.h5", temp_dir());
    stopper s = {0, 7, {false, false, false}};
    int interruptions = 0;
    idm_status st;
    while ((st = idm_bed_prepare_resumable(&p, 0.02, 250, path, &bed, stop_often, &s)) == IDM_ERR_INTERRUPTED) {
        const char *msg = idm_last_error();
        assert_non_null(strstr(msg, "checkpoint is saved"));
        const char *stage = strstr(msg, "in its ");
        assert_non_null(stage);
        s.stopped_in[stage_index(stage + strlen("in its "))] = true;
        assert_int_equal(access(path, R_OK), 0);
        s.calls = 0;
        assert_true(++interruptions < 1000);
    }
    assert_int_equal(st, IDM_OK);
    print_message("%d interruptions (sediment %d, harden %d, relax %d)\n", interruptions, s.stopped_in[0], s.stopped_in[1], s.stopped_in[2]);
    assert_true(s.stopped_in[0] && s.stopped_in[1] && s.stopped_in[2]);
    assert_true(interruptions > 3);
    assert_same_bed(&ref, &bed);
    assert_true(bed.prov.wall_seconds > 0);
    /* the checkpoint is the caller's to remove, once the bed is saved */
    assert_int_equal(access(path, R_OK), 0);
    remove(path);
    idm_bed_free(&bed);
    idm_bed_free(&ref);
}

typedef struct copier {
    int calls, at;
    const char *from, *to;
} copier;

/* At report `at`, copies the periodic checkpoint (the one of the chunk
 * before): the state a kill would leave. */
static bool copy_checkpoint(void *user, const idm_prepare_progress *pr)
{
    (void)pr;
    copier *c = user;
    if (++c->calls == c->at) {
        FILE *in = fopen(c->from, "rb"), *out = fopen(c->to, "wb");
        assert_non_null(in);
        assert_non_null(out);
        char buf[65536];
        size_t n;
        while ((n = fread(buf, 1, sizeof buf, in)) > 0)
            assert_int_equal(fwrite(buf, 1, n, out), n);
        fclose(in);
        assert_int_equal(fclose(out), 0);
    }
    return true;
}

static void resumed_from_a_periodic_checkpoint_is_the_same_bed(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.bed.seed = 9;
    p.impact.checkpoint_minutes = 1e-9; /* a checkpoint after every chunk */
    idm_bed ref, bed;
    assert_int_equal(idm_bed_prepare(&p, 0.02, 250, &ref, NULL, NULL), IDM_OK);
    const char *dir = temp_dir();
    char path[128], kept[128];
    snprintf(path, sizeof path, "%s/bed.prep.h5", dir);
    snprintf(kept, sizeof kept, "%s/kept.prep.h5", dir);
    copier c = {0, 60, path, kept}; /* report 60: in the hardening (sedimentation ~58 chunks) */
    assert_int_equal(idm_bed_prepare_resumable(&p, 0.02, 250, path, &bed, copy_checkpoint, &c), IDM_OK);
    assert_same_bed(&ref, &bed);
    idm_bed_free(&bed);
    assert_true(c.calls > c.at);
    assert_int_equal(idm_bed_prepare_resumable(&p, 0.02, 250, kept, &bed, NULL, NULL), IDM_OK);
    assert_same_bed(&ref, &bed);
    idm_bed_free(&bed);
    idm_bed_free(&ref);
    remove(path);
    remove(kept);
}

static bool stop_at_once(void *user, const idm_prepare_progress *pr)
{
    (void)user;
    (void)pr;
    return false;
}

/* A checkpoint of another preparation, a corrupt one, or one read as an
 * impact run's are refused with the reason named. */
static void foreign_checkpoints_are_refused(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.bed.seed = 9;
    char path[128];
    snprintf(path, sizeof path, "%s/bed.prep.h5", temp_dir());
    idm_bed bed;
    assert_int_equal(idm_bed_prepare_resumable(&p, 0.02, 250, path, &bed, stop_at_once, NULL), IDM_ERR_INTERRUPTED);
    idm_params other = p;
    other.bed.seed = 10;
    assert_int_equal(idm_bed_prepare_resumable(&other, 0.02, 250, path, &bed, NULL, NULL), IDM_ERR_CONFIG);
    assert_non_null(strstr(idm_last_error(), "bed.seed = 9"));
    assert_non_null(strstr(idm_last_error(), "remove it"));
    assert_int_equal(idm_bed_prepare_resumable(&p, 0.02, 251, path, &bed, NULL, NULL), IDM_ERR_CONFIG);
    assert_non_null(strstr(idm_last_error(), "grains = 250"));
    assert_int_equal(idm_bed_prepare_resumable(&p, 0.021, 250, path, &bed, NULL, NULL), IDM_ERR_CONFIG);
    assert_non_null(strstr(idm_last_error(), "width"));
    /* the thread count is not part of what is prepared */
    other = p;
    other.integration.threads = 2;
    assert_int_equal(idm_bed_prepare_resumable(&other, 0.02, 250, path, &bed, stop_at_once, NULL),
                     IDM_ERR_INTERRUPTED);
    idm_world *w = NULL;
    idm__run_state rs;
    assert_int_equal(idm__checkpoint_load(path, &p, &w, &rs), IDM_ERR_FORMAT);
    assert_non_null(strstr(idm_last_error(), "bed preparation"));
    assert_null(w);
    /* one flipped byte in the middle */
    FILE *f = fopen(path, "r+b");
    assert_non_null(f);
    assert_int_equal(fseek(f, 0, SEEK_END), 0);
    long size = ftell(f);
    assert_int_equal(fseek(f, size / 2, SEEK_SET), 0);
    int c = fgetc(f);
    assert_int_equal(fseek(f, size / 2, SEEK_SET), 0);
    fputc(c ^ 0x10, f);
    assert_int_equal(fclose(f), 0);
    assert_int_equal(idm_bed_prepare_resumable(&p, 0.02, 250, path, &bed, NULL, NULL), IDM_ERR_FORMAT);
    assert_non_null(strstr(idm_last_error(), path));
    assert_int_equal(bed.n, 0);
    remove(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(two_thousand_grains),
        cmocka_unit_test(frictional_bed_keeps_its_history),
        cmocka_unit_test(same_seed_same_bed),
        cmocka_unit_test(callback_stops_the_preparation),
        cmocka_unit_test(stopped_and_resumed_is_the_same_bed),
        cmocka_unit_test(resumed_from_a_periodic_checkpoint_is_the_same_bed),
        cmocka_unit_test(foreign_checkpoints_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
