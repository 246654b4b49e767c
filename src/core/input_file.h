/* Internal: the input rule of the file rules (io/file_rules.h,
 * docs/reliability.md): only a regular file is read. The open is
 * non-blocking, so a FIFO or a device cannot hang it, and fstat must say
 * S_ISREG before a byte is read. In core because the engine's
 * configuration files (ini_file.h) are read through it. */
#ifndef IMPACTDEM_SRC_CORE_INPUT_FILE_H
#define IMPACTDEM_SRC_CORE_INPUT_FILE_H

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

#endif
