/* Writes the binary seed corpora of the fuzz harnesses (run by hand, see
 * docs/reliability.md; the output is committed under fuzz/corpus/):
 *   fuzz_bed_load/bed20.h5            a 20-grain bed made by the code (sealed)
 *   fuzz_bed_load/bed20_trunc_*.h5    the same cut short
 *   fuzz_bed_load/bed20_unsealed.h5   its HDF5 part alone (no header, as beds
 *                                     of format version 1 were)
 *   fuzz_bed_load/empty_bed.h5        a valid bed of 0 grains
 *   fuzz_checkpoint_load/ckpt20.h5    a checkpoint of an impact on it
 *   fuzz_checkpoint_load/ckpt20_trunc_*.h5
 *   fuzz_checkpoint_load/prep20.h5    a bed preparation's checkpoint (the
 *                                     20-grain bed, stopped in its hardening)
 * usage: make_corpus CORPUS_DIR */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "impactdem/bed.h"
#include "impactdem/prepare.h"
#include "run/checkpoint.h"

static bool stop_in_hardening(void *user, const idm_prepare_progress *pr)
{
    (void)user;
    return strcmp(pr->stage, "harden") != 0;
}

static void die(const char *what)
{
    fprintf(stderr, "make_corpus: %s: %s\n", what, idm_last_error());
    exit(1);
}

static long read_all(const char *path, unsigned char **out)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    *out = malloc((size_t)n);
    if (!*out || fread(*out, 1, (size_t)n, f) != (size_t)n)
        n = -1;
    fclose(f);
    return n;
}

/* Copies of `path` cut at a few lengths. */
static void truncations(const char *path, const char *stem)
{
    unsigned char *bytes;
    long n = read_all(path, &bytes);
    if (n < 0)
        die(path);
    const long cuts[] = {96, 800, n / 2, n - 1};
    for (int k = 0; k < 4; k++) {
        char out[4096];
        snprintf(out, sizeof out, "%s_trunc_%ld.h5", stem, cuts[k]);
        FILE *f = fopen(out, "wb");
        if (!f || fwrite(bytes, 1, (size_t)cuts[k], f) != (size_t)cuts[k] || fclose(f) != 0)
            die(out);
    }
    free(bytes);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: make_corpus CORPUS_DIR\n");
        return 2;
    }
    char path[4096], stem[4096];
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = 1;
    idm_bed bed;
    if (idm_bed_prepare(&p, 0.008, 20, &bed, NULL, NULL) != IDM_OK)
        die("prepare");
    snprintf(stem, sizeof stem, "%s/fuzz_bed_load/bed20", argv[1]);
    snprintf(path, sizeof path, "%s.h5", stem);
    if (idm_bed_save(&bed, path) != IDM_OK)
        die("save");
    truncations(path, stem);
    {
        unsigned char *bytes;
        long n = read_all(path, &bytes);
        snprintf(path, sizeof path, "%s_unsealed.h5", stem);
        FILE *f = fopen(path, "wb");
        if (n < 512 || !f || fwrite(bytes + 512, 1, (size_t)(n - 512), f) != (size_t)(n - 512) || fclose(f) != 0)
            die(path);
        free(bytes);
    }

    idm_bed empty;
    if (idm_bed_alloc(&empty, 0) != IDM_OK)
        die("alloc");
    empty.width = 0.004;
    empty.params = p;
    snprintf(empty.prov.program_version, sizeof empty.prov.program_version, "corpus");
    snprintf(path, sizeof path, "%s/fuzz_bed_load/empty_bed.h5", argv[1]);
    if (idm_bed_save(&empty, path) != IDM_OK)
        die("save empty");
    idm_bed_free(&empty);

    /* a checkpoint a few hundred steps into an impact on that bed */
    idm_world *w;
    if (idm_bed_to_world(&bed, &p, &w) != IDM_OK)
        die("world");
    double top = 0;
    for (int i = 0; i < bed.n; i++)
        if (bed.y[i] + bed.r[i] > top)
            top = bed.y[i] + bed.r[i];
    idm_world_set_projectile(w, 0.5 * bed.width, top + 1.6e-3, 0.0, -0.5, 3e-3, p.material.grain_density);
    if (idm_world_advance(w, 300) != IDM_OK)
        die("advance");
    idm__run_state s;
    memset(&s, 0, sizeof s);
    s.contact_started = idm_world_get_state(w).proj.contacts > 0;
    s.surface_y = bed.props.surface_y;
    s.x0 = 0.5 * bed.width;
    s.z_max = 1e-5;
    s.series_bytes = 120;
    s.rows = 2;
    s.next_snapshot = 1e-3;
    s.wall_before = 0.5;
    snprintf(stem, sizeof stem, "%s/fuzz_checkpoint_load/ckpt20", argv[1]);
    snprintf(path, sizeof path, "%s.h5", stem);
    if (idm__checkpoint_save(path, w, &s) != IDM_OK)
        die("checkpoint");
    truncations(path, stem);
    idm_world_destroy(w);
    idm_bed_free(&bed);

    /* the same bed's preparation, stopped in its hardening stage */
    snprintf(path, sizeof path, "%s/fuzz_checkpoint_load/prep20.h5", argv[1]);
    remove(path);
    idm_status st = idm_bed_prepare_resumable(&p, 0.008, 20, path, &bed, stop_in_hardening, NULL);
    if (st != IDM_ERR_INTERRUPTED)
        die("the preparation's checkpoint");
    return 0;
}
