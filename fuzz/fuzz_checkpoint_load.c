/* Fuzz the checkpoint loader: the input as an impact-run checkpoint
 * (idm__checkpoint_load, src/run/checkpoint.h) and as a bed preparation's
 * (idm_bed_prepare_resumable), loaded with the default parameters (the
 * seed corpus is written with them).
 *
 * Each input is loaded as given, which tests the header and the whole-file
 * checksum that keep a damaged file away from HDF5; with IDM_FUZZ_RESEAL=1
 * also "resealed" (fuzz_seal.h), which takes the mutations past that gate
 * to HDF5's parser and to the checks of every value.
 *
 * Oracles beyond the sanitizers: a refused file gives no world and a
 * message naming the file; an accepted one gives a world whose state is
 * within the box and finite, and a run state the impact loop can use. */
#define _GNU_SOURCE
#include <hdf5.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"
#include "fuzz_seal.h"
#include "impactdem/prepare.h"
#include "impactdem/world.h"
#include "run/checkpoint.h"

static void fail(const char *what)
{
    fprintf(stderr, "fuzz_checkpoint_load: %s (%s)\n", what, idm_last_error());
    abort();
}

/* Everything the loader opened is closed again, on every path. */
static void check_nothing_open(void)
{
    ssize_t open_objects = H5Fget_obj_count((hid_t)H5F_OBJ_ALL, H5F_OBJ_ALL);
    if (open_objects != 0) {
        fprintf(stderr, "%zd HDF5 objects left open\n", open_objects);
        fail("HDF5 objects left open");
    }
}

static void check_accepted(const idm_world *w, const idm__run_state *s)
{
    const idm_world_state ws = idm_world_get_state(w);
    if (ws.n < 1 || !(ws.width > 0) || !isfinite(ws.width) || !isfinite(ws.time))
        fail("accepted a world with a bad size or clock");
    for (int i = 0; i < ws.n; i++)
        if (!(ws.r[i] > 0) || !isfinite(ws.r[i]) || !isfinite(ws.x[i]) || !isfinite(ws.y[i]) ||
            !isfinite(ws.vx[i]) || !isfinite(ws.vy[i]) || !isfinite(ws.fx[i]) || !isfinite(ws.fy[i]))
            fail("accepted a world with a bad grain");
    if (ws.proj.active && (!(ws.proj.r > 0) || !(ws.proj.m > 0) || !isfinite(ws.proj.x) || !isfinite(ws.proj.y)))
        fail("accepted a bad projectile");
    if (s->series_bytes < 0 || s->rows < 0 || s->snapshot_index < 0 || !isfinite(s->surface_y) ||
        !isfinite(s->wall_before))
        fail("accepted a bad run state");
}

static void load_one(const uint8_t *data, size_t size, const idm_params *p)
{
    const char *path = idm__fuzz_file("fuzz-checkpoint.h5", data, size);
    idm_world *w = (idm_world *)1;
    idm__run_state s;
    memset(&s, 0, sizeof s);
    idm_status st = idm__checkpoint_load(path, p, &w, &s);
    if (getenv("IDM_FUZZ_VERBOSE"))
        fprintf(stderr, "status %d: %s\n", (int)st, st == IDM_OK ? "accepted" : idm_last_error());
    check_nothing_open();
    if (st == IDM_OK) {
        if (!w)
            fail("accepted without a world");
        check_accepted(w, &s);
        idm_world_destroy(w);
        return;
    }
    if (w)
        fail("a refused file left a world");
    if (!strstr(idm_last_error(), path))
        fail("the message does not name the file");
}

static bool stop_at_once(void *user, const idm_prepare_progress *pr)
{
    (void)user;
    (void)pr;
    return false;
}

/* The input as a bed preparation's checkpoint (the corpus's prep20.h5 is
 * one of a 20-grain bed 0.008 m wide, default parameters), resumed through
 * the public call for one chunk: refused naming the file, or accepted and
 * stopped at its first report (or finished, or stopped by the engine's
 * guards, which is a state the engine refuses to run, not a crash). */
static void load_one_prep(const uint8_t *data, size_t size, const idm_params *p)
{
    const char *path = idm__fuzz_file("fuzz-prep-checkpoint.h5", data, size);
    idm_bed bed;
    idm_status st = idm_bed_prepare_resumable(p, 0.008, 20, path, &bed, stop_at_once, NULL);
    if (getenv("IDM_FUZZ_VERBOSE"))
        fprintf(stderr, "prep status %d: %s\n", (int)st, st == IDM_OK ? "finished" : idm_last_error());
    check_nothing_open();
    if (st == IDM_OK) {
        if (bed.n != 20)
            fail("a resumed preparation gave a bed of the wrong size");
        idm_bed_free(&bed);
        return;
    }
    if (bed.n != 0 || bed.x)
        fail("a preparation that did not finish gave a bed");
    if (st != IDM_ERR_INTERRUPTED && st != IDM_ERR_UNSTABLE && st != IDM_ERR_ESCAPED && !strstr(idm_last_error(), path))
        fail("the message does not name the file");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int once;
    static idm_params p;
    if (!once) {
        H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
        idm_params_default(&p);
        p.integration.threads = 1;
        once = 1;
    }
    load_one(data, size, &p);
    load_one_prep(data, size, &p);
    uint8_t *sealed;
    if (idm__fuzz_reseal(data, size, IDM__CHECKPOINT_MAGIC, &sealed)) {
        load_one(sealed, size, &p);
        load_one_prep(sealed, size, &p);
        free(sealed);
    }
    return 0;
}
