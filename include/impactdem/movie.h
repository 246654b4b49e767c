/* impactdem: a run's frames and its movie.
 *
 * A run with snapshots keeps the state of the grains at each snapshot in one
 * compact file, RUN/frames/frames.idmf (docs/movie.md gives the layout): per
 * grain the position quantised to 16 bits over the box, the speed and the
 * contact pressure (and in a frictional run the spin) as bfloat16 (8
 * significant bits), each frame stored as
 * its change from the frame before and deflated (zlib), so that a bed at
 * rest costs almost nothing per frame. Pictures and movies are drawn from
 * these stored states, whether as the run goes or afterwards, so a movie
 * made during the run and one made from the finished run are the same
 * pictures.
 *
 * A movie is H.264 (libx264 through libavcodec) in an MP4 container,
 * yuv420p, with the time, depth and speed of the projectile written on each
 * frame and one colour range for the whole movie, so that it does not
 * flicker: by default speed from 0 to the impact speed v_i, pressure from 0
 * to IDM_MOVIE_PRESSURE_RANGE times the hydrostatic pressure at the floor
 * of the bed (pressure_ref below: the bed at rest spans the colours, and
 * what the impact loads beyond it shows in the brightest), spin (frictional
 * runs) from -v_i/r to v_i/r, r the mean grain radius (a rim at the impact
 * speed); or a range the caller gives; or, for a finished run, the largest
 * value over its frames.
 */
#ifndef IMPACTDEM_MOVIE_H
#define IMPACTDEM_MOVIE_H

#include <stdbool.h>
#include <stdint.h>

#include "impactdem/render.h"
#include "impactdem/status.h"
#include "impactdem/world.h"

#define IDM_FRAMES_FILE "frames.idmf"     /* in RUN/frames/ */
/* The newest format: version 2 holds each grain's spin too (a frictional
 * run); a frictionless run's frames are still written as version 1. */
#define IDM_FRAMES_FORMAT_VERSION 2
#define IDM_MOVIE_FILE "movie.mp4"        /* in RUN/ */
/* The top of the default pressure range, in hydrostatic pressures at the
 * floor: about the 99th percentile of the pressure proxy of a bed at rest,
 * whose forces are broadly spread (docs/movie.md). */
#define IDM_MOVIE_PRESSURE_RANGE 2.0

/* What a frames file holds besides the frames (fixed for the run). */
typedef struct idm_frames_info {
    int n;                   /* grains                                        */
    double width;            /* box width (m)                                 */
    double view_height;      /* height shown above the floor (m)              */
    double projectile_radius;/* m; 0: no projectile                           */
    double v_i;              /* the impact speed asked for (m/s): speed range */
    double pressure_ref;     /* hydrostatic pressure at the floor (N/m)       */
    double interval;         /* simulated seconds between frames              */
    char label[160];         /* the run in a few words (legend of pictures)   */
    /* set by the frames themselves (what a caller gives is not read): */
    bool spins;              /* each grain's spin is stored (a frictional run) */
    double grain_radius;     /* mean radius of the grains (m): the spin range */
} idm_frames_info;

/* The projectile's time since first contact, depth and downward speed
 * (the conventions of impact.h) at a frame. */
typedef struct idm_frame_stamp {
    double t, z, v;
} idm_frame_stamp;

/* ------------------------------------------------------------------ frames */

typedef struct idm_frames_writer idm_frames_writer;

/* Create `path` (replacing it) for the grains of `w` (their radii are
 * stored once; grains are stored in id order). */
idm_status idm_frames_create(const char *path, const idm_frames_info *info, const idm_world *w,
                             idm_frames_writer **out);
/* Continue `path` after its first `frames` frames (a resumed run): later
 * frames and a partial last one are cut off. Refused if it holds fewer, or
 * was written for other grains than `w`'s. */
idm_status idm_frames_resume(const char *path, int64_t frames, const idm_world *w, idm_frames_writer **out);
/* Store the state of `w` (synchronised) and, when `decoded` is not NULL,
 * the stored state as a picture's frame (arrays owned by the writer, valid
 * until the next call; label and overlay set, colour range unset). Each
 * frame is flushed to the file before the call returns. */
idm_status idm_frames_append(idm_frames_writer *fw, idm_world *w, const idm_frame_stamp *stamp,
                             idm_frame *decoded);
int64_t idm_frames_written(const idm_frames_writer *fw);
/* What the frames hold (spins and grain_radius included). */
const idm_frames_info *idm_frames_writer_info(const idm_frames_writer *fw);
/* Close (NULL is a no-op); reports a failure to write or close. */
idm_status idm_frames_close(idm_frames_writer *fw);

typedef struct idm_frames_reader idm_frames_reader;

/* Open a frames file: the header is checked (magic, version, checksum);
 * frames are counted, a partial last frame (a run killed while writing)
 * left out, and each frame's checksum checked as it is read. */
idm_status idm_frames_open(const char *path, idm_frames_reader **out);
const idm_frames_info *idm_frames_reader_info(const idm_frames_reader *fr);
int64_t idm_frames_count(const idm_frames_reader *fr);
/* The next frame, in order (frames are stored as changes from the one
 * before): 1 with *f (arrays owned by the reader, valid until the next
 * call) and *stamp filled, 0 past the last, -1 on error (idm_last_error). */
int idm_frames_next(idm_frames_reader *fr, idm_frame *f, idm_frame_stamp *stamp);
/* Back to the first frame. */
idm_status idm_frames_rewind(idm_frames_reader *fr);
void idm_frames_close_reader(idm_frames_reader *fr);

/* ------------------------------------------------------------------- movies */

typedef struct idm_movie_options {
    idm_color_mode color;    /* IDM_COLOR_SPEED (0) by default                */
    double color_lo, color_hi; /* fixed range; color_hi <= color_lo: the default of the mode (above) */
    int width_px;            /* picture width, even, 16..4096; 0: 960         */
    double fps;              /* frames per second of the video; 0: 25         */
    int crf;                 /* x264 constant rate factor (1 best .. 51); 0: 23 */
    int threads;             /* encoder threads; 0: libx264's choice; 1: all in
                                the caller's thread (a run's movie: no threads
                                beside the simulation's)                      */
} idm_movie_options;

/* The colour range of `o` for frames described by `info`: the fixed range
 * when given, else the mode's default (above). */
void idm_movie_color_range(const idm_movie_options *o, const idm_frames_info *info, double *lo, double *hi);

typedef struct idm_movie_stats {
    int64_t frames;
    int width, height;       /* pixels of the video                           */
    double fps;
    double color_lo, color_hi;
    int64_t bytes;           /* of the MP4 file                               */
    double seconds;          /* wall seconds spent drawing and encoding       */
} idm_movie_stats;

typedef struct idm_movie idm_movie;

/* Start an MP4 at `path` (written under a temporary name, renamed by
 * idm_movie_finish). Every frame added is drawn with `o` and the range
 * lo..hi (IDM_COLOR_ID: ignored). */
idm_status idm_movie_open(const char *path, const idm_movie_options *o, double lo, double hi, idm_movie **out);
/* Draw the frame (its colour range replaced by the movie's) and encode it.
 * Every frame must give pictures of the same size. */
idm_status idm_movie_add(idm_movie *m, const idm_frame *f);
/* Flush the encoder, write the MP4 trailer and give the file its name;
 * frees m. Stats may be NULL. A movie without frames is refused. */
idm_status idm_movie_finish(idm_movie *m, idm_movie_stats *stats);
/* Drop an unfinished movie and its temporary file (NULL is a no-op). */
void idm_movie_abandon(idm_movie *m);

/* The whole movie of a frames file, in one call. With `scan` the colour
 * range is the largest value over the frames (speed: the largest grain
 * speed; pressure: the largest of the frames' 99th percentiles), found by a
 * first pass, unless `o` gives one. */
idm_status idm_movie_from_frames(const char *frames_path, const char *mp4_path, const idm_movie_options *o,
                                 bool scan, idm_movie_stats *stats);

/* How verbose libavcodec and libx264 are on stderr: false (the default of
 * programs that call this) prints only their errors. The level is global
 * to the process: a program's choice, so the library never sets it. */
void idm_movie_codec_messages(bool verbose);

#endif
