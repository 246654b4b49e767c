/* Internal to src/run: the snapshots of an impact run (impact.c): the
 * frames file, PNG frames and the movie made as the run goes, all drawn
 * from the stored states (include/impactdem/movie.h). */
#ifndef IMPACTDEM_SRC_RUN_SNAPSHOTS_H
#define IMPACTDEM_SRC_RUN_SNAPSHOTS_H

#include <stdbool.h>
#include <stdint.h>

#include "impactdem/bed.h"
#include "impactdem/movie.h"
#include "impactdem/world.h"

typedef struct idm__snapshots idm__snapshots;

/* What of an impact's options (impact.h) the snapshots follow. */
typedef struct idm__snapshot_options {
    const char *out_dir;
    const idm_movie_options *view; /* NULL: the defaults (movie.h) */
    bool png, movie, resume;
} idm__snapshot_options;

/* Open the snapshots of the run in o->out_dir (its frames/ folder exists):
 * frames/frames.idmf created, or, resumed, cut back to its first `frames`
 * frames and those encoded into the movie again. */
idm_status idm__snapshots_open(const idm_params *p, const idm_bed *bed, const idm__snapshot_options *o,
                               const idm_world *w, int64_t frames, idm__snapshots **out);
/* One snapshot of the synchronised world: stored, drawn to PNG (o->png),
 * encoded (o->movie). */
idm_status idm__snapshots_take(idm__snapshots *s, idm_world *w, double t, double z, double v);
/* Close the frames file; the movie is finished and named when `finished`
 * (its figures into *stats), dropped otherwise. NULL is a no-op. */
idm_status idm__snapshots_close(idm__snapshots *s, bool finished, idm_movie_stats *stats);

#endif
