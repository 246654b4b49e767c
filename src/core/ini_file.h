/* Internal: the strict INI reader every configuration file and sweep plan
 * goes through (src/core/params.c, src/run/sweep_plan.c).
 *
 * libinih parses; this reader decides what it may see. The file is read
 * whole through the input rule (a regular file, at most IDM__INI_MAX_BYTES)
 * and handed to libinih line by line, and each of these is refused with
 * "FILE:LINE: ..." instead of being given a meaning silently:
 *  - a NUL byte (libinih's line would end there, and the rest be lost);
 *  - a line longer than libinih's buffer (it would read the tail as the
 *    next line, and a tail starting with a blank as a continuation);
 *  - an indented line after a key (libinih passes it as a new value of that
 *    key: `gamma = 0.05` then `  0.07` would set gamma to 0.07), unless the
 *    caller takes continuation lines (IDM__INI_CONTINUATION: sweep lists);
 *  - a section given twice, a key given twice in its section;
 *  - a malformed line (the first problem in the file is the one reported).
 * Nothing is applied by the reader itself: the caller's handler sees every
 * entry, and the caller applies them only if the whole file is good. */
#ifndef IMPACTDEM_SRC_CORE_INI_FILE_H
#define IMPACTDEM_SRC_CORE_INI_FILE_H

#include <stdbool.h>

#include "impactdem/status.h"

#define IDM__INI_MAX_BYTES (1u << 20)

enum { IDM__INI_CONTINUATION = 1 }; /* an indented line continues the previous key's value */

typedef struct idm__ini_entry {
    const char *section, *key, *value;
    const char *where; /* "FILE:LINE", for messages */
    int line;
    int section_line;  /* the line of the section's header (0: before any) */
    bool continued;    /* only with IDM__INI_CONTINUATION: another value of the key before */
} idm__ini_entry;

/* Return IDM_OK to go on; anything else stops the read and is returned
 * (with the handler's message), unless an earlier line had a problem. */
typedef idm_status (*idm__ini_handler)(void *user, const idm__ini_entry *entry);

/* Read `path` (`what` names it in messages: "configuration file", "plan"). */
idm_status idm__ini_read(const char *path, const char *what, unsigned flags, idm__ini_handler handler, void *user);

#endif
