/* fileio.c - atomic output files (temp + fsync + rename) and whole-file helpers. */
#define _GNU_SOURCE /* getrandom, O_NOFOLLOW, O_CLOEXEC */
#include "core/fileio.h"
#include "core/guard.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

int vc_file_same(const char *a, const char *b)
{
    struct stat sa, sb;
    if (stat(a, &sa) != 0 || stat(b, &sb) != 0)
        return 0;
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

/* A temporary beside `path` that nobody can aim elsewhere: NAME.tmpPID.RANDOM[suffix]
 * (unguessable: 48 bits from getrandom, or the clock when that fails) created with
 * O_CREAT|O_EXCL|O_NOFOLLOW, so an existing file or a planted link makes the open fail
 * instead of being followed; a few fresh names are tried. Returns the fd or -1. */
static int create_tmp(const char *path, const char *suffix, char *tmp, size_t size)
{
    for (int tries = 0; tries < 8; tries++) {
        unsigned long long r = 0;
        if (getrandom(&r, sizeof r, 0) != (ssize_t)sizeof r) {
            struct timespec ts;
            clock_gettime(CLOCK_REALTIME, &ts);
            r = (unsigned long long)ts.tv_nsec * 0x9e3779b97f4a7c15ULL + (unsigned long long)tries;
        }
        if (snprintf(tmp, size, "%s.tmp%ld.%012llx%s", path, (long)getpid(), r & 0xffffffffffffULL,
                     suffix ? suffix : "") >= (int)size) {
            errno = ENAMETOOLONG;
            return -1;
        }
        int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
        if (fd >= 0 || errno != EEXIST)
            return fd;
    }
    return -1;
}

vc_status vc_afile_open(vc_afile *f, const char *path, const char *const *inputs,
                        int n_inputs, vc_error *err)
{
    memset(f, 0, sizeof *f);
    f->slot = -1;
    if (strlen(path) >= sizeof f->path)
        return vc_error_set(err, VC_ERR_INPUT, path, 0, "output path too long");
    vc_status g = vc_guard_output(path, err);
    if (g != VC_OK)
        return g;
    for (int i = 0; i < n_inputs; i++) {
        if (inputs[i] && vc_file_same(path, inputs[i]))
            return vc_error_set(err, VC_ERR_INPUT, path, 0,
                                "refusing to overwrite an input file (choose another output path)");
    }
    snprintf(f->path, sizeof f->path, "%s", path);
    /* Same directory as the target so rename() stays atomic */
    int fd = create_tmp(path, NULL, f->tmp, sizeof f->tmp);
    if (fd < 0) {
        vc_status s = vc_error_set(err, VC_ERR_IO, path, 0, "cannot create output file: %s",
                                   strerror(errno));
        f->tmp[0] = '\0';
        return s;
    }
    f->slot = vc_guard_tmp_add(f->tmp);
    f->fp = fdopen(fd, "w");
    if (!f->fp) {
        close(fd);
        unlink(f->tmp);
        f->tmp[0] = '\0';
        vc_guard_tmp_done(f->slot);
        f->slot = -1;
        return vc_error_set(err, VC_ERR_IO, path, 0, "cannot open output stream");
    }
    return VC_OK;
}

vc_status vc_afile_commit(vc_afile *f, vc_error *err)
{
    if (!f->fp)
        return vc_error_set(err, VC_ERR_IO, f->path, 0, "output file is not open");
    errno = 0;
    int bad = ferror(f->fp);
    bad |= fflush(f->fp) != 0;
    bad |= fsync(fileno(f->fp)) != 0;
    int e = errno;
    bad |= fclose(f->fp) != 0;
    if (!e)
        e = errno;
    f->fp = NULL;
    vc_status s = VC_OK;
    if (bad) {
        unlink(f->tmp);
        s = vc_error_set(err, VC_ERR_IO, f->path, 0, "write failed (the old file is kept): %s",
                         e ? strerror(e) : "stream error");
    } else if (rename(f->tmp, f->path) != 0) {
        e = errno;
        unlink(f->tmp);
        s = vc_error_set(err, VC_ERR_IO, f->path, 0, "cannot rename into place: %s",
                         strerror(e));
    }
    f->tmp[0] = '\0';
    vc_guard_tmp_done(f->slot);
    f->slot = -1;
    return s;
}

void vc_afile_abort(vc_afile *f)
{
    if (f->fp) {
        fclose(f->fp);
        f->fp = NULL;
    }
    if (f->tmp[0]) {
        unlink(f->tmp);
        f->tmp[0] = '\0';
    }
    vc_guard_tmp_done(f->slot);
    f->slot = -1;
}

vc_status vc_tmp_begin(vc_tmpout *t, const char *path, const char *suffix, vc_error *err)
{
    memset(t, 0, sizeof *t);
    t->slot = -1;
    if (strlen(path) >= sizeof t->path)
        return vc_error_set(err, VC_ERR_INPUT, path, 0, "output path too long");
    vc_status g = vc_guard_output(path, err);
    if (g != VC_OK)
        return g;
    snprintf(t->path, sizeof t->path, "%s", path);
    int fd = create_tmp(path, suffix, t->tmp, sizeof t->tmp);
    if (fd < 0) {
        int e = errno;
        t->tmp[0] = '\0';
        return vc_error_set(err, VC_ERR_IO, path, 0, "cannot create output file: %s", strerror(e));
    }
    close(fd);
    t->slot = vc_guard_tmp_add(t->tmp);
    return VC_OK;
}

vc_status vc_tmp_commit(vc_tmpout *t, int (*check)(const char *tmp), vc_error *err)
{
    vc_status s = VC_OK;
    if (!t->tmp[0])
        return vc_error_set(err, VC_ERR_IO, t->path, 0, "output file is not open");
    /* the library closed the file without telling us about write errors: fsync
     * reports a delayed one, `check` a truncated file */
    int fd = open(t->tmp, O_RDONLY);
    int bad = fd < 0 || fsync(fd) != 0;
    int e = errno;
    if (fd >= 0)
        close(fd);
    if (bad)
        s = vc_error_set(err, VC_ERR_IO, t->path, 0, "write failed (the old file is kept): %s",
                         strerror(e));
    else if (check && !check(t->tmp))
        s = vc_error_set(err, VC_ERR_IO, t->path, 0,
                         "write failed: the file came out incomplete (the old file is kept)");
    else if (rename(t->tmp, t->path) != 0)
        s = vc_error_set(err, VC_ERR_IO, t->path, 0, "cannot rename into place: %s",
                         strerror(errno));
    if (s != VC_OK)
        unlink(t->tmp);
    t->tmp[0] = '\0';
    vc_guard_tmp_done(t->slot);
    t->slot = -1;
    return s;
}

void vc_tmp_abort(vc_tmpout *t)
{
    if (t->tmp[0])
        unlink(t->tmp);
    t->tmp[0] = '\0';
    vc_guard_tmp_done(t->slot);
    t->slot = -1;
}

static vc_status open_regular(const char *path, FILE **out, int guard, vc_error *err)
{
    *out = NULL;
    /* O_NONBLOCK: opening a FIFO with no writer would wait; fstat then refuses it
     * before any read */
    int fd = open(path, O_RDONLY | O_NONBLOCK);
    if (fd < 0)
        return vc_error_set(err, VC_ERR_IO, path, 0, "cannot open: %s", strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        int dir = S_ISDIR(st.st_mode);
        close(fd);
        return vc_error_set(err, VC_ERR_INPUT, path, 0, "not a regular file (%s)",
                            dir ? "a directory" : "a FIFO, socket or device");
    }
    int fl = fcntl(fd, F_GETFL);
    if (fl != -1)
        fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    if (guard)
        vc_guard_input_fd(fd);
    FILE *fp = fdopen(fd, "rb");
    if (!fp) {
        close(fd);
        return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    }
    *out = fp;
    return VC_OK;
}

vc_status vc_file_write_all(const char *path, const char *data, size_t len, vc_error *err)
{
    vc_afile f;
    vc_status s = vc_afile_open(&f, path, NULL, 0, err);
    if (s != VC_OK)
        return s;
    if (len && fwrite(data, 1, len, f.fp) != len) {
        vc_afile_abort(&f);
        return vc_error_set(err, VC_ERR_IO, path, 0, "short write");
    }
    return vc_afile_commit(&f, err);
}

vc_status vc_file_open_input(const char *path, FILE **out, vc_error *err)
{
    return open_regular(path, out, 1, err);
}

static vc_status read_all(const char *path, char **out, size_t *len, int guard, vc_error *err)
{
    *out = NULL;
    FILE *fp;
    vc_status os = open_regular(path, &fp, guard, err);
    if (os != VC_OK)
        return os;
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    if (!buf) {
        fclose(fp);
        return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    }
    for (;;) {
        if (n + 1 >= cap) {
            if (cap > ((size_t)1 << 30)) { /* 1 GiB: no input of vcoil is near */
                free(buf);
                fclose(fp);
                return vc_error_set(err, VC_ERR_INPUT, path, 0, "file too large");
            }
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                fclose(fp);
                return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
            }
            buf = nb;
            cap *= 2;
        }
        size_t r = fread(buf + n, 1, cap - n - 1, fp);
        n += r;
        if (r == 0)
            break;
    }
    int bad = ferror(fp);
    fclose(fp);
    if (bad) {
        free(buf);
        return vc_error_set(err, VC_ERR_IO, path, 0, "read error");
    }
    buf[n] = '\0';
    *out = buf;
    if (len)
        *len = n;
    return VC_OK;
}

vc_status vc_file_read_all(const char *path, char **out, size_t *len, vc_error *err)
{
    return read_all(path, out, len, 1, err);
}

vc_status vc_text_check(const char *text, size_t len, const char *name, const char *what,
                        vc_error *err)
{
    const unsigned char *p = (const unsigned char *)text, *end = p + len;
    int line = 1;
    while (p < end) {
        unsigned c = *p;
        if (c == '\n') {
            line++;
            p++;
            continue;
        }
        if (c == 0)
            return vc_error_set(err, VC_ERR_INPUT, name, line,
                                "NUL byte in the %s (a binary or UTF-16 file?)", what);
        if (c < 0x20 || c == 0x7f) {
            if (c != '\t' && c != '\r')
                return vc_error_set(err, VC_ERR_INPUT, name, line,
                                    "control character 0x%02x in the %s", c, what);
            p++;
            continue;
        }
        if (c < 0x80) {
            p++;
            continue;
        }
        int n = c >= 0xc2 && c <= 0xdf ? 1 : (c & 0xf0) == 0xe0 ? 2 : c >= 0xf0 && c <= 0xf4 ? 3 : -1;
        int ok = n > 0 && end - p > n;
        for (int k = 1; ok && k <= n; k++)
            ok = (p[k] & 0xc0) == 0x80;
        if (ok && c == 0xe0)
            ok = p[1] >= 0xa0; /* overlong */
        if (ok && c == 0xed)
            ok = p[1] < 0xa0; /* UTF-16 surrogates */
        if (ok && c == 0xf0)
            ok = p[1] >= 0x90; /* overlong */
        if (ok && c == 0xf4)
            ok = p[1] < 0x90; /* above U+10FFFF */
        if (!ok)
            return vc_error_set(err, VC_ERR_INPUT, name, line,
                                "invalid UTF-8 (byte 0x%02x; save the file as UTF-8)", c);
        p += n + 1;
    }
    return VC_OK;
}

vc_status vc_file_read_text(const char *path, const char *what, char **out, size_t *len,
                            vc_error *err)
{
    size_t n = 0;
    vc_status s = read_all(path, out, &n, 1, err);
    if (s == VC_OK && n > VC_TEXT_MAX)
        s = vc_error_set(err, VC_ERR_INPUT, path, 0, "the %s is larger than %d MiB", what,
                         VC_TEXT_MAX >> 20);
    if (s == VC_OK)
        s = vc_text_check(*out, n, path, what, err);
    if (s != VC_OK) {
        free(*out);
        *out = NULL;
        return s;
    }
    if (len)
        *len = n;
    return VC_OK;
}

vc_status vc_mkdir_p(const char *path, vc_error *err)
{
    char buf[1024];
    if (snprintf(buf, sizeof buf, "%s", path) >= (int)sizeof buf)
        return vc_error_set(err, VC_ERR_INPUT, path, 0, "path too long");
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = '\0';
        if (mkdir(buf, 0755) != 0 && errno != EEXIST)
            return vc_error_set(err, VC_ERR_IO, buf, 0, "cannot create directory: %s",
                                strerror(errno));
        *p = '/';
    }
    if (mkdir(buf, 0755) != 0 && errno != EEXIST)
        return vc_error_set(err, VC_ERR_IO, buf, 0, "cannot create directory: %s",
                            strerror(errno));
    return VC_OK;
}

static int listed(const char *list, const char *name)
{
    size_t n = strlen(name);
    for (const char *p = list; p && *p;) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (len == n && memcmp(p, name, n) == 0)
            return 1;
        p += len + (e ? 1 : 0);
    }
    return 0;
}

static int newer(const struct stat *st, const vc_outdir *od)
{
    return (long long)st->st_mtim.tv_sec > od->t0_sec ||
           ((long long)st->st_mtim.tv_sec == od->t0_sec && (long long)st->st_mtim.tv_nsec >= od->t0_nsec);
}

/* Take DIR's lock (VC_OUTDIR_LOCK, flock LOCK_EX|LOCK_NB) and write our pid into it;
 * held by another process: VC_ERR_INPUT naming its pid. */
static vc_status lock_dir(vc_outdir *od, vc_error *err)
{
    char path[1100];
    snprintf(path, sizeof path, "%s/%s", od->dir, VC_OUTDIR_LOCK);
    int fd = open(path, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0)
        return vc_error_set(err, VC_ERR_IO, od->dir, 0, "cannot create the folder's lock: %s",
                            strerror(errno));
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        int e = errno;
        char pid[32] = "";
        ssize_t n = pread(fd, pid, sizeof pid - 1, 0);
        pid[n > 0 ? n : 0] = '\0';
        pid[strcspn(pid, "\n")] = '\0';
        close(fd);
        if (e == EWOULDBLOCK)
            return vc_error_set(err, VC_ERR_INPUT, od->dir, 0,
                                "the folder is in use by another vcoil command (pid %s): wait for it "
                                "or choose another folder", pid[0] ? pid : "?");
        return vc_error_set(err, VC_ERR_IO, od->dir, 0, "cannot lock the folder: %s", strerror(e));
    }
    char pid[32];
    int n = snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
    if (ftruncate(fd, 0) != 0 || pwrite(fd, pid, (size_t)n, 0) != n) {
        close(fd);
        return vc_error_set(err, VC_ERR_IO, od->dir, 0, "cannot write the folder's lock");
    }
    od->lock_fd = fd;
    return VC_OK;
}

/* 1 when DIR holds a file (a subfolder or our own lock does not count); -1: unreadable. */
static int dir_used(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return -1;
    int used = 0;
    for (struct dirent *e; !used && (e = readdir(d));) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..") || !strcmp(e->d_name, VC_OUTDIR_LOCK))
            continue;
        char p[2200];
        struct stat st;
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        used = lstat(p, &st) != 0 || !S_ISDIR(st.st_mode);
    }
    closedir(d);
    return used;
}

/* The earlier set's report.html and results.json go first: a command killed after this
 * leaves no folder that looks complete (the marker says "# incomplete" meanwhile). */
static void drop_complete_set(const vc_outdir *od)
{
    static const char *const SET[] = {"report.html", "results.json", "study.json"};
    for (size_t k = 0; k < sizeof SET / sizeof SET[0]; k++) {
        char p[1100];
        snprintf(p, sizeof p, "%s/%s", od->dir, SET[k]);
        if (listed(od->old, SET[k]) && !vc_guard_is_input(p))
            unlink(p);
    }
}

vc_status vc_outdir_begin(vc_outdir *od, const char *dir, const char *legacy, vc_error *err)
{
    memset(od, 0, sizeof *od);
    od->lock_fd = -1;
    if (snprintf(od->dir, sizeof od->dir, "%s", dir) >= (int)sizeof od->dir)
        return vc_error_set(err, VC_ERR_INPUT, dir, 0, "path too long");
    char marker[1100];
    snprintf(marker, sizeof marker, "%s/%s", dir, VC_OUTDIR_MARKER);
    struct stat st;
    if (stat(dir, &st) == 0) {
        if (!S_ISDIR(st.st_mode))
            return vc_error_set(err, VC_ERR_INPUT, dir, 0, "not a folder");
    } else {
        vc_status s = vc_mkdir_p(dir, err);
        if (s != VC_OK)
            return s;
    }
    vc_status s = lock_dir(od, err); /* before anything is looked at */
    if (s != VC_OK)
        return s;
    if (lstat(marker, &st) == 0) {
        if (!S_ISREG(st.st_mode))
            return vc_error_set(err, VC_ERR_INPUT, marker, 0, "not a regular file");
        s = read_all(marker, &od->old, NULL, 0, err); /* ours, not an input */
        if (s != VC_OK)
            return s;
    } else {
        char lg[1100];
        snprintf(lg, sizeof lg, "%s/%s", dir, legacy ? legacy : "");
        /* a run from before the marker existed: kept, nothing known to clean */
        int earlier_run = legacy && stat(lg, &st) == 0;
        int used = earlier_run ? 0 : dir_used(dir);
        if (used < 0)
            return vc_error_set(err, VC_ERR_IO, dir, 0, "cannot read the folder: %s", strerror(errno));
        if (used)
            return vc_error_set(err, VC_ERR_INPUT, dir, 0,
                                "the folder holds files of something else than a vcoil run "
                                "(no %s): choose a new or empty folder", VC_OUTDIR_MARKER);
    }
    drop_complete_set(od);
    /* the marker's new mtime is the filesystem's clock at the start */
    const char *old = od->old ? od->old : "";
    if (strncmp(old, "# ", 2) == 0) /* the earlier state line is replaced */
        old = strchr(old, '\n') ? strchr(old, '\n') + 1 : "";
    size_t n = strlen(old);
    char *txt = malloc(n + 16);
    if (!txt)
        return vc_error_set(err, VC_ERR_NOMEM, dir, 0, "out of memory");
    memcpy(txt, "# incomplete\n", 13);
    memcpy(txt + 13, old, n + 1);
    s = vc_file_write_all(marker, txt, strlen(txt), err);
    free(txt);
    if (s != VC_OK)
        return s;
    if (stat(marker, &st) != 0)
        return vc_error_set(err, VC_ERR_IO, marker, 0, "cannot stat: %s", strerror(errno));
    od->t0_sec = (long long)st.st_mtim.tv_sec;
    od->t0_nsec = (long long)st.st_mtim.tv_nsec;
    return VC_OK;
}

vc_status vc_outdir_end(vc_outdir *od, int complete, vc_error *err)
{
    DIR *d = opendir(od->dir);
    if (!d)
        return vc_error_set(err, VC_ERR_IO, od->dir, 0, "cannot read the folder: %s",
                            strerror(errno));
    size_t cap = 1024, n;
    char *list = malloc(cap);
    if (!list) {
        closedir(d);
        return vc_error_set(err, VC_ERR_NOMEM, od->dir, 0, "out of memory");
    }
    /* the state line first: a failed command's folder stays marked incomplete */
    n = (size_t)snprintf(list, cap, "%s", complete ? "# complete\n" : "# incomplete\n");
    vc_status s = VC_OK;
    for (struct dirent *e; s == VC_OK && (e = readdir(d));) {
        const char *nm = e->d_name;
        if (nm[0] == '.' && (!nm[1] || strcmp(nm, "..") == 0 || strcmp(nm, VC_OUTDIR_MARKER) == 0 ||
                             strcmp(nm, VC_OUTDIR_LOCK) == 0))
            continue;
        char path[2200];
        snprintf(path, sizeof path, "%s/%s", od->dir, nm);
        struct stat st;
        if (lstat(path, &st) != 0 || !S_ISREG(st.st_mode))
            continue;
        int ours = newer(&st, od), before = listed(od->old, nm);
        if (!ours && before && complete && !vc_guard_is_input(path)) {
            unlink(path); /* the earlier run's, not rewritten: stale (never one we read) */
            continue;
        }
        if (!ours && !before)
            continue; /* not a run's file: left alone, not listed */
        size_t len = strlen(nm);
        if (n + len + 2 > cap) {
            char *nb = realloc(list, cap = 2 * (n + len + 2));
            if (!nb) {
                s = vc_error_set(err, VC_ERR_NOMEM, od->dir, 0, "out of memory");
                break;
            }
            list = nb;
        }
        memcpy(list + n, nm, len);
        n += len;
        list[n++] = '\n';
        list[n] = '\0';
    }
    closedir(d);
    if (s == VC_OK) {
        char marker[1100];
        snprintf(marker, sizeof marker, "%s/%s", od->dir, VC_OUTDIR_MARKER);
        s = vc_file_write_all(marker, list, n, err);
    }
    free(list);
    return s;
}

void vc_outdir_free(vc_outdir *od)
{
    free(od->old);
    od->old = NULL;
    if (od->lock_fd > 0 || (od->lock_fd == 0 && od->dir[0])) {
        close(od->lock_fd); /* releases the flock */
        od->lock_fd = -1;
    }
}
