/* fileio.c - atomic output files (temp + fsync + rename) and whole-file helpers. */
#define _POSIX_C_SOURCE 200809L
#include "core/fileio.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int vc_file_same(const char *a, const char *b)
{
    struct stat sa, sb;
    if (stat(a, &sa) != 0 || stat(b, &sb) != 0)
        return 0;
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

vc_status vc_afile_open(vc_afile *f, const char *path, const char *const *inputs,
                        int n_inputs, vc_error *err)
{
    memset(f, 0, sizeof *f);
    if (strlen(path) >= sizeof f->path)
        return vc_error_set(err, VC_ERR_INPUT, path, 0, "output path too long");
    for (int i = 0; i < n_inputs; i++) {
        if (inputs[i] && vc_file_same(path, inputs[i]))
            return vc_error_set(err, VC_ERR_INPUT, path, 0,
                                "refusing to overwrite an input file (choose another output path)");
    }
    snprintf(f->path, sizeof f->path, "%s", path);
    /* Same directory as the target so rename() stays atomic; pid keeps
     * concurrent runs apart, O_EXCL refuses a stale collision. */
    snprintf(f->tmp, sizeof f->tmp, "%s.tmp%ld", path, (long)getpid());
    int fd = open(f->tmp, O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0 && errno == EEXIST) {
        unlink(f->tmp);
        fd = open(f->tmp, O_WRONLY | O_CREAT | O_EXCL, 0644);
    }
    if (fd < 0) {
        vc_status s = vc_error_set(err, VC_ERR_IO, path, 0, "cannot create output file: %s",
                                   strerror(errno));
        f->tmp[0] = '\0';
        return s;
    }
    f->fp = fdopen(fd, "w");
    if (!f->fp) {
        close(fd);
        unlink(f->tmp);
        f->tmp[0] = '\0';
        return vc_error_set(err, VC_ERR_IO, path, 0, "cannot open output stream");
    }
    return VC_OK;
}

vc_status vc_afile_commit(vc_afile *f, vc_error *err)
{
    if (!f->fp)
        return vc_error_set(err, VC_ERR_IO, f->path, 0, "output file is not open");
    int bad = ferror(f->fp);
    bad |= fflush(f->fp) != 0;
    bad |= fsync(fileno(f->fp)) != 0;
    bad |= fclose(f->fp) != 0;
    f->fp = NULL;
    if (bad) {
        int e = errno;
        unlink(f->tmp);
        f->tmp[0] = '\0';
        return vc_error_set(err, VC_ERR_IO, f->path, 0, "write failed: %s", strerror(e));
    }
    if (rename(f->tmp, f->path) != 0) {
        int e = errno;
        unlink(f->tmp);
        f->tmp[0] = '\0';
        return vc_error_set(err, VC_ERR_IO, f->path, 0, "cannot rename into place: %s",
                            strerror(e));
    }
    f->tmp[0] = '\0';
    return VC_OK;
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

vc_status vc_file_read_all(const char *path, char **out, size_t *len, vc_error *err)
{
    *out = NULL;
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return vc_error_set(err, VC_ERR_IO, path, 0, "cannot open: %s", strerror(errno));
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    if (!buf) {
        fclose(fp);
        return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    }
    for (;;) {
        if (n + 1 >= cap) {
            if (cap > ((size_t)1 << 40)) {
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
