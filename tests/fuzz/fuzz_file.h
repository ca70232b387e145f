/* fuzz_file.h - for the harnesses of path-based readers: the input bytes written to
 * one temporary file (its name fixed for the run), so the reader sees a regular file
 * exactly as a command would. */
#ifndef VC_FUZZ_FILE_H
#define VC_FUZZ_FILE_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Write data to the file `path` (replaced). Returns 0 when written. */
static inline int vc_fuzz_write(const char *path, const uint8_t *data, size_t size)
{
    FILE *fp = fopen(path, "wb");
    if (!fp)
        return -1;
    size_t w = size ? fwrite(data, 1, size, fp) : 0;
    return fclose(fp) == 0 && w == size ? 0 : -1;
}

/* A folder of this process under $TMPDIR (or /tmp), made once: dir gets its name. */
static inline int vc_fuzz_dir(char *dir, size_t n)
{
    const char *t = getenv("TMPDIR");
    snprintf(dir, n, "%s/vc_fuzz_%ld", t && *t ? t : "/tmp", (long)getpid());
    char cmd[600];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

#endif
