/* The program's data files (cli.h): share/impactdem/ beside the program
 * as installed (BINDIR/../share/impactdem, found from /proc/self/exe, so
 * an installed tree may be moved), else the source tree's copy, whose
 * place the build records (a program run from its build folder). */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "core/input_file.h"

#ifndef IDM_SOURCE_DATA_DIR
#define IDM_SOURCE_DATA_DIR ""
#endif

/* The folder of the running program, or "" */
static void program_dir(char *out, size_t size)
{
    out[0] = '\0';
    char exe[PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0)
        return;
    exe[n] = '\0';
    char *slash = strrchr(exe, '/');
    if (slash && (size_t)(slash - exe) < size)
        snprintf(out, size, "%.*s", (int)(slash - exe), exe);
}

char *cli_data_read(const char *name)
{
    char bin[PATH_MAX], installed[PATH_MAX + 64], source[PATH_MAX + 64];
    program_dir(bin, sizeof bin);
    snprintf(installed, sizeof installed, "%s/../share/impactdem/%s", bin, name);
    snprintf(source, sizeof source, "%s/%s", IDM_SOURCE_DATA_DIR, name);
    const char *where[] = {installed, source};
    for (int k = 0; k < 2; k++) {
        if (k == 1 && !IDM_SOURCE_DATA_DIR[0])
            break;
        if (access(where[k], F_OK) != 0)
            continue;
        char *text;
        if (idm__input_read(where[k], "data file", 1u << 20, &text, NULL) == IDM_OK)
            return text;
        cli_error(NULL, "%s", idm_last_error());
        return NULL;
    }
    cli_error(NULL, "the data file %s is missing: neither %s nor %s exists (a broken installation?)", name,
              installed, IDM_SOURCE_DATA_DIR[0] ? source : "a source tree's copy");
    return NULL;
}
