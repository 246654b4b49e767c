/* Atomic output files (temporary file + fsync + rename) and checksums. */
#include "io/io_internal.h"

#include <cJSON.h>

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define FNV_OFFSET IDM__FNV_OFFSET
#define FNV_PRIME 0x100000001b3ULL

static uint64_t fnv_bytes_le(uint64_t h, uint64_t bits, int nbytes)
{
    for (int b = 0; b < nbytes; b++) {
        h ^= (bits >> (8 * b)) & 0xffu;
        h *= FNV_PRIME;
    }
    return h;
}

uint64_t idm__fnv1a64_bytes(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= FNV_PRIME;
    }
    return h;
}

uint64_t idm__fnv1a64_f64(const double *v, size_t n)
{
    uint64_t h = FNV_OFFSET;
    for (size_t i = 0; i < n; i++) {
        uint64_t bits;
        memcpy(&bits, &v[i], sizeof bits);
        h = fnv_bytes_le(h, bits, 8);
    }
    return h;
}

uint64_t idm__fnv1a64_u32(const uint32_t *v, size_t n)
{
    uint64_t h = FNV_OFFSET;
    for (size_t i = 0; i < n; i++)
        h = fnv_bytes_le(h, v[i], 4);
    return h;
}

bool idm__temp_path(const char *path, char *out, size_t size)
{
    int len = snprintf(out, size, "%s.tmp.%ld", path, (long)getpid());
    return len > 0 && (size_t)len < size;
}

/* fsync the folder holding `path`, so that the rename itself is durable.
 * Best effort: some file systems refuse fsync on a folder. */
static void sync_folder(const char *path)
{
    char dir[PATH_MAX];
    const char *slash = strrchr(path, '/');
    if (!slash) {
        strcpy(dir, ".");
    } else if (slash == path) {
        strcpy(dir, "/");
    } else {
        size_t len = (size_t)(slash - path);
        if (len >= sizeof dir)
            return;
        memcpy(dir, path, len);
        dir[len] = '\0';
    }
    int fd = open(dir, O_RDONLY | O_DIRECTORY);
    if (fd >= 0) {
        (void)fsync(fd);
        close(fd);
    }
}

idm_status idm__temp_commit(const char *tmp, const char *path, const char *what)
{
    int fd = open(tmp, O_RDONLY);
    if (fd < 0 || fsync(fd) != 0) {
        int e = errno;
        if (fd >= 0)
            close(fd);
        unlink(tmp);
        return idm_fail(IDM_ERR_IO, "cannot write %s '%s': syncing '%s' failed: %s", what, path, tmp, strerror(e));
    }
    close(fd);
    if (rename(tmp, path) != 0) {
        int e = errno;
        unlink(tmp);
        return idm_fail(IDM_ERR_IO, "cannot write %s '%s': renaming '%s' to it failed: %s", what, path, tmp,
                        strerror(e));
    }
    sync_folder(path);
    return IDM_OK;
}

idm_status idm__temp_write_bytes(const char *path, const char *what, const void *data, size_t size)
{
    char tmp[PATH_MAX + 32];
    if (!idm__temp_path(path, tmp, sizeof tmp))
        return idm_fail(IDM_ERR_IO, "cannot write %s '%s': path too long", what, path);
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    if (fd < 0)
        return idm_fail(IDM_ERR_IO, "cannot write %s '%s': cannot create '%s': %s", what, path, tmp,
                        strerror(errno));
    const char *p = data;
    size_t left = size;
    while (left > 0) {
        ssize_t k = write(fd, p, left);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0) {
            int e = k < 0 ? errno : EIO;
            close(fd);
            unlink(tmp);
            return idm_fail(IDM_ERR_IO, "cannot write %s '%s': writing '%s' failed: %s", what, path, tmp,
                            strerror(e));
        }
        p += k;
        left -= (size_t)k;
    }
    if (close(fd) != 0) {
        int e = errno;
        unlink(tmp);
        return idm_fail(IDM_ERR_IO, "cannot write %s '%s': writing '%s' failed: %s", what, path, tmp, strerror(e));
    }
    return idm__temp_commit(tmp, path, what);
}

idm_status idm__temp_fopen(const char *path, const char *what, char *tmp, size_t tmp_size, FILE **out)
{
    *out = NULL;
    if (!idm__temp_path(path, tmp, tmp_size))
        return idm_fail(IDM_ERR_IO, "cannot write %s '%s': path too long", what, path);
    FILE *f = fopen(tmp, "w");
    if (!f)
        return idm_fail(IDM_ERR_IO, "cannot write %s '%s': cannot create '%s': %s", what, path, tmp,
                        strerror(errno));
    *out = f;
    return IDM_OK;
}

idm_status idm__temp_fclose_commit(FILE *f, const char *tmp, const char *path, const char *what)
{
    int bad = fflush(f) != 0 || ferror(f);
    int e = errno;
    if (fclose(f) != 0 && !bad) {
        bad = 1;
        e = errno;
    }
    if (bad) {
        unlink(tmp);
        return idm_fail(IDM_ERR_IO, "cannot write %s '%s': writing '%s' failed: %s", what, path, tmp,
                        strerror(e));
    }
    return idm__temp_commit(tmp, path, what);
}

void idm__temp_abandon(FILE *f, const char *tmp)
{
    if (f)
        fclose(f);
    unlink(tmp);
}

idm_status idm__write_json(const char *path, const struct cJSON *obj, const char *what)
{
    char tmp[4200];
    FILE *f;
    idm_status st = idm__temp_fopen(path, what, tmp, sizeof tmp, &f);
    if (st != IDM_OK)
        return st;
    char *text = cJSON_Print(obj);
    if (!text) {
        idm__temp_abandon(f, tmp);
        return idm_fail(IDM_ERR_MEMORY, "out of memory writing %s", path);
    }
    fputs(text, f);
    fputc('\n', f);
    free(text);
    return idm__temp_fclose_commit(f, tmp, path, what);
}
