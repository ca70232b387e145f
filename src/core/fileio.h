/* fileio.h - atomic output files: write to a temporary beside the target, then rename. */
#ifndef VC_CORE_FILEIO_H
#define VC_CORE_FILEIO_H

#include <stdio.h>

#include "core/error.h"

/* An output file in progress. Nothing appears at `path` until vc_afile_commit
 * succeeds; vc_afile_abort (or a failed commit) removes the temporary. */
typedef struct {
    FILE *fp;                /* write through this */
    char path[1024];         /* final name */
    char tmp[1040];          /* temporary name in the same directory */
} vc_afile;

/* Open `path` for writing. Refuses (VC_ERR_INPUT) when `path` is the same file as
 * any of the `n_inputs` paths in `inputs` (a command never overwrites its input). */
vc_status vc_afile_open(vc_afile *f, const char *path, const char *const *inputs,
                        int n_inputs, vc_error *err);
/* Flush, fsync, close and rename. Checks every write error on the way. */
vc_status vc_afile_commit(vc_afile *f, vc_error *err);
/* Close and delete the temporary. Safe to call twice or after commit. */
void vc_afile_abort(vc_afile *f);

/* Whole-file helpers: write `len` bytes atomically; read a file into a
 * NUL-terminated malloc'd buffer (caller frees). */
vc_status vc_file_write_all(const char *path, const char *data, size_t len, vc_error *err);
vc_status vc_file_read_all(const char *path, char **out, size_t *len, vc_error *err);

/* 1 if the two paths name the same existing file (same device and inode). */
int vc_file_same(const char *a, const char *b);

/* Create a directory and its parents (like mkdir -p). */
vc_status vc_mkdir_p(const char *path, vc_error *err);

#endif
