/* Internal to the command-line program: output paths checked before any
 * work, so that a typo in --out is refused in a second (exit 2) and not
 * after a preparation or an impact run of minutes that cannot be saved. */
#ifndef IMPACTDEM_CLI_OUTPUT_H
#define IMPACTDEM_CLI_OUTPUT_H

#include <stdbool.h>

#include "io/file_rules.h"

/* Whether `path` (given as `option` to `command`) can be written: as a file
 * (folder = false: its folder exists and is writable, and the path is
 * absent or a regular file that is none of `inputs`: the output rule of
 * src/io/file_rules.h) or as an output folder (folder = true: an existing
 * writable folder, or one that can be created in an existing writable
 * folder). Prints "impactdem COMMAND: error: OPTION 'PATH': ..." and
 * returns false if not. Nothing is created. `inputs` ends with a NULL
 * `what`; NULL for none. */
bool cli_output_ok(const char *command, const char *option, const char *path, bool folder,
                   const idm__input_ref *inputs);

#endif
