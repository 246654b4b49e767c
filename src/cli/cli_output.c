/* Output paths checked before any work (cli_output.h): by creating, then
 * removing, a probe file where the command will create its output, since
 * access() tells root it may write where it cannot. */
#include "cli_output.h"

#include "cli.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static bool refuse(const char *command, const char *option, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static bool refuse(const char *command, const char *option, const char *path, const char *fmt, ...)
{
    char why[PATH_MAX + 128];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, sizeof why, fmt, ap);
    va_end(ap);
    cli_error(command, "%s '%s': %s", option, path, why);
    return false;
}

/* The folder `path` is in ("." for a bare name). */
static void parent_of(const char *path, char *out, size_t size)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(out, size, ".");
    else if (slash == path)
        snprintf(out, size, "/");
    else
        snprintf(out, size, "%.*s", (int)(slash - path), path);
}

/* Why `dir` cannot hold new files, or NULL. */
static const char *folder_problem(const char *dir, char *buf, size_t size)
{
    struct stat sb;
    if (stat(dir, &sb) != 0) {
        snprintf(buf, size, "no folder '%s': %s", dir, strerror(errno));
        return buf;
    }
    if (!S_ISDIR(sb.st_mode)) {
        snprintf(buf, size, "'%s' is not a folder", dir);
        return buf;
    }
    char probe[PATH_MAX];
    snprintf(probe, sizeof probe, "%s/.impactdem-probe.%ld", dir, (long)getpid());
    int fd = open(probe, O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd < 0) {
        snprintf(buf, size, "cannot create files in folder '%s': %s", dir, strerror(errno));
        return buf;
    }
    close(fd);
    unlink(probe);
    return NULL;
}

bool cli_output_ok(const char *command, const char *option, const char *path, bool folder,
                   const idm__input_ref *inputs)
{
    char buf[PATH_MAX + 128], dir[PATH_MAX];
    if (!path[0])
        return refuse(command, option, path, "the path is empty");
    if (strlen(path) >= PATH_MAX - 64)
        return refuse(command, option, path, "the path is too long");
    struct stat sb;
    bool exists = stat(path, &sb) == 0;
    if (!folder) {
        if (path[strlen(path) - 1] == '/' || (exists && S_ISDIR(sb.st_mode)))
            return refuse(command, option, path, "names a folder, not a file");
        parent_of(path, dir, sizeof dir);
        const char *why = folder_problem(dir, buf, sizeof buf);
        if (why)
            return refuse(command, option, path, "%s", why);
        if (idm__output_check(path, option, inputs) != IDM_OK) {
            cli_error(command, "%s", idm_last_error());
            return false;
        }
        return true;
    }
    if (exists) {
        if (!S_ISDIR(sb.st_mode))
            return refuse(command, option, path, "exists and is not a folder");
        const char *why = folder_problem(path, buf, sizeof buf);
        return why ? refuse(command, option, path, "%s", why) : true;
    }
    /* not there yet: its parent must take new entries (a probe file of this
     * process, not the folder itself: MPI ranks check at the same time) */
    parent_of(path, dir, sizeof dir);
    const char *why = folder_problem(dir, buf, sizeof buf);
    return why ? refuse(command, option, path, "%s", why) : true;
}
