/* Internal: what a run folder holds, and when a summary counts as a result
 * (docs/reliability.md, "The rules"). One classification that `impact`,
 * `sweep` and `analyze` all go through, so that a folder is reused, resumed
 * or counted as done by one rule:
 *  - a run is finished only if its summary.json verifies: its seal holds
 *    (idm__write_json_sealed), or, for a summary written before summaries
 *    were sealed, it parses and carries every field a result needs;
 *  - a folder that holds any of a run's files is reused only by a resume
 *    (of an interrupted run) or an explicit overwrite (idm_impact_run). */
#ifndef IMPACTDEM_SRC_RUN_RUN_FOLDER_H
#define IMPACTDEM_SRC_RUN_RUN_FOLDER_H

#include <stdbool.h>
#include <stddef.h>

#include "impactdem/status.h"

typedef enum idm__folder_state {
    IDM__RUN_NONE,        /* no folder, or none of a run's files in it        */
    IDM__RUN_FINISHED,    /* summary.json verifies                            */
    IDM__RUN_DAMAGED,     /* summary.json is there and does not verify        */
    IDM__RUN_FAILED,      /* failed.json, no summary                          */
    IDM__RUN_INTERRUPTED, /* checkpoint.h5, no summary nor failure record     */
    IDM__RUN_STARTED,     /* series files without a checkpoint: killed before
                           * its first checkpoint, nothing to resume          */
    IDM__RUN_BLOCKED,     /* a run file's name is taken by a folder, a FIFO... */
} idm__folder_state;

/* The state of run folder `dir`; `why` (may be NULL) says what decided it
 * (for DAMAGED, what is wrong with the summary). */
idm__folder_state idm__run_folder_state(const char *dir, char *why, size_t size);
/* "finished", "interrupted", ...: how messages name a state. */
const char *idm__run_state_name(idm__folder_state state);

/* Whether summary `root`, read from `path`, is a result: IDM_OK, or
 * IDM_ERR_FORMAT naming the file and what is wrong. `root` may be NULL (the
 * text did not parse). Left as it was. */
struct cJSON;
idm_status idm__summary_check(struct cJSON *root, const char *path);
/* The same for a file: read (the input rule), parsed, checked. */
idm_status idm__summary_verify(const char *path);

#endif
