/* Internal: the two rules every file the library reads or writes goes
 * through (docs/reliability.md, "The rules"), in one place so that no
 * command can bypass them.
 *
 * Inputs (configurations, plans, beds, checkpoints, summaries, series):
 * only a regular file is read (core/input_file.h, below io because the
 * engine reads its configuration files through it).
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

#include "core/input_file.h"
#include "impactdem/status.h"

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
