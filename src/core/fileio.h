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
    char tmp[1100];          /* temporary name in the same directory */
    int slot;                /* its entry in the guard's table (core/guard.h) */
} vc_afile;

/* Open `path` for writing. Refuses (VC_ERR_INPUT) when `path` is the same file as
 * any of the `n_inputs` paths in `inputs` or any file this process has read through
 * vc_file_read_all / vc_file_open_input (the output guard, core/guard.h: a command
 * never overwrites its input). The temporary is removed on SIGINT/SIGTERM. */
vc_status vc_afile_open(vc_afile *f, const char *path, const char *const *inputs,
                        int n_inputs, vc_error *err);
/* Flush, fsync, close and rename. Checks every write error on the way. */
vc_status vc_afile_commit(vc_afile *f, vc_error *err);
/* Close and delete the temporary. Safe to call twice or after commit. */
void vc_afile_abort(vc_afile *f);

/* An output written by a library that opens the file itself (PLplot): refuses
 * `path` as vc_afile_open does and names a registered temporary `tmp` beside it
 * (ending in `suffix`) to write instead; vc_tmp_commit renames it into place after
 * `check(tmp)` (may be NULL) accepts the finished file, vc_tmp_abort removes it. */
typedef struct {
    char path[1024];
    char tmp[1120];
    int slot;
} vc_tmpout;
vc_status vc_tmp_begin(vc_tmpout *t, const char *path, const char *suffix, vc_error *err);
vc_status vc_tmp_commit(vc_tmpout *t, int (*check)(const char *tmp), vc_error *err);
void vc_tmp_abort(vc_tmpout *t);

/* Open an input for reading: refuses (VC_ERR_INPUT) anything but a regular file
 * before a read could block (a FIFO, a device, a directory), and records it with
 * the output guard. */
vc_status vc_file_open_input(const char *path, FILE **out, vc_error *err);

/* Whole-file helpers: write `len` bytes atomically; read a file (an input:
 * vc_file_open_input) into a NUL-terminated malloc'd buffer (caller frees; *len
 * counts the bytes, embedded NULs included). */
vc_status vc_file_write_all(const char *path, const char *data, size_t len, vc_error *err);
vc_status vc_file_read_all(const char *path, char **out, size_t *len, vc_error *err);

/* The one text reader (issue 27): vc_file_read_all, then at most VC_TEXT_MAX bytes
 * and every byte text (vc_text_check). `what` names the kind of file in messages
 * ("design", "tolerance file"). Lines have no length limit. */
enum { VC_TEXT_MAX = 64 << 20 };
vc_status vc_file_read_text(const char *path, const char *what, char **out, size_t *len,
                            vc_error *err);
/* VC_ERR_INPUT naming `name` and the line unless every byte of text[0..len) is text:
 * no NUL (C strings would end there), valid UTF-8 (RFC 3629: no overlong forms,
 * surrogates or code points above U+10FFFF), no control characters but tab, CR, LF. */
vc_status vc_text_check(const char *text, size_t len, const char *name, const char *what,
                        vc_error *err);

/* 1 if the two paths name the same existing file (same device and inode). */
int vc_file_same(const char *a, const char *b);

/* An output folder owned by vcoil (vcoil run -o DIR): usable when it does not exist
 * (created), is empty, or holds the marker file VC_OUTDIR_MARKER of an earlier run
 * (or the file `legacy` (may be NULL) of a run from before the marker);
 * any other folder is refused (VC_ERR_INPUT), so a run never mixes its files into a
 * user's. vc_outdir_end (complete 1) removes the files the earlier run wrote that
 * this one did not rewrite and lists this run's files in the marker; after a failed
 * run (complete 0) the marker keeps both lists, for the next run to clean. */
#define VC_OUTDIR_MARKER ".vcoil-run"
/* The folder's advisory lock (flock, held from vc_outdir_begin to vc_outdir_free): a
 * second command on the folder refuses (VC_ERR_INPUT) and names the holder's pid, which
 * the file holds. While a command works the marker's first line is "# incomplete",
 * and the earlier set's report.html and results.json are gone, so a killed command
 * never leaves a folder that looks complete; vc_outdir_end(complete 1) writes
 * "# complete". Subfolders do not make a folder used (a merge's shard folders). The
 * clean-up never removes a file this process read (core/guard.h). */
#define VC_OUTDIR_LOCK ".vcoil-lock"
typedef struct {
    char dir[1024];
    long long t0_sec, t0_nsec; /* the marker's mtime at the start: newer files are ours */
    char *old;                 /* the earlier run's list, one name a line (malloc'd) */
    int lock_fd;               /* the lock's descriptor (-1: none) */
} vc_outdir;
vc_status vc_outdir_begin(vc_outdir *od, const char *dir, const char *legacy, vc_error *err);
vc_status vc_outdir_end(vc_outdir *od, int complete, vc_error *err);
/* Frees od->old and releases the lock; safe after vc_outdir_end and on a zeroed struct
 * (lock_fd 0 is then taken for no lock only when old is NULL and dir is empty). */
void vc_outdir_free(vc_outdir *od);

/* Create a directory and its parents (like mkdir -p). */
vc_status vc_mkdir_p(const char *path, vc_error *err);

#endif
