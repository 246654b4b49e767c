/* Movies of runs: frames drawn with cairo (render.c), converted to yuv420p
 * with libswscale and encoded to H.264 by libx264 inside libavcodec, in an
 * MP4 container written by libavformat (include/impactdem/movie.h).
 *
 * Why the libraries and not the ffmpeg program: the library cannot fork a
 * process (a program's business), and a pipe of raw frames into `ffmpeg`
 * would need the program installed and its failures parsed from text;
 * linked, every failure comes back as a status with its reason, and the
 * run's own movie needs no process beside the simulation.
 *
 * The picture is padded with white to even dimensions (yuv420p halves
 * both). Colours go through BT.709 (the standard of HD video), marked in the
 * stream so that players show viridis as drawn. The MP4 is written under a
 * temporary name and renamed when its trailer is written, with the moov
 * atom moved to the front (faststart) so that browsers play it at once.
 */
#include "impactdem/movie.h"

#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>

#include "core/fail.h"
#include "io/io_internal.h"
#include "util/clock.h"
#include "util/median.h"

enum { MAX_MOVIE_PX = 4096 };

/* The libraries are opened at the first movie, not linked: linked, their
 * ~90 dependencies (every codec's library) cost each start of the program
 * about 50 ms of symbol binding, for all commands, movie or not. The
 * sonames are those of the headers compiled against, so the ABI is theirs. */
#define SONAME(name, major) "lib" name ".so." AV_STRINGIFY(major)
static const char *const SONAMES[] = {SONAME("avutil", LIBAVUTIL_VERSION_MAJOR),
                                      SONAME("avcodec", LIBAVCODEC_VERSION_MAJOR),
                                      SONAME("avformat", LIBAVFORMAT_VERSION_MAJOR),
                                      SONAME("swscale", LIBSWSCALE_VERSION_MAJOR)};
enum { LIB_avutil, LIB_avcodec, LIB_avformat, LIB_swscale, N_LIBS };

#define AV_FUNCTIONS(X) \
    X(avutil, av_strerror) \
    X(avutil, av_log_set_level) \
    X(avutil, av_d2q) \
    X(avutil, av_dict_set) \
    X(avutil, av_dict_free) \
    X(avutil, av_frame_alloc) \
    X(avutil, av_frame_get_buffer) \
    X(avutil, av_frame_make_writable) \
    X(avutil, av_frame_free) \
    X(avcodec, avcodec_find_encoder_by_name) \
    X(avcodec, avcodec_alloc_context3) \
    X(avcodec, avcodec_open2) \
    X(avcodec, avcodec_parameters_from_context) \
    X(avcodec, avcodec_send_frame) \
    X(avcodec, avcodec_receive_packet) \
    X(avcodec, av_packet_alloc) \
    X(avcodec, av_packet_rescale_ts) \
    X(avcodec, avcodec_free_context) \
    X(avcodec, av_packet_free) \
    X(avformat, avformat_alloc_output_context2) \
    X(avformat, avformat_new_stream) \
    X(avformat, avio_open) \
    X(avformat, avformat_write_header) \
    X(avformat, av_interleaved_write_frame) \
    X(avformat, avio_closep) \
    X(avformat, avformat_free_context) \
    X(avformat, av_write_trailer) \
    X(swscale, sws_getContext) \
    X(swscale, sws_setColorspaceDetails) \
    X(swscale, sws_getCoefficients) \
    X(swscale, sws_scale) \
    X(swscale, sws_freeContext)

static struct {
#define X(lib, fn) __typeof__(&fn) fn;
    AV_FUNCTIONS(X)
#undef X
} av;
static pthread_once_t av_once = PTHREAD_ONCE_INIT;
static char av_missing[512]; /* empty once every function is found */

static void av_open(void)
{
    void *lib[N_LIBS];
    for (int k = 0; k < N_LIBS; k++) {
        lib[k] = dlopen(SONAMES[k], RTLD_NOW | RTLD_LOCAL);
        if (!lib[k]) {
            snprintf(av_missing, sizeof av_missing, "cannot load %s (%s): install Debian's libavcodec59, "
                     "libavformat59 and libswscale6", SONAMES[k], dlerror());
            return;
        }
    }
    void *sym;
#define X(libname, fn)                                                                                  \
    if (!(sym = dlsym(lib[LIB_##libname], #fn))) {                                                       \
        snprintf(av_missing, sizeof av_missing, "%s has no %s", SONAMES[LIB_##libname], #fn);            \
        return;                                                                                          \
    }                                                                                                    \
    memcpy(&av.fn, &sym, sizeof av.fn);
    AV_FUNCTIONS(X)
#undef X
}

/* Whether the libraries are there (a message naming the problem if not). */
static bool av_loaded(const char *path)
{
    pthread_once(&av_once, av_open);
    if (av_missing[0])
        idm_fail(IDM_ERR_IO, "movie '%s': %s", path, av_missing);
    return av_missing[0] == '\0';
}

struct idm_movie {
    char path[PATH_MAX], tmp[PATH_MAX + 32];
    idm_movie_options o;
    double lo, hi;
    AVFormatContext *oc;
    AVCodecContext *cc;
    AVStream *stream;
    struct SwsContext *sws;
    AVFrame *yuv;
    AVPacket *pkt;
    unsigned char *even;       /* the picture padded to even dimensions */
    int src_w, src_h, w, h;
    int64_t frames;
    double seconds;
    bool opened;               /* the temporary file exists */
};

static idm_status av_fail(const idm_movie *m, int err, const char *what)
{
    char buf[AV_ERROR_MAX_STRING_SIZE] = "";
    av.av_strerror(err, buf, sizeof buf);
    return idm_fail(err == AVERROR(ENOMEM) ? IDM_ERR_MEMORY : IDM_ERR_IO, "movie '%s': %s: %s", m->path, what, buf);
}

void idm_movie_codec_messages(bool verbose)
{
    if (av_loaded("(none)"))
        av.av_log_set_level(verbose ? AV_LOG_INFO : AV_LOG_ERROR);
}

void idm_movie_color_range(const idm_movie_options *o, const idm_frames_info *info, double *lo, double *hi)
{
    if (o->color_hi > o->color_lo && isfinite(o->color_lo) && isfinite(o->color_hi)) {
        *lo = o->color_lo;
        *hi = o->color_hi;
        return;
    }
    *lo = 0.0;
    *hi = 1.0;
    if (o->color == IDM_COLOR_SPEED && info->v_i > 0)
        *hi = info->v_i;
    else if (o->color == IDM_COLOR_PRESSURE && info->pressure_ref > 0)
        *hi = IDM_MOVIE_PRESSURE_RANGE * info->pressure_ref;
    else if (o->color == IDM_COLOR_SPIN) { /* a grain's rim at +-v_i: the speed range's scale */
        *hi = info->v_i > 0 && info->grain_radius > 0 ? info->v_i / info->grain_radius : 1.0;
        *lo = -*hi;
    }
}

static idm_status check_options(const idm_movie_options *o, const char *path)
{
    if (o->color != IDM_COLOR_SPEED && o->color != IDM_COLOR_PRESSURE && o->color != IDM_COLOR_ID &&
        o->color != IDM_COLOR_SPIN)
        return idm_fail(IDM_ERR_ARGUMENT, "movie '%s': unknown colour mode %d", path, (int)o->color);
    if (o->width_px != 0 && (o->width_px < 16 || o->width_px > MAX_MOVIE_PX || o->width_px % 2 != 0))
        return idm_fail(IDM_ERR_ARGUMENT, "movie '%s': width %d px must be even, 16 to %d", path, o->width_px,
                        MAX_MOVIE_PX);
    if (!(o->fps == 0 || (isfinite(o->fps) && o->fps >= 1 && o->fps <= 240)))
        return idm_fail(IDM_ERR_ARGUMENT, "movie '%s': %g frames per second must be 1 to 240", path, o->fps);
    if (o->crf < 0 || o->crf > 51)
        return idm_fail(IDM_ERR_ARGUMENT, "movie '%s': crf %d must be 1 to 51", path, o->crf);
    if (o->threads < 0 || o->threads > 64)
        return idm_fail(IDM_ERR_ARGUMENT, "movie '%s': %d encoder threads must be 0 to 64", path, o->threads);
    return IDM_OK;
}

idm_status idm_movie_open(const char *path, const idm_movie_options *o, double lo, double hi, idm_movie **out)
{
    *out = NULL;
    idm_status st = check_options(o, path);
    if (st != IDM_OK)
        return st;
    if (!av_loaded(path))
        return IDM_ERR_IO;
    if (o->color != IDM_COLOR_ID && !(isfinite(lo) && isfinite(hi) && hi > lo))
        return idm_fail(IDM_ERR_ARGUMENT, "movie '%s': colour range %g to %g is empty", path, lo, hi);
    idm_movie *m = calloc(1, sizeof *m);
    if (!m)
        return idm_fail(IDM_ERR_MEMORY, "out of memory for movie '%s'", path);
    snprintf(m->path, sizeof m->path, "%s", path);
    if (!idm__temp_path(path, m->tmp, sizeof m->tmp)) {
        free(m);
        return idm_fail(IDM_ERR_IO, "movie path too long: %s", path);
    }
    m->o = *o;
    if (m->o.width_px == 0)
        m->o.width_px = 960;
    if (m->o.fps == 0)
        m->o.fps = 25;
    if (m->o.crf == 0)
        m->o.crf = 23;
    m->lo = lo;
    m->hi = hi;
    *out = m;
    return IDM_OK;
}

/* The encoder and the file, at the first frame (its size is the movie's). */
static idm_status start(idm_movie *m, int src_w, int src_h)
{
    m->src_w = src_w;
    m->src_h = src_h;
    m->w = (src_w + 1) & ~1;
    m->h = (src_h + 1) & ~1;
    const AVCodec *codec = av.avcodec_find_encoder_by_name("libx264");
    if (!codec)
        return idm_fail(IDM_ERR_IO, "movie '%s': this libavcodec has no libx264 encoder (Debian's libavcodec59 has "
                        "it)", m->path);
    int err = av.avformat_alloc_output_context2(&m->oc, NULL, "mp4", m->tmp);
    if (err < 0 || !m->oc)
        return av_fail(m, err < 0 ? err : AVERROR(ENOMEM), "no MP4 muxer");
    m->stream = av.avformat_new_stream(m->oc, NULL);
    m->cc = av.avcodec_alloc_context3(codec);
    m->yuv = av.av_frame_alloc();
    m->pkt = av.av_packet_alloc();
    m->even = malloc((size_t)m->w * 4 * (size_t)m->h);
    if (!m->stream || !m->cc || !m->yuv || !m->pkt || !m->even)
        return idm_fail(IDM_ERR_MEMORY, "out of memory for movie '%s'", m->path);
    memset(m->even, 0xff, (size_t)m->w * 4 * (size_t)m->h);
    AVCodecContext *cc = m->cc;
    cc->width = m->w;
    cc->height = m->h;
    cc->pix_fmt = AV_PIX_FMT_YUV420P;
    cc->framerate = av.av_d2q(m->o.fps, 100000);
    cc->time_base = av_inv_q(cc->framerate);
    cc->gop_size = (int)fmin(250, 10 * m->o.fps); /* a key frame every 10 s of video: seekable */
    cc->thread_count = m->o.threads;
    cc->color_primaries = AVCOL_PRI_BT709;
    cc->color_trc = AVCOL_TRC_BT709;
    cc->colorspace = AVCOL_SPC_BT709;
    cc->color_range = AVCOL_RANGE_MPEG;
    if (m->oc->oformat->flags & AVFMT_GLOBALHEADER)
        cc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    AVDictionary *opts = NULL;
    char crf[16];
    snprintf(crf, sizeof crf, "%d", m->o.crf);
    av.av_dict_set(&opts, "crf", crf, 0);
    av.av_dict_set(&opts, "preset", "superfast", 0); /* docs/movie.md: its cost and size against the others */
    av.av_dict_set(&opts, "tune", "animation", 0); /* flat colours, sharp edges */
    err = av.avcodec_open2(cc, codec, &opts);
    av.av_dict_free(&opts);
    if (err < 0)
        return av_fail(m, err, "cannot open the H.264 encoder");
    if ((err = av.avcodec_parameters_from_context(m->stream->codecpar, cc)) < 0)
        return av_fail(m, err, "stream parameters");
    m->stream->time_base = cc->time_base;
    m->stream->avg_frame_rate = cc->framerate;
    m->yuv->format = cc->pix_fmt;
    m->yuv->width = m->w;
    m->yuv->height = m->h;
    if ((err = av.av_frame_get_buffer(m->yuv, 0)) < 0)
        return av_fail(m, err, "frame buffer");
    m->sws = av.sws_getContext(m->w, m->h, AV_PIX_FMT_0RGB32, m->w, m->h, AV_PIX_FMT_YUV420P,
                            SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INP, NULL, NULL, NULL);
    if (!m->sws)
        return idm_fail(IDM_ERR_MEMORY, "movie '%s': no RGB to yuv420p converter", m->path);
    /* cairo's RGB is full range sRGB; the stream is BT.709, limited range */
    av.sws_setColorspaceDetails(m->sws, av.sws_getCoefficients(SWS_CS_ITU709), 1, av.sws_getCoefficients(SWS_CS_ITU709), 0, 0,
                             1 << 16, 1 << 16);
    if ((err = av.avio_open(&m->oc->pb, m->tmp, AVIO_FLAG_WRITE)) < 0)
        return av_fail(m, err, "cannot create the file");
    m->opened = true;
    AVDictionary *mux = NULL;
    av.av_dict_set(&mux, "movflags", "+faststart", 0);
    err = av.avformat_write_header(m->oc, &mux);
    av.av_dict_free(&mux);
    if (err < 0)
        return av_fail(m, err, "cannot write the MP4 header");
    return IDM_OK;
}

/* Send a frame (NULL: flush) and write every packet the encoder returns. */
static idm_status encode(idm_movie *m, AVFrame *frame)
{
    int err = av.avcodec_send_frame(m->cc, frame);
    if (err < 0)
        return av_fail(m, err, "encoding");
    for (;;) {
        err = av.avcodec_receive_packet(m->cc, m->pkt);
        if (err == AVERROR(EAGAIN) || err == AVERROR_EOF)
            return IDM_OK;
        if (err < 0)
            return av_fail(m, err, "encoding");
        av.av_packet_rescale_ts(m->pkt, m->cc->time_base, m->stream->time_base);
        m->pkt->stream_index = m->stream->index;
        err = av.av_interleaved_write_frame(m->oc, m->pkt);
        if (err < 0)
            return av_fail(m, err, "writing");
    }
}

idm_status idm_movie_add(idm_movie *m, const idm_frame *f)
{
    const double t0 = idm_clock_seconds();
    idm_frame g = *f;
    g.color_lo = m->lo;
    g.color_hi = m->hi;
    idm_status st;
    if (!m->cc) {
        idm_image img = {0};
        if ((st = idm_render_image(&g, m->o.color, m->o.width_px, &img)) != IDM_OK)
            return st;
        if (img.width > MAX_MOVIE_PX || img.height > MAX_MOVIE_PX) {
            idm_image_free(&img);
            return idm_fail(IDM_ERR_ARGUMENT, "movie '%s': a %d x %d picture is larger than %d px", m->path,
                            img.width, img.height, MAX_MOVIE_PX);
        }
        st = start(m, img.width, img.height);
        for (int y = 0; st == IDM_OK && y < img.height; y++)
            memcpy(m->even + (size_t)y * m->w * 4, img.data + (size_t)y * img.stride, (size_t)img.width * 4);
        idm_image_free(&img);
        if (st != IDM_OK)
            return st;
    } else {
        /* in place: the rows of the even buffer past the picture stay white */
        idm_image img = {.width = m->src_w, .height = m->src_h, .stride = m->w * 4, .data = m->even};
        if ((st = idm_render_image(&g, m->o.color, m->o.width_px, &img)) != IDM_OK)
            return st;
    }
    int err = av.av_frame_make_writable(m->yuv);
    if (err < 0)
        return av_fail(m, err, "frame buffer");
    const uint8_t *src[1] = {m->even};
    const int stride[1] = {m->w * 4};
    av.sws_scale(m->sws, src, stride, 0, m->h, m->yuv->data, m->yuv->linesize);
    m->yuv->pts = m->frames;
    st = encode(m, m->yuv);
    if (st != IDM_OK)
        return st;
    m->frames++;
    m->seconds += idm_clock_seconds() - t0;
    return IDM_OK;
}

static void release(idm_movie *m)
{
    if (m->oc && m->opened)
        av.avio_closep(&m->oc->pb);
    av.avformat_free_context(m->oc);
    av.avcodec_free_context(&m->cc);
    av.av_frame_free(&m->yuv);
    av.av_packet_free(&m->pkt);
    av.sws_freeContext(m->sws);
    free(m->even);
    m->oc = NULL;
    m->sws = NULL;
    m->even = NULL;
}

void idm_movie_abandon(idm_movie *m)
{
    if (!m)
        return;
    bool opened = m->opened;
    release(m);
    if (opened)
        remove(m->tmp);
    free(m);
}

idm_status idm_movie_finish(idm_movie *m, idm_movie_stats *stats)
{
    if (m->frames == 0) {
        idm_status st = idm_fail(IDM_ERR_ARGUMENT, "movie '%s': no frames to encode", m->path);
        idm_movie_abandon(m);
        return st;
    }
    const double t0 = idm_clock_seconds();
    idm_status st = encode(m, NULL);
    int err = st == IDM_OK ? av.av_write_trailer(m->oc) : 0;
    if (err < 0)
        st = av_fail(m, err, "cannot write the MP4 trailer");
    if (st == IDM_OK) {
        err = av.avio_closep(&m->oc->pb);
        m->opened = false;
        if (err < 0) {
            st = av_fail(m, err, "cannot close the file");
            remove(m->tmp);
        }
    }
    m->seconds += idm_clock_seconds() - t0;
    if (st != IDM_OK) {
        idm_movie_abandon(m);
        return st;
    }
    if (stats) {
        memset(stats, 0, sizeof *stats);
        stats->frames = m->frames;
        stats->width = m->w;
        stats->height = m->h;
        stats->fps = m->o.fps;
        stats->color_lo = m->lo;
        stats->color_hi = m->hi;
        stats->seconds = m->seconds;
    }
    release(m);
    st = idm__temp_commit(m->tmp, m->path, "movie");
    if (st == IDM_OK && stats) {
        struct stat sb;
        stats->bytes = stat(m->path, &sb) == 0 ? (int64_t)sb.st_size : -1;
    }
    free(m);
    return st;
}

/* The first pass of a scanned range: the largest speed of any grain in
 * view, or the largest of the frames' 99th percentiles of the pressure or
 * of |spin|. */
static idm_status scan_range(idm_frames_reader *fr, idm_color_mode mode, double *hi)
{
    *hi = 0.0;
    const int n = idm_frames_reader_info(fr)->n;
    double *s = malloc((n > 0 ? (size_t)n : 1) * sizeof *s);
    if (!s)
        return idm_fail(IDM_ERR_MEMORY, "out of memory scanning %d grains", n);
    idm_frame f;
    idm_frame_stamp stamp;
    int got;
    while ((got = idm_frames_next(fr, &f, &stamp)) == 1) {
        int m = 0;
        for (int i = 0; i < n; i++) {
            if (!isfinite(f.y[i]) || f.y[i] - f.r[i] > f.view_height)
                continue;
            double v = mode == IDM_COLOR_SPEED ? f.speed[i] : mode == IDM_COLOR_SPIN ? fabs(f.spin[i]) : f.pressure[i];
            if (isfinite(v))
                s[m++] = v;
        }
        if (m == 0)
            continue;
        if (mode == IDM_COLOR_SPEED) {
            for (int i = 0; i < m; i++)
                *hi = fmax(*hi, s[i]);
        } else {
            qsort(s, (size_t)m, sizeof *s, idm__cmp_double);
            *hi = fmax(*hi, s[(int)floor(0.99 * (m - 1))]);
        }
    }
    free(s);
    if (got < 0)
        return IDM_ERR_FORMAT;
    if (!(*hi > 0))
        *hi = 1.0;
    return idm_frames_rewind(fr);
}

idm_status idm_movie_from_frames(const char *frames_path, const char *mp4_path, const idm_movie_options *o,
                                 bool scan, idm_movie_stats *stats)
{
    idm_status st = check_options(o, mp4_path);
    if (st != IDM_OK)
        return st;
    idm_frames_reader *fr;
    if ((st = idm_frames_open(frames_path, &fr)) != IDM_OK)
        return st;
    if (idm_frames_count(fr) == 0) {
        idm_frames_close_reader(fr);
        return idm_fail(IDM_ERR_FORMAT, "'%s' holds no whole frame", frames_path);
    }
    const double t0 = idm_clock_seconds();
    double lo, hi;
    idm_movie_color_range(o, idm_frames_reader_info(fr), &lo, &hi);
    const bool fixed = o->color_hi > o->color_lo;
    if (o->color == IDM_COLOR_SPIN && !idm_frames_reader_info(fr)->spins)
        st = idm_fail(IDM_ERR_ARGUMENT, "'%s' holds no spins (a frictionless run): colour by spin needs a frictional "
                      "run's frames", frames_path);
    if (st == IDM_OK && scan && !fixed && o->color != IDM_COLOR_ID) {
        st = scan_range(fr, o->color, &hi);
        lo = o->color == IDM_COLOR_SPIN ? -hi : 0.0;
    }
    idm_movie *m = NULL;
    if (st == IDM_OK)
        st = idm_movie_open(mp4_path, o, lo, hi, &m);
    idm_frame f;
    idm_frame_stamp stamp;
    int got = 1;
    while (st == IDM_OK && (got = idm_frames_next(fr, &f, &stamp)) == 1)
        st = idm_movie_add(m, &f);
    if (st == IDM_OK && got < 0)
        st = IDM_ERR_FORMAT;
    idm_frames_close_reader(fr);
    if (st != IDM_OK) {
        idm_movie_abandon(m);
        return st;
    }
    st = idm_movie_finish(m, stats);
    if (st == IDM_OK && stats)
        stats->seconds = idm_clock_seconds() - t0; /* the scan and the reading too */
    return st;
}
