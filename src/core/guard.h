/* guard.h - the output guard: which files this process has read (an output may never
 * replace one of them) and which temporary files it has open (removed on SIGINT and
 * SIGTERM). docs/architecture.md, "Files": a process runs one command, so what it has
 * read is a property of the process; the two tables are the only process-wide state
 * and live here, fixed-size and lock-free, so the signal handler can read them. */
#ifndef VC_CORE_GUARD_H
#define VC_CORE_GUARD_H

#include "core/error.h"

/* Record `path` (an open descriptor's file: fd >= 0, else by stat) as an input of
 * the running command. A full table keeps the oldest entries (inputs are few). */
void vc_guard_input_fd(int fd);
void vc_guard_input(const char *path);

/* VC_ERR_INPUT naming `path` when it is the same file (device and inode) as an
 * input recorded above, or exists and is not a regular file (a device would be
 * replaced by the rename); VC_OK when it is not or does not exist yet. */
vc_status vc_guard_output(const char *path, vc_error *err);

/* 1 when `path` is (device, inode) a recorded input of the running command. */
int vc_guard_is_input(const char *path);

/* Forget one input: a command that updates its input in place on purpose (fit
 * --update of a .fitted.ini) says so here, right before it writes. */
void vc_guard_release(const char *path);

/* Forget every recorded input (tests that run several commands in one process). */
void vc_guard_reset_inputs(void);

/* A temporary file this process is writing: remembered until vc_guard_tmp_done, so
 * the signal handler can unlink it. Returns a slot (>= 0), -1 when the table is full
 * (the file is then simply not cleaned up on a signal). */
int vc_guard_tmp_add(const char *path);
void vc_guard_tmp_done(int slot);

/* Install the SIGINT/SIGTERM handler: unlink the registered temporaries, then die
 * of the signal (default action re-raised). Called once by main. */
void vc_guard_install_signals(void);

#endif
