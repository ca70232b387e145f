/* guard.c - inputs of the running command (by device and inode) and the temporary
 * files to remove on SIGINT/SIGTERM. The handler only calls unlink, signal, raise
 * (async-signal-safe, POSIX.1-2008 2.4.3) and reads slots published by a
 * sig_atomic_t flag after their name is complete. */
#define _POSIX_C_SOURCE 200809L
#include "core/guard.h"

#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

enum { N_INPUTS = 256, N_TMP = 64, TMP_LEN = 1100 };

/* dev and inode name the file; the status-change time tells a recycled inode (an
 * input deleted and a new file given its number) from the file that was read */
typedef struct {
    dev_t dev;
    ino_t ino;
    long long ctime_s, ctime_ns;
} file_id;

static int same_id(const file_id *f, const struct stat *st)
{
    return f->dev == st->st_dev && f->ino == st->st_ino && f->ctime_s == (long long)st->st_ctim.tv_sec &&
           f->ctime_ns == (long long)st->st_ctim.tv_nsec;
}

/* Process-wide by nature (see guard.h); nothing else in the program is. */
static file_id inputs[N_INPUTS];
static int n_inputs;
static char tmp_name[N_TMP][TMP_LEN];
static volatile sig_atomic_t tmp_used[N_TMP];

static void add_id(const struct stat *st)
{
    for (int i = 0; i < n_inputs; i++)
        if (same_id(&inputs[i], st))
            return;
    if (n_inputs < N_INPUTS) {
        inputs[n_inputs].dev = st->st_dev;
        inputs[n_inputs].ino = st->st_ino;
        inputs[n_inputs].ctime_s = (long long)st->st_ctim.tv_sec;
        inputs[n_inputs].ctime_ns = (long long)st->st_ctim.tv_nsec;
        n_inputs++;
    }
}

void vc_guard_input_fd(int fd)
{
    struct stat st;
    if (fd >= 0 && fstat(fd, &st) == 0)
        add_id(&st);
}

void vc_guard_input(const char *path)
{
    struct stat st;
    if (path && stat(path, &st) == 0)
        add_id(&st);
}

int vc_guard_is_input(const char *path)
{
    struct stat st;
    if (!path || stat(path, &st) != 0)
        return 0;
    for (int i = 0; i < n_inputs; i++)
        if (same_id(&inputs[i], &st))
            return 1;
    return 0;
}

vc_status vc_guard_output(const char *path, vc_error *err)
{
    struct stat st;
    if (!path || stat(path, &st) != 0)
        return VC_OK;
    if (!S_ISREG(st.st_mode))
        return vc_error_set(err, VC_ERR_INPUT, path, 0,
                            "not a regular file (outputs are written beside and renamed into "
                            "place: name a file)");
    for (int i = 0; i < n_inputs; i++)
        if (same_id(&inputs[i], &st))
            return vc_error_set(err, VC_ERR_INPUT, path, 0,
                                "refusing to overwrite an input of this command "
                                "(choose another output path)");
    return VC_OK;
}

void vc_guard_release(const char *path)
{
    struct stat st;
    if (!path || stat(path, &st) != 0)
        return;
    for (int i = 0; i < n_inputs; i++)
        if (same_id(&inputs[i], &st))
            inputs[i] = inputs[--n_inputs];
}

void vc_guard_reset_inputs(void)
{
    n_inputs = 0;
}

int vc_guard_tmp_add(const char *path)
{
    if (!path || strlen(path) >= TMP_LEN)
        return -1;
    for (int i = 0; i < N_TMP; i++) {
        if (tmp_used[i])
            continue;
        snprintf(tmp_name[i], TMP_LEN, "%s", path);
        tmp_used[i] = 1; /* published after the name is complete */
        return i;
    }
    return -1;
}

void vc_guard_tmp_done(int slot)
{
    if (slot >= 0 && slot < N_TMP)
        tmp_used[slot] = 0;
}

static void on_signal(int sig)
{
    for (int i = 0; i < N_TMP; i++)
        if (tmp_used[i])
            unlink(tmp_name[i]);
    signal(sig, SIG_DFL);
    raise(sig);
}

void vc_guard_install_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
}
