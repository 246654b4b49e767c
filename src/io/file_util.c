/* The file rules (file_rules.h), atomic output files (temporary file +
 * fsync + rename) and checksums. */
#include "io/io_internal.h"

#include <cJSON.h>

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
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

/* ---------------------------------------------------------------- the file rules */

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

/* The folder of `path` ("." for a bare name) and its last component. */
static bool split_path(const char *path, char *dir, size_t size, const char **name)
{
    const char *slash = strrchr(path, '/');
    *name = slash ? slash + 1 : path;
    int k = !slash ? snprintf(dir, size, ".") : slash == path ? snprintf(dir, size, "/")
                                                                : snprintf(dir, size, "%.*s", (int)(slash - path), path);
    return k > 0 && (size_t)k < size;
}

bool idm__same_file(const char *a, const char *b)
{
    if (!a || !b)
        return false;
    struct stat sa, sb;
    const bool ea = stat(a, &sa) == 0, eb = stat(b, &sb) == 0;
    if (ea || eb)
        return ea && eb && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
    /* neither exists yet: the same name in the same folder */
    char da[PATH_MAX], db[PATH_MAX];
    const char *na, *nb;
    if (!split_path(a, da, sizeof da, &na) || !split_path(b, db, sizeof db, &nb) || strcmp(na, nb) != 0)
        return false;
    return stat(da, &sa) == 0 && stat(db, &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

/* Why an existing `path` may not be replaced, or NULL. */
static const char *not_replaceable(const char *path)
{
    struct stat sb;
    if (lstat(path, &sb) != 0 || S_ISREG(sb.st_mode))
        return NULL;
    return idm__file_kind(sb.st_mode);
}

idm_status idm__output_check(const char *path, const char *what, const idm__input_ref *inputs)
{
    const char *kind = not_replaceable(path);
    if (kind)
        return idm_fail(IDM_ERR_ARGUMENT, "%s '%s' exists and is %s: an output replaces only a regular file", what,
                        path, kind);
    for (const idm__input_ref *in = inputs; in && in->what; in++)
        if (in->path && idm__same_file(path, in->path))
            return idm_fail(IDM_ERR_ARGUMENT, "%s '%s' is the same file as %s '%s': an output never replaces a file "
                                              "the command reads or writes", what, path, in->what, in->path);
    return IDM_OK;
}

/* ---------------------------------------------------------------- atomic outputs */

bool idm__temp_path(const char *path, char *out, size_t size)
{
    int len = snprintf(out, size, "%s.tmp.%ld", path, (long)getpid());
    return len > 0 && (size_t)len < size;
}

/* Create the temporary file `tmp` afresh: a regular file a crashed process
 * of the same pid left is ours to replace; anything else under that name
 * (a FIFO would block the open) is refused. */
static int create_temp(const char *tmp)
{
    for (int attempt = 0; attempt < 2; attempt++) {
        int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0666);
        if (fd >= 0 || errno != EEXIST)
            return fd;
        struct stat sb;
        if (lstat(tmp, &sb) != 0 || !S_ISREG(sb.st_mode) || unlink(tmp) != 0) {
            errno = EEXIST;
            return -1;
        }
    }
    errno = EEXIST;
    return -1;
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
    const char *kind = not_replaceable(path); /* again: it may have appeared since the command's checks */
    if (kind) {
        unlink(tmp);
        return idm_fail(IDM_ERR_IO, "cannot write %s '%s': it is %s: an output replaces only a regular file", what, path,
                        kind);
    }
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
    int fd = create_temp(tmp);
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
    int fd = create_temp(tmp);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) {
        int e = errno;
        if (fd >= 0) {
            close(fd);
            unlink(tmp);
        }
        return idm_fail(IDM_ERR_IO, "cannot write %s '%s': cannot create '%s': %s", what, path, tmp, strerror(e));
    }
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

/* The seal of `obj` without its seal member, in `out` (at least 25 bytes). */
static bool json_seal_text(const cJSON *obj, char *out, size_t size)
{
    char *text = cJSON_PrintUnformatted(obj);
    if (!text)
        return false;
    snprintf(out, size, "fnv1a64:%016llx",
             (unsigned long long)idm__fnv1a64_bytes(IDM__FNV_OFFSET, text, strlen(text)));
    free(text);
    return true;
}

idm_status idm__write_json_sealed(const char *path, cJSON *obj, const char *what)
{
    char seal[32];
    cJSON_DeleteItemFromObjectCaseSensitive(obj, IDM__JSON_SEAL_KEY);
    if (!json_seal_text(obj, seal, sizeof seal) || !cJSON_AddStringToObject(obj, IDM__JSON_SEAL_KEY, seal))
        return idm_fail(IDM_ERR_MEMORY, "out of memory sealing %s", path);
    return idm__write_json(path, obj, what);
}

int idm__json_seal_verify(cJSON *obj)
{
    if (!cJSON_IsObject(obj))
        return -1;
    cJSON *stored = cJSON_GetObjectItemCaseSensitive(obj, IDM__JSON_SEAL_KEY);
    if (!stored)
        return 0;
    if (!cJSON_IsString(stored) || stored != cJSON_GetArrayItem(obj, cJSON_GetArraySize(obj) - 1))
        return -1; /* the seal is a string, and the last member */
    cJSON *detached = cJSON_DetachItemViaPointer(obj, stored);
    char seal[32];
    const bool ok = json_seal_text(obj, seal, sizeof seal) && strcmp(seal, detached->valuestring) == 0;
    cJSON_AddItemToObject(obj, IDM__JSON_SEAL_KEY, detached);
    return ok ? 1 : -1;
}
