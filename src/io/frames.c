/* The frames file of a run (include/impactdem/movie.h, docs/movie.md).
 *
 * A log, appended one frame at a time as the run goes, like series.csv: a
 * header (the grains' radii, the box, the run), then one record per frame.
 * A record is written whole and flushed; a run killed while writing leaves
 * a partial last record, which readers leave out and a resumed run cuts
 * off. Every header and record carries an FNV-1a 64 checksum.
 *
 * Why not HDF5: an HDF5 1.10 file open for writing when the process is
 * killed can be left unreadable, and the project builds its HDF5 files in
 * memory and renames them whole (docs/bed-format.md), which a file that
 * grows over hours cannot do. Why this encoding: a PNG frame of a 2000-grain
 * bed at 1000 px is about 0.6 MB; here a grain costs 8 bytes before
 * compression, and a grain at rest far less after it (its position change
 * is zero, a run of zero bytes).
 *
 * Record payload, before deflate: four arrays of n 16-bit values in id
 * order, each as a plane of low bytes then a plane of high bytes: the
 * change of the quantised x and y since the frame before (mod 2^16), the
 * speed and the contact pressure as bfloat16; in format version 2 (a
 * frictional run) a fifth, the spin as bfloat16. A frictionless run's
 * frames stay version 1, which earlier readers read.
 */
#include "impactdem/movie.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "core/fail.h"
#include "io/io_internal.h"

#define MAGIC "IMPACTDEM-FRAMES"            /* 16 bytes, no terminator */
#define RECORD_MAGIC 0x464d4449u            /* "IDMF" in little-endian bytes */
enum {
    MAGIC_BYTES = 16,
    LABEL_BYTES = 160,
    HEADER_FIXED = 88 + LABEL_BYTES,        /* then r[n] as float32, then the checksum */
    RECORD_HEAD = 56,                       /* then the payload, then the checksum */
    OUT_OF_VIEW = 65535,                    /* quantised y of a grain above the stored range */
    Q_MAX = 65534
};

/* ------------------------------------------------------------ byte order */

static void put_u32(unsigned char *p, uint32_t v)
{
    for (int b = 0; b < 4; b++)
        p[b] = (unsigned char)(v >> (8 * b));
}

static void put_u64(unsigned char *p, uint64_t v)
{
    for (int b = 0; b < 8; b++)
        p[b] = (unsigned char)(v >> (8 * b));
}

static void put_f64(unsigned char *p, double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    put_u64(p, u);
}

static uint32_t get_u32(const unsigned char *p)
{
    uint32_t v = 0;
    for (int b = 3; b >= 0; b--)
        v = (v << 8) | p[b];
    return v;
}

static uint64_t get_u64(const unsigned char *p)
{
    uint64_t v = 0;
    for (int b = 7; b >= 0; b--)
        v = (v << 8) | p[b];
    return v;
}

static double get_f64(const unsigned char *p)
{
    uint64_t u = get_u64(p);
    double v;
    memcpy(&v, &u, sizeof v);
    return v;
}

/* bfloat16: the high half of a float32, rounded to nearest even */
static uint16_t to_bf16(double v)
{
    float f = (float)v;
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    if ((u & 0x7f800000u) == 0x7f800000u) /* inf, NaN: keep, never round into them */
        return (uint16_t)(u >> 16);
    u += 0x7fffu + ((u >> 16) & 1u);
    return (uint16_t)(u >> 16);
}

static double from_bf16(uint16_t h)
{
    uint32_t u = (uint32_t)h << 16;
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static float radius_f32(double r)
{
    return (float)r;
}

/* The mean of the stored radii: the scale of the spin's colour range */
static double mean_radius(const float *r, int n)
{
    double sum = 0;
    for (int i = 0; i < n; i++)
        sum += r[i];
    return n > 0 ? sum / n : 0.0;
}

/* ------------------------------------------------------------ shared parts */

/* Decoded frame arrays (id order) and the texts of a picture. */
typedef struct decoded_arrays {
    double *x, *y, *r, *speed, *pressure, *spin;
    char overlay[160];
} decoded_arrays;

typedef struct coder {
    int n;
    int planes;                /* 16-bit values a grain: 4, or 5 with the spin */
    double quantum;            /* m per unit of the quantised positions */
    uint16_t *qx, *qy;         /* quantised positions of the last frame */
    unsigned char *raw;        /* 2 planes n bytes */
    unsigned char *z;          /* deflated payload */
    uLong zcap;
    decoded_arrays d;
} coder;

static void coder_free(coder *c)
{
    free(c->qx);
    free(c->qy);
    free(c->raw);
    free(c->z);
    free(c->d.x);
    free(c->d.y);
    free(c->d.r);
    free(c->d.speed);
    free(c->d.pressure);
    free(c->d.spin);
    memset(c, 0, sizeof *c);
}

static size_t raw_bytes(const coder *c)
{
    return 2 * (size_t)c->planes * (size_t)c->n;
}

static idm_status coder_init(coder *c, int n, double quantum, bool spins)
{
    memset(c, 0, sizeof *c);
    c->n = n;
    c->planes = spins ? 5 : 4;
    c->quantum = quantum;
    size_t m = n > 0 ? (size_t)n : 1;
    c->zcap = compressBound((uLong)(2 * (size_t)c->planes * m));
    c->qx = calloc(m, sizeof *c->qx);
    c->qy = calloc(m, sizeof *c->qy);
    c->raw = calloc(2 * (size_t)c->planes, m);
    c->z = malloc(c->zcap);
    c->d.x = calloc(m, sizeof(double));
    c->d.y = calloc(m, sizeof(double));
    c->d.r = calloc(m, sizeof(double));
    c->d.speed = calloc(m, sizeof(double));
    c->d.pressure = calloc(m, sizeof(double));
    c->d.spin = spins ? calloc(m, sizeof(double)) : NULL;
    if (!c->qx || !c->qy || !c->raw || !c->z || !c->d.x || !c->d.y || !c->d.r || !c->d.speed || !c->d.pressure ||
        (spins && !c->d.spin)) {
        coder_free(c);
        return idm_fail(IDM_ERR_MEMORY, "out of memory for the frames of %d grains", n);
    }
    return IDM_OK;
}

/* 16-bit value i of plane pair k of the raw payload */
static void raw_put(unsigned char *raw, int n, int k, int i, uint16_t v)
{
    raw[(size_t)k * 2 * n + i] = (unsigned char)(v & 0xffu);
    raw[(size_t)k * 2 * n + n + i] = (unsigned char)(v >> 8);
}

static uint16_t raw_get(const unsigned char *raw, int n, int k, int i)
{
    return (uint16_t)(raw[(size_t)k * 2 * n + i] | (raw[(size_t)k * 2 * n + n + i] << 8));
}

static uint16_t quantise(double v, double quantum)
{
    double q = floor(v / quantum + 0.5);
    if (!(q >= 0))
        return 0;
    return q > Q_MAX ? OUT_OF_VIEW : (uint16_t)q;
}

/* The decoded arrays of the frame whose raw payload (deltas applied to
 * qx, qy already) is in c->raw. */
static void decode_arrays(coder *c)
{
    for (int i = 0; i < c->n; i++) {
        c->d.x[i] = c->qx[i] * c->quantum;
        c->d.y[i] = c->qy[i] == OUT_OF_VIEW ? INFINITY : c->qy[i] * c->quantum;
        c->d.speed[i] = from_bf16(raw_get(c->raw, c->n, 2, i));
        c->d.pressure[i] = from_bf16(raw_get(c->raw, c->n, 3, i));
        if (c->d.spin)
            c->d.spin[i] = from_bf16(raw_get(c->raw, c->n, 4, i));
    }
}

static void format_overlay(char *out, size_t size, const idm_frame_stamp *s)
{
    snprintf(out, size, "t = %.1f ms    z = %.1f mm    v = %.3f m/s", 1e3 * s->t, 1e3 * s->z, s->v);
}

static void fill_frame(const coder *c, const idm_frames_info *info, bool has_proj, double px, double py,
                       idm_frame *f)
{
    memset(f, 0, sizeof *f);
    f->n = c->n;
    f->x = c->d.x;
    f->y = c->d.y;
    f->r = c->d.r;
    f->speed = c->d.speed;
    f->pressure = c->d.pressure;
    f->spin = c->d.spin;
    f->width = info->width;
    f->view_height = info->view_height;
    f->has_projectile = has_proj && info->projectile_radius > 0;
    f->px = px;
    f->py = py;
    f->pr = info->projectile_radius;
    f->label = info->label;
    f->overlay = c->d.overlay;
}

static double quantum_of(const idm_frames_info *info)
{
    return 1.25 * fmax(info->width, info->view_height) / Q_MAX;
}

static idm_status check_info(const idm_frames_info *info, const char *path)
{
    if (info->n < 0 || !(isfinite(info->width) && info->width > 0) ||
        !(isfinite(info->view_height) && info->view_height > 0) || !(info->projectile_radius >= 0) ||
        !isfinite(info->projectile_radius) || !isfinite(info->v_i) || !isfinite(info->pressure_ref) ||
        !isfinite(info->interval))
        return idm_fail(IDM_ERR_ARGUMENT,
                        "cannot write frames '%s': n = %d, width %g m, view height %g m, projectile radius %g m "
                        "must be a box and a view", path, info->n, info->width, info->view_height,
                        info->projectile_radius);
    return IDM_OK;
}

/* Header bytes of `info` and radii r (id order), checksum included. */
static unsigned char *header_bytes(const idm_frames_info *info, const float *r, size_t *size)
{
    const size_t n = (size_t)info->n, bytes = HEADER_FIXED + 4 * n + 8;
    unsigned char *h = calloc(1, bytes);
    if (!h)
        return NULL;
    memcpy(h, MAGIC, MAGIC_BYTES);
    put_u32(h + 16, info->spins ? 2u : 1u);
    put_u32(h + 20, (uint32_t)info->n);
    put_f64(h + 24, info->width);
    put_f64(h + 32, info->view_height);
    put_f64(h + 40, info->projectile_radius);
    put_f64(h + 48, info->v_i);
    put_f64(h + 56, info->pressure_ref);
    put_f64(h + 64, info->interval);
    put_f64(h + 72, quantum_of(info));
    /* 80..87 zero: reserved */
    snprintf((char *)h + 88, LABEL_BYTES, "%s", info->label);
    for (size_t i = 0; i < n; i++) {
        uint32_t u;
        memcpy(&u, &r[i], sizeof u);
        put_u32(h + HEADER_FIXED + 4 * i, u);
    }
    put_u64(h + bytes - 8, idm__fnv1a64_bytes(IDM__FNV_OFFSET, h, bytes - 8));
    *size = bytes;
    return h;
}

/* Read and check the header of an open frames file: info, the quantum and
 * the radii (malloc'd, id order, float32 as stored). */
static idm_status read_header(FILE *f, const char *path, idm_frames_info *info, double *quantum, float **radii)
{
    unsigned char fixed[HEADER_FIXED];
    *radii = NULL;
    if (fread(fixed, 1, sizeof fixed, f) != sizeof fixed || memcmp(fixed, MAGIC, MAGIC_BYTES) != 0)
        return idm_fail(IDM_ERR_FORMAT, "'%s' is not an impactdem frames file (no %s header)", path, MAGIC);
    uint32_t version = get_u32(fixed + 16);
    if (version < 1 || version > IDM_FRAMES_FORMAT_VERSION)
        return idm_fail(IDM_ERR_FORMAT, "'%s' is a frames file of format version %u; this program reads versions 1 "
                        "to %d", path, version, IDM_FRAMES_FORMAT_VERSION);
    uint32_t n = get_u32(fixed + 20);
    if (n > (uint32_t)INT_MAX / 8)
        return idm_fail(IDM_ERR_FORMAT, "'%s': %u grains is not a frames file's count", path, n);
    struct stat sb;
    if (fstat(fileno(f), &sb) != 0 || (uint64_t)sb.st_size < (uint64_t)HEADER_FIXED + 4ull * n + 8)
        return idm_fail(IDM_ERR_FORMAT, "'%s' ends inside its header (%u grains)", path, n);
    size_t bytes = HEADER_FIXED + 4 * (size_t)n + 8;
    unsigned char *h = malloc(bytes);
    float *r = malloc((n ? n : 1) * sizeof *r);
    if (!h || !r) {
        free(h);
        free(r);
        return idm_fail(IDM_ERR_MEMORY, "out of memory reading '%s'", path);
    }
    memcpy(h, fixed, sizeof fixed);
    if (fread(h + HEADER_FIXED, 1, bytes - HEADER_FIXED, f) != bytes - HEADER_FIXED ||
        get_u64(h + bytes - 8) != idm__fnv1a64_bytes(IDM__FNV_OFFSET, h, bytes - 8)) {
        free(h);
        free(r);
        return idm_fail(IDM_ERR_FORMAT, "'%s': the header's checksum does not match: a corrupt frames file", path);
    }
    memset(info, 0, sizeof *info);
    info->n = (int)n;
    info->width = get_f64(h + 24);
    info->view_height = get_f64(h + 32);
    info->projectile_radius = get_f64(h + 40);
    info->v_i = get_f64(h + 48);
    info->pressure_ref = get_f64(h + 56);
    info->interval = get_f64(h + 64);
    *quantum = get_f64(h + 72);
    memcpy(info->label, h + 88, LABEL_BYTES);
    info->label[LABEL_BYTES - 1] = '\0';
    info->spins = version == 2;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t u = get_u32(h + HEADER_FIXED + 4 * (size_t)i);
        memcpy(&r[i], &u, sizeof u);
    }
    info->grain_radius = mean_radius(r, (int)n);
    free(h);
    if (check_info(info, path) != IDM_OK || !(*quantum > 0) || !isfinite(*quantum)) {
        free(r);
        return idm_fail(IDM_ERR_FORMAT, "'%s': the header holds no valid box and view", path);
    }
    for (uint32_t i = 0; i < n; i++)
        if (!(r[i] > 0) || !isfinite(r[i])) {
            const double bad = r[i];
            free(r);
            return idm_fail(IDM_ERR_FORMAT, "'%s': grain %u has radius %g", path, i, bad);
        }
    *radii = r;
    return IDM_OK;
}

typedef struct record_head {
    uint32_t payload;
    bool has_proj;
    double px, py;
    idm_frame_stamp stamp;
} record_head;

static int read_error(const char *path)
{
    idm_fail(IDM_ERR_IO, "cannot read '%s': %s", path, strerror(errno));
    return -2;
}

/* Read record `index` at the current position into c->raw, applying its
 * position changes to c->qx, c->qy. 1: read; 0: the file ends before the
 * record is whole (a partial last record); -1: a corrupt record, -2: a
 * read error (both reported). */
static int read_record(FILE *f, const char *path, coder *c, int64_t index, record_head *rh)
{
    unsigned char head[RECORD_HEAD];
    size_t got = fread(head, 1, sizeof head, f);
    if (got < sizeof head)
        return ferror(f) ? read_error(path) : 0;
    if (get_u32(head) != RECORD_MAGIC || get_u32(head + 4) != (uint32_t)index) {
        idm_fail(IDM_ERR_FORMAT, "'%s': frame %lld does not start where the one before ends: a corrupt frames file",
                 path, (long long)index);
        return -1;
    }
    rh->payload = get_u32(head + 8);
    rh->has_proj = get_u32(head + 12) != 0;
    rh->stamp.t = get_f64(head + 16);
    rh->stamp.z = get_f64(head + 24);
    rh->stamp.v = get_f64(head + 32);
    rh->px = get_f64(head + 40);
    rh->py = get_f64(head + 48);
    if (rh->payload > c->zcap) {
        idm_fail(IDM_ERR_FORMAT, "'%s': frame %lld claims %u bytes, more than %d grains can take", path,
                 (long long)index, rh->payload, c->n);
        return -1;
    }
    unsigned char sum[8];
    if (fread(c->z, 1, rh->payload, f) != rh->payload || fread(sum, 1, 8, f) != 8)
        return ferror(f) ? read_error(path) : 0;
    uint64_t h = idm__fnv1a64_bytes(IDM__FNV_OFFSET, head, sizeof head);
    h = idm__fnv1a64_bytes(h, c->z, rh->payload);
    if (h != get_u64(sum)) {
        idm_fail(IDM_ERR_FORMAT, "'%s': the checksum of frame %lld does not match: a corrupt frames file", path,
                 (long long)index);
        return -1;
    }
    uLongf raw_len = (uLongf)raw_bytes(c);
    if (uncompress(c->raw, &raw_len, c->z, rh->payload) != Z_OK || raw_len != (uLongf)raw_bytes(c)) {
        idm_fail(IDM_ERR_FORMAT, "'%s': frame %lld does not inflate to %d grains", path, (long long)index, c->n);
        return -1;
    }
    for (int i = 0; i < c->n; i++) {
        c->qx[i] = (uint16_t)(c->qx[i] + raw_get(c->raw, c->n, 0, i));
        c->qy[i] = (uint16_t)(c->qy[i] + raw_get(c->raw, c->n, 1, i));
    }
    return 1;
}

/* ------------------------------------------------------------------ writer */

struct idm_frames_writer {
    FILE *f;
    char path[PATH_MAX];
    idm_frames_info info;
    coder c;
    double *pressure;          /* array order, for idm_world_contact_pressure */
    int64_t written;
};

static void writer_free(idm_frames_writer *fw)
{
    if (fw->f)
        fclose(fw->f);
    coder_free(&fw->c);
    free(fw->pressure);
    free(fw);
}

/* The world's radii in id order, as stored; refuses ids that are not 0..n-1. */
static idm_status world_radii(const idm_world *w, const char *path, float **out)
{
    const idm_world_state ws = idm_world_get_state(w);
    float *r = malloc((ws.n > 0 ? (size_t)ws.n : 1) * sizeof *r);
    char *seen = calloc(ws.n > 0 ? (size_t)ws.n : 1, 1);
    if (!r || !seen) {
        free(r);
        free(seen);
        return idm_fail(IDM_ERR_MEMORY, "out of memory for the frames of %d grains", ws.n);
    }
    for (int i = 0; i < ws.n; i++) {
        uint32_t k = ws.id[i];
        if (k >= (uint32_t)ws.n || seen[k]) {
            free(r);
            free(seen);
            return idm_fail(IDM_ERR_ARGUMENT, "cannot write frames '%s': grain ids must be 0..%d, each once", path,
                            ws.n - 1);
        }
        seen[k] = 1;
        r[k] = radius_f32(ws.r[i]);
    }
    free(seen);
    *out = r;
    return IDM_OK;
}

static idm_status writer_new(const char *path, const idm_frames_info *info, const float *r, idm_frames_writer **out)
{
    idm_frames_writer *fw = calloc(1, sizeof *fw);
    if (!fw)
        return idm_fail(IDM_ERR_MEMORY, "out of memory for frames '%s'", path);
    snprintf(fw->path, sizeof fw->path, "%s", path);
    fw->info = *info;
    idm_status st = coder_init(&fw->c, info->n, quantum_of(info), info->spins);
    fw->pressure = malloc((info->n > 0 ? (size_t)info->n : 1) * sizeof *fw->pressure);
    if (st == IDM_OK && !fw->pressure)
        st = idm_fail(IDM_ERR_MEMORY, "out of memory for frames '%s'", path);
    if (st != IDM_OK) {
        writer_free(fw);
        return st;
    }
    for (int i = 0; i < info->n; i++)
        fw->c.d.r[i] = r[i];
    *out = fw;
    return IDM_OK;
}

idm_status idm_frames_create(const char *path, const idm_frames_info *info, const idm_world *w,
                             idm_frames_writer **out)
{
    *out = NULL;
    idm_status st = check_info(info, path);
    if (st != IDM_OK)
        return st;
    const int n = idm_world_get_state(w).n;
    if (info->n != n)
        return idm_fail(IDM_ERR_ARGUMENT, "cannot write frames '%s': %d grains announced, the world has %d", path,
                        info->n, n);
    float *r;
    if ((st = world_radii(w, path, &r)) != IDM_OK)
        return st;
    idm_frames_info mine = *info; /* what the frames themselves say */
    mine.spins = idm_world_get_state(w).omega != NULL;
    mine.grain_radius = mean_radius(r, n);
    size_t hsize = 0;
    unsigned char *h = header_bytes(&mine, r, &hsize);
    idm_frames_writer *fw = NULL;
    st = h ? writer_new(path, &mine, r, &fw) : idm_fail(IDM_ERR_MEMORY, "out of memory for frames '%s'", path);
    free(r);
    if (st != IDM_OK) {
        free(h);
        return st;
    }
    fw->f = fopen(path, "wb");
    if (!fw->f || fwrite(h, 1, hsize, fw->f) != hsize || fflush(fw->f) != 0) {
        st = idm_fail(IDM_ERR_IO, "cannot write frames '%s': %s", path, strerror(errno));
        free(h);
        writer_free(fw);
        remove(path);
        return st;
    }
    free(h);
    *out = fw;
    return IDM_OK;
}

idm_status idm_frames_resume(const char *path, int64_t frames, const idm_world *w, idm_frames_writer **out)
{
    *out = NULL;
    FILE *f = fopen(path, "r+b");
    if (!f)
        return idm_fail(IDM_ERR_IO, "cannot continue frames '%s': %s", path, strerror(errno));
    idm_frames_info info;
    double quantum;
    float *stored, *mine = NULL;
    idm_status st = read_header(f, path, &info, &quantum, &stored);
    const int n = idm_world_get_state(w).n;
    if (st == IDM_OK && info.n != n)
        st = idm_fail(IDM_ERR_FORMAT, "frames '%s' hold %d grains, the run %d: they belong to another run", path,
                      info.n, n);
    if (st == IDM_OK)
        st = world_radii(w, path, &mine);
    if (st == IDM_OK && info.n > 0 && memcmp(stored, mine, (size_t)info.n * sizeof *mine) != 0)
        st = idm_fail(IDM_ERR_FORMAT, "frames '%s' hold other grains than the run's: they belong to another run",
                      path);
    if (st == IDM_OK && info.spins != (idm_world_get_state(w).omega != NULL))
        st = idm_fail(IDM_ERR_FORMAT, "frames '%s' %s spins and the run's grains %s: they belong to another run",
                      path, info.spins ? "hold" : "hold no", info.spins ? "do not turn" : "turn");
    idm_frames_writer *fw = NULL;
    if (st == IDM_OK)
        st = writer_new(path, &info, stored, &fw);
    free(stored);
    free(mine);
    if (st != IDM_OK) {
        fclose(f);
        return st;
    }
    fw->f = f;
    record_head rh;
    for (int64_t k = 0; k < frames; k++) {
        int got = read_record(f, path, &fw->c, k, &rh);
        if (got <= 0) {
            if (got == 0)
                idm_fail(IDM_ERR_FORMAT, "frames '%s' hold %lld whole frames where the checkpoint counts %lld", path,
                         (long long)k, (long long)frames);
            writer_free(fw);
            return got == -2 ? IDM_ERR_IO : IDM_ERR_FORMAT;
        }
    }
    long at = ftell(f);
    if (at < 0 || fflush(f) != 0 || ftruncate(fileno(f), (off_t)at) != 0 || fseek(f, at, SEEK_SET) != 0) {
        st = idm_fail(IDM_ERR_IO, "cannot cut frames '%s' back to %lld frames: %s", path, (long long)frames,
                      strerror(errno));
        writer_free(fw);
        return st;
    }
    fw->written = frames;
    *out = fw;
    return IDM_OK;
}

idm_status idm_frames_append(idm_frames_writer *fw, idm_world *w, const idm_frame_stamp *stamp, idm_frame *decoded)
{
    coder *c = &fw->c;
    if (idm_world_get_state(w).n != c->n)
        return idm_fail(IDM_ERR_ARGUMENT, "frames '%s': %d grains, the world has %d", fw->path, c->n,
                        idm_world_get_state(w).n);
    idm_status st = idm_world_contact_pressure(w, fw->pressure);
    if (st != IDM_OK)
        return st;
    /* after the pressure pass, which may have re-sorted the grains */
    const idm_world_state ws = idm_world_get_state(w);
    if ((c->planes == 5) != (ws.omega != NULL))
        return idm_fail(IDM_ERR_ARGUMENT, "frames '%s' were made for grains that %s", fw->path,
                        c->planes == 5 ? "turn" : "do not turn");
    for (int i = 0; i < ws.n; i++) {
        const int k = (int)ws.id[i];
        const uint16_t qx = quantise(ws.x[i], c->quantum), qy = quantise(ws.y[i], c->quantum);
        const uint16_t s = to_bf16(hypot(ws.vx[i], ws.vy[i])), p = to_bf16(fw->pressure[i]);
        raw_put(c->raw, c->n, 0, k, (uint16_t)(qx - c->qx[k]));
        raw_put(c->raw, c->n, 1, k, (uint16_t)(qy - c->qy[k]));
        raw_put(c->raw, c->n, 2, k, s);
        raw_put(c->raw, c->n, 3, k, p);
        if (c->planes == 5)
            raw_put(c->raw, c->n, 4, k, to_bf16(ws.omega[i]));
        c->qx[k] = qx;
        c->qy[k] = qy;
    }
    uLongf zlen = c->zcap;
    if (compress2(c->z, &zlen, c->raw, (uLong)raw_bytes(c), 6) != Z_OK)
        return idm_fail(IDM_ERR_MEMORY, "frames '%s': zlib could not deflate frame %lld", fw->path,
                        (long long)fw->written);
    const idm_projectile *pj = &ws.proj;
    unsigned char head[RECORD_HEAD], sum[8];
    put_u32(head, RECORD_MAGIC);
    put_u32(head + 4, (uint32_t)fw->written);
    put_u32(head + 8, (uint32_t)zlen);
    put_u32(head + 12, pj->active ? 1u : 0u);
    put_f64(head + 16, stamp->t);
    put_f64(head + 24, stamp->z);
    put_f64(head + 32, stamp->v);
    put_f64(head + 40, pj->active ? pj->x : 0.0);
    put_f64(head + 48, pj->active ? pj->y : 0.0);
    uint64_t h = idm__fnv1a64_bytes(IDM__FNV_OFFSET, head, sizeof head);
    put_u64(sum, idm__fnv1a64_bytes(h, c->z, zlen));
    if (fwrite(head, 1, sizeof head, fw->f) != sizeof head || fwrite(c->z, 1, zlen, fw->f) != zlen ||
        fwrite(sum, 1, sizeof sum, fw->f) != sizeof sum || fflush(fw->f) != 0)
        return idm_fail(IDM_ERR_IO, "cannot write frame %lld to '%s': %s", (long long)fw->written, fw->path,
                        strerror(errno));
    fw->written++;
    if (decoded) {
        decode_arrays(c);
        format_overlay(c->d.overlay, sizeof c->d.overlay, stamp);
        fill_frame(c, &fw->info, pj->active, pj->x, pj->y, decoded);
    }
    return IDM_OK;
}

int64_t idm_frames_written(const idm_frames_writer *fw)
{
    return fw->written;
}

const idm_frames_info *idm_frames_writer_info(const idm_frames_writer *fw)
{
    return &fw->info;
}

idm_status idm_frames_close(idm_frames_writer *fw)
{
    if (!fw)
        return IDM_OK;
    idm_status st = IDM_OK;
    if (fw->f) {
        if (fflush(fw->f) != 0 || fsync(fileno(fw->f)) != 0 || fclose(fw->f) != 0)
            st = idm_fail(IDM_ERR_IO, "cannot close frames '%s': %s", fw->path, strerror(errno));
        fw->f = NULL;
    }
    writer_free(fw);
    return st;
}

/* ------------------------------------------------------------------ reader */

struct idm_frames_reader {
    FILE *f;
    char path[PATH_MAX];
    idm_frames_info info;
    coder c;
    long data_start;
    int64_t count, next;
};

void idm_frames_close_reader(idm_frames_reader *fr)
{
    if (!fr)
        return;
    if (fr->f)
        fclose(fr->f);
    coder_free(&fr->c);
    free(fr);
}

idm_status idm_frames_open(const char *path, idm_frames_reader **out)
{
    *out = NULL;
    idm_frames_reader *fr = calloc(1, sizeof *fr);
    if (!fr)
        return idm_fail(IDM_ERR_MEMORY, "out of memory opening '%s'", path);
    snprintf(fr->path, sizeof fr->path, "%s", path);
    fr->f = idm__input_fopen(path, "frames file"); /* the input rule: a regular file */
    if (!fr->f) {
        free(fr);
        return IDM_ERR_IO;
    }
    double quantum;
    float *r;
    idm_status st = read_header(fr->f, path, &fr->info, &quantum, &r);
    if (st == IDM_OK) {
        st = coder_init(&fr->c, fr->info.n, quantum, fr->info.spins);
        for (int i = 0; st == IDM_OK && i < fr->info.n; i++)
            fr->c.d.r[i] = r[i];
        free(r);
    }
    if (st != IDM_OK) {
        idm_frames_close_reader(fr);
        return st;
    }
    fr->data_start = ftell(fr->f);
    /* count the whole records: headers and lengths only */
    struct stat sb;
    fstat(fileno(fr->f), &sb);
    long at = fr->data_start;
    unsigned char head[RECORD_HEAD];
    while (fseek(fr->f, at, SEEK_SET) == 0 && fread(head, 1, sizeof head, fr->f) == sizeof head) {
        if (get_u32(head) != RECORD_MAGIC || get_u32(head + 4) != (uint32_t)fr->count) {
            st = idm_fail(IDM_ERR_FORMAT, "'%s': frame %lld does not start where the one before ends: a corrupt "
                          "frames file", path, (long long)fr->count);
            idm_frames_close_reader(fr);
            return st;
        }
        long end = at + RECORD_HEAD + (long)get_u32(head + 8) + 8;
        if (end > (long)sb.st_size)
            break; /* partial: the run was killed while writing it */
        fr->count++;
        at = end;
    }
    fseek(fr->f, fr->data_start, SEEK_SET);
    *out = fr;
    return IDM_OK;
}

const idm_frames_info *idm_frames_reader_info(const idm_frames_reader *fr)
{
    return &fr->info;
}

int64_t idm_frames_count(const idm_frames_reader *fr)
{
    return fr->count;
}

idm_status idm_frames_rewind(idm_frames_reader *fr)
{
    if (fseek(fr->f, fr->data_start, SEEK_SET) != 0)
        return idm_fail(IDM_ERR_IO, "cannot rewind '%s': %s", fr->path, strerror(errno));
    memset(fr->c.qx, 0, (size_t)fr->c.n * sizeof *fr->c.qx);
    memset(fr->c.qy, 0, (size_t)fr->c.n * sizeof *fr->c.qy);
    fr->next = 0;
    return IDM_OK;
}

int idm_frames_next(idm_frames_reader *fr, idm_frame *f, idm_frame_stamp *stamp)
{
    if (fr->next >= fr->count)
        return 0;
    record_head rh;
    int got = read_record(fr->f, fr->path, &fr->c, fr->next, &rh);
    if (got == 0) {
        idm_fail(IDM_ERR_FORMAT, "'%s' ended inside frame %lld", fr->path, (long long)fr->next);
        return -1;
    }
    if (got < 0)
        return -1;
    fr->next++;
    decode_arrays(&fr->c);
    format_overlay(fr->c.d.overlay, sizeof fr->c.d.overlay, &rh.stamp);
    fill_frame(&fr->c, &fr->info, rh.has_proj, rh.px, rh.py, f);
    *stamp = rh.stamp;
    return 1;
}
