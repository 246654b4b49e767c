/* Internal: the two rules every file the library reads or writes goes
 * through (docs/reliability.md, "The rules"), in one place so that no
 * command can bypass them.
 *
 * Inputs (configurations, plans, beds, checkpoints, summaries, series):
 * only a regular file is read. The open is non-blocking, so a FIFO or a
 * device cannot hang it, and fstat must say S_ISREG before a byte is read.
 *
 * Outputs: an output replaces only a regular file, never a folder, a
 * device, a FIFO, a socket or a symbolic link, and never a file the same
 * command reads (same device and inode, whatever the spelling of the
 * paths; for two paths that do not exist yet, same folder and same name).
 * Checked before any work (idm__output_check) and again just before the
 * atomic rename (idm__temp_commit), which is the only way an output gets
 * its final name. */
#ifndef IMPACTDEM_SRC_IO_FILE_RULES_H
#define IMPACTDEM_SRC_IO_FILE_RULES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <sys/types.h>

#include "impactdem/status.h"

/* "a folder", "a FIFO", "a character device", ... for a st_mode. */
const char *idm__file_kind(mode_t mode);

/* Open `path` (described as `what` in messages: "configuration file",
 * "bed file", ...) for reading if it is a regular file; the descriptor is
 * blocking again when returned. -1 on refusal, with idm_fail: IDM_ERR_IO
 * "cannot open WHAT 'PATH': REASON" or "WHAT 'PATH' is a FIFO, not a
 * regular file". */
int idm__input_open(const char *path, const char *what);
FILE *idm__input_fopen(const char *path, const char *what);

/* The whole of a regular file, NUL-terminated, malloc'd in *text (its
 * length in *len, may be NULL); refused (IDM_ERR_FORMAT) if larger than
 * `max` bytes. */
idm_status idm__input_read(const char *path, const char *what, size_t max, char **text, size_t *len);

/* A file a command reads, for idm__output_check. */
typedef struct idm__input_ref {
    const char *what; /* "the bed file", "--checkpoint", ...: how the message names it; NULL ends the list */
    const char *path; /* NULL: not given (skipped) */
} idm__input_ref;

/* Whether two paths name the same file (above); false if either is NULL. */
bool idm__same_file(const char *a, const char *b);

/* May `path` be written (replaced atomically) as output `what`? Refused
 * with IDM_ERR_ARGUMENT if it exists and is not a regular file, or if it is
 * one of `inputs` (a list ended by a NULL `what`; NULL for none). Creates
 * nothing. */
idm_status idm__output_check(const char *path, const char *what, const idm__input_ref *inputs);

#endif
