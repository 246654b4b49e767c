/* Sealed files: a 512-byte header in front of an HDF5 image, with the file
 * size and a whole-file checksum, checked before HDF5 reads a byte. Used by
 * checkpoints (src/io/checkpoint.c) and bed files (src/io/bed_file.c);
 * layout in io_internal.h. HDF5 looks for its signature at offsets 0, 512,
 * 1024, ... and takes what comes before as a user block, so h5dump and h5py
 * still read a sealed file. */
#include "io/io_internal.h"

#include <errno.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

enum { OFF_VERSION = 24, OFF_SIZE = 32, OFF_SUM = 40, SUM_END = 48 };

static void put_le64(unsigned char *b, uint64_t v)
{
    for (int k = 0; k < 8; k++)
        b[k] = (unsigned char)(v >> (8 * k));
}

static uint64_t get_le64(const unsigned char *b)
{
    uint64_t v = 0;
    for (int k = 0; k < 8; k++)
        v |= (uint64_t)b[k] << (8 * k);
    return v;
}

/* FNV-1a 64 of the file with the checksum field zeroed, fed in pieces:
 * `offset` is where `data` starts in the file. */
static uint64_t seal_hash(uint64_t h, const unsigned char *data, size_t n, uint64_t offset)
{
    static const unsigned char zeros[8];
    for (size_t i = 0; i < n;) {
        uint64_t at = offset + i;
        if (at >= OFF_SUM && at < SUM_END) {
            h = idm__fnv1a64_bytes(h, zeros, 1);
            i++;
            continue;
        }
        size_t run = n - i;
        if (at < OFF_SUM && run > OFF_SUM - at)
            run = (size_t)(OFF_SUM - at);
        h = idm__fnv1a64_bytes(h, data + i, run);
        i += run;
    }
    return h;
}

void idm__seal_update(unsigned char *file, size_t size)
{
    put_le64(file + OFF_SIZE, (uint64_t)size);
    put_le64(file + OFF_SUM, seal_hash(IDM__FNV_OFFSET, file, size, 0));
}

void idm__seal_header(unsigned char *file, size_t size, const char *magic, uint64_t version)
{
    memset(file, 0, IDM__SEAL_HEADER_SIZE);
    memcpy(file, magic, strlen(magic));
    put_le64(file + OFF_VERSION, version);
    idm__seal_update(file, size);
}

int idm__seal_h5_image(hid_t h5, const char *magic, uint64_t version, unsigned char **out, size_t *out_size)
{
    *out = NULL;
    *out_size = 0;
    ssize_t h5size = H5Fget_file_image(h5, NULL, 0);
    if (h5size <= 0)
        return -1;
    size_t size = IDM__SEAL_HEADER_SIZE + (size_t)h5size;
    unsigned char *file = malloc(size);
    if (!file)
        return -2;
    if (H5Fget_file_image(h5, file + IDM__SEAL_HEADER_SIZE, (size_t)h5size) != h5size) {
        free(file);
        return -1;
    }
    idm__seal_header(file, size, magic, version);
    *out = file;
    *out_size = size;
    return 0;
}

bool idm__seal_check(const char *path, const char *magic, uint64_t version, idm__seal_info *s)
{
    memset(s, 0, sizeof *s);
    struct stat sb;
    if (stat(path, &sb) != 0) {
        s->problem = IDM__SEAL_OPEN;
        s->err = errno;
        return false;
    }
    s->mode = sb.st_mode;
    /* the input rule: a regular file, opened without blocking (file_rules.h) */
    FILE *f = S_ISREG(sb.st_mode) ? idm__input_fopen(path, "file") : NULL;
    if (!f) {
        s->problem = S_ISREG(sb.st_mode) ? IDM__SEAL_OPEN : IDM__SEAL_NOT_REGULAR;
        s->err = errno;
        return false;
    }
    unsigned char head[IDM__SEAL_HEADER_SIZE];
    if (fstat(fileno(f), &sb) != 0 || !S_ISREG(sb.st_mode)) {
        s->problem = IDM__SEAL_NOT_REGULAR;
        s->mode = sb.st_mode;
        goto out;
    }
    s->file_size = (uint64_t)sb.st_size;
    size_t got = fread(head, 1, sizeof head, f), mlen = strlen(magic);
    s->head_len = got < sizeof s->head ? got : sizeof s->head;
    memcpy(s->head, head, s->head_len);
    s->read = got;
    if (got == 0 || memcmp(head, magic, got < mlen ? got : mlen) != 0) {
        s->problem = IDM__SEAL_NO_MAGIC;
        goto out;
    }
    if (got < sizeof head) { /* the magic, or the start of it, then the end */
        s->problem = IDM__SEAL_SHORT;
        goto out;
    }
    s->version = get_le64(head + OFF_VERSION);
    s->size = get_le64(head + OFF_SIZE);
    s->stored = get_le64(head + OFF_SUM);
    if (s->version != version) {
        s->problem = IDM__SEAL_VERSION;
        goto out;
    }
    if (s->size != s->file_size) {
        s->problem = IDM__SEAL_SIZE;
        goto out;
    }
    uint64_t h = seal_hash(IDM__FNV_OFFSET, head, sizeof head, 0), offset = sizeof head;
    unsigned char buf[1 << 16];
    while ((got = fread(buf, 1, sizeof buf, f)) > 0) {
        h = seal_hash(h, buf, got, offset);
        offset += got;
    }
    s->read = offset;
    s->computed = h;
    if (ferror(f) || offset != s->size)
        s->problem = IDM__SEAL_READ;
    else if (h != s->stored)
        s->problem = IDM__SEAL_CHECKSUM;
out:
    fclose(f);
    return s->problem == IDM__SEAL_OK;
}

idm_status idm__seal_refuse(const char *path, const char *what, uint64_t version, const idm__seal_info *s)
{
    switch (s->problem) {
    case IDM__SEAL_OK:
        break;
    case IDM__SEAL_OPEN:
        return idm_fail(IDM_ERR_IO, "cannot open %s '%s': %s", what, path, strerror(s->err));
    case IDM__SEAL_NOT_REGULAR:
        return idm_fail(IDM_ERR_IO, "cannot read %s '%s': it is %s, not a regular file", what, path,
                        idm__file_kind(s->mode));
    case IDM__SEAL_NO_MAGIC:
        return idm_fail(IDM_ERR_FORMAT, "%s '%s' has no impactdem header: not a %s of format version %" PRIu64, what,
                        path, what, version);
    case IDM__SEAL_SHORT:
        return idm_fail(IDM_ERR_FORMAT, "%s '%s' is truncated (%" PRIu64 " bytes, shorter than its header)", what,
                        path, s->read);
    case IDM__SEAL_VERSION:
        return idm_fail(IDM_ERR_FORMAT, "%s '%s' has format version %" PRIu64 ", this program reads %" PRIu64, what,
                        path, s->version, version);
    case IDM__SEAL_SIZE:
        return idm_fail(IDM_ERR_FORMAT, "%s '%s' is %s: %" PRIu64 " bytes where its header says %" PRIu64, what, path,
                        s->file_size < s->size ? "truncated" : "longer than written", s->file_size, s->size);
    case IDM__SEAL_READ:
        return idm_fail(IDM_ERR_IO, "cannot read %s '%s': read %" PRIu64 " of %" PRIu64 " bytes", what, path, s->read,
                        s->size);
    case IDM__SEAL_CHECKSUM:
        return idm_fail(IDM_ERR_FORMAT, "%s '%s' fails its checksum (stored %016" PRIx64 ", content gives %016" PRIx64
                                        "): the file is corrupt",
                        what, path, s->stored, s->computed);
    }
    return IDM_OK;
}
