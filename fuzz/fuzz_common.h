/* Shared by the fuzz harnesses: the input bytes as a file with a path.
 *
 * Each input is written to a new file (the previous one is unlinked first,
 * so every input gets a fresh inode and HDF5 never mistakes it for a file
 * it may still hold open) in /dev/shm when it is writable (memory, no disk
 * I/O), else $TMPDIR or /tmp. HDF5 resolves the real path of what it opens,
 * so an anonymous memfd under /proc/self/fd does not work. The file is
 * removed at exit. */
#ifndef IMPACTDEM_FUZZ_COMMON_H
#define IMPACTDEM_FUZZ_COMMON_H

#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

static char idm__fuzz_path[512];

static void idm__fuzz_cleanup(void)
{
    if (idm__fuzz_path[0])
        unlink(idm__fuzz_path);
}

/* The path of a file holding exactly `data` (aborts if it cannot be made:
 * the harness itself would be broken). */
static const char *idm__fuzz_file(const char *name, const uint8_t *data, size_t size)
{
    if (!idm__fuzz_path[0]) {
        const char *dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : getenv("TMPDIR");
        if (!dir || !dir[0])
            dir = "/tmp";
        snprintf(idm__fuzz_path, sizeof idm__fuzz_path, "%s/idm-fuzz-%ld-%s", dir, (long)getpid(), name);
        atexit(idm__fuzz_cleanup);
    }
    unlink(idm__fuzz_path);
    int fd = open(idm__fuzz_path, O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd < 0) {
        perror(idm__fuzz_path);
        abort();
    }
    size_t done = 0;
    while (done < size) {
        ssize_t k = write(fd, data + done, size - done);
        if (k <= 0) {
            perror(idm__fuzz_path);
            abort();
        }
        done += (size_t)k;
    }
    if (close(fd) != 0) {
        perror(idm__fuzz_path);
        abort();
    }
    return idm__fuzz_path;
}

#endif
