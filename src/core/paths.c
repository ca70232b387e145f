/* paths.c - design-relative and data-directory paths (see paths.h). */
#include "core/paths.h"

#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

void vc_path_dir(const char *path, char *out, size_t size)
{
    const char *slash = strrchr(path, '/');
    if (!slash) {
        snprintf(out, size, "%s", "");
        return;
    }
    int n = slash == path ? 1 : (int)(slash - path); /* keep the root's "/" */
    snprintf(out, size, "%.*s", n, path);
}

vc_status vc_path_join(const char *base, const char *rel, char *out, size_t size, vc_error *err)
{
    int n;
    if (rel[0] == '/' || base[0] == '\0')
        n = snprintf(out, size, "%s", rel);
    else if (base[strlen(base) - 1] == '/')
        n = snprintf(out, size, "%s%s", base, rel);
    else
        n = snprintf(out, size, "%s/%s", base, rel);
    if (n < 0 || (size_t)n >= size)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "path too long: %s/%s", base, rel);
    return VC_OK;
}

static int is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

/* dir holds shipped data when it has a materials/ folder */
static int holds_data(const char *dir)
{
    char m[VC_PATH_MAX];
    int n = snprintf(m, sizeof m, "%s/materials", dir);
    return n > 0 && (size_t)n < sizeof m && is_dir(m);
}

vc_status vc_path_data_dir(const char *override, const char *exe, char *out, size_t size,
                           vc_error *err)
{
    if (override && override[0]) {
        if (!is_dir(override))
            return vc_error_set(err, VC_ERR_INPUT, override, 0,
                                "VCOIL_DATA: not a directory");
        return vc_path_join("", override, out, size, err);
    }
    if (holds_data(VC_PATH_DATA_DEFAULT)) /* run from the source tree */
        return vc_path_join("", VC_PATH_DATA_DEFAULT, out, size, err);
    if (exe && strchr(exe, '/')) {
        char bin[VC_PATH_MAX], cand[VC_PATH_MAX];
        vc_path_dir(exe, bin, sizeof bin);
        static const char *const up[] = {"../share/vcoil", "../data"};
        for (int i = 0; i < 2; i++) {
            if (vc_path_join(bin, up[i], cand, sizeof cand, NULL) == VC_OK && holds_data(cand))
                return vc_path_join("", cand, out, size, err);
        }
    }
    return vc_path_join("", VC_PATH_DATA_DEFAULT, out, size, err);
}

vc_status vc_path_data_ref(const char *data_dir, const char *base, const char *kind,
                           const char *name, const char *ext, char *out, size_t size,
                           vc_error *err)
{
    if (strchr(name, '/'))
        return vc_path_join(base, name, out, size, err);
    int n = snprintf(out, size, "%s/%s/%s%s", data_dir, kind, name, ext);
    if (n < 0 || (size_t)n >= size)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "path too long: %s/%s/%s%s", data_dir,
                            kind, name, ext);
    return VC_OK;
}
