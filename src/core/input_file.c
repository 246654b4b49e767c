/* The input rule (input_file.h): only a regular file is read. */
#include "core/input_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/fail.h"

const char *idm__file_kind(mode_t mode)
{
    if (S_ISREG(mode)) return "a regular file";
    if (S_ISDIR(mode)) return "a folder";
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    if (S_ISLNK(mode)) return "a symbolic link";
    return "not a regular file";
}

int idm__input_open(const char *path, const char *what)
{
    /* O_NONBLOCK: opening a FIFO for reading would wait for a writer */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) {
        idm_fail(IDM_ERR_IO, "cannot open %s '%s': %s", what, path, strerror(errno));
        return -1;
    }
    struct stat sb;
    if (fstat(fd, &sb) != 0) {
        idm_fail(IDM_ERR_IO, "cannot read %s '%s': %s", what, path, strerror(errno));
        close(fd);
        return -1;
    }
    if (!S_ISREG(sb.st_mode)) {
        idm_fail(IDM_ERR_IO, "%s '%s' is %s, not a regular file", what, path, idm__file_kind(sb.st_mode));
        close(fd);
        return -1;
    }
    int flags = fcntl(fd, F_GETFL);
    if (flags < 0 || fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
        idm_fail(IDM_ERR_IO, "cannot read %s '%s': %s", what, path, strerror(errno));
        close(fd);
        return -1;
    }
    return fd;
}

FILE *idm__input_fopen(const char *path, const char *what)
{
    int fd = idm__input_open(path, what);
    if (fd < 0)
        return NULL;
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        idm_fail(IDM_ERR_IO, "cannot read %s '%s': %s", what, path, strerror(errno));
        close(fd);
    }
    return f;
}

idm_status idm__input_read(const char *path, const char *what, size_t max, char **text, size_t *len)
{
    *text = NULL;
    if (len)
        *len = 0;
    FILE *f = idm__input_fopen(path, what);
    if (!f)
        return IDM_ERR_IO;
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    idm_status st = buf ? IDM_OK : idm_fail(IDM_ERR_MEMORY, "no memory to read %s '%s'", what, path);
    while (st == IDM_OK) {
        if (n + 1 >= cap) {
            if (cap > max) {
                st = idm_fail(IDM_ERR_FORMAT, "%s '%s' is larger than %zu bytes", what, path, max);
                break;
            }
            char *b = realloc(buf, cap * 2);
            if (!b) {
                st = idm_fail(IDM_ERR_MEMORY, "no memory to read %s '%s'", what, path);
                break;
            }
            buf = b;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, f);
        n += got;
        if (got == 0)
            break;
    }
    if (st == IDM_OK && n > max)
        st = idm_fail(IDM_ERR_FORMAT, "%s '%s' is larger than %zu bytes", what, path, max);
    if (st == IDM_OK && ferror(f))
        st = idm_fail(IDM_ERR_IO, "cannot read %s '%s': read error", what, path);
    fclose(f);
    if (st != IDM_OK) {
        free(buf);
        return st;
    }
    buf[n] = '\0';
    *text = buf;
    if (len)
        *len = n;
    return IDM_OK;
}
