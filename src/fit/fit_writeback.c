/* fit_writeback.c - `fit --update`: the measured values written into
 * DESIGN.fitted.ini ([plant] and [control], [sensors] for hall, a Kf(x) table named by
 * plant.kfx for kfx), each key's comment naming the record, the date and the interval,
 * merged into an existing fitted copy so that fits accumulate, under the folder's
 * lock; the updated text must load as a design before it replaces the file. */
#define _DEFAULT_SOURCE /* flock(2) */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "fit/fit.h"
#include "core/csv.h"
#include "core/design.h"
#include "core/fileio.h"
#include "core/guard.h"

void vc_fit_param_display(const vc_fit_param *p, double *scale, const char **unit)
{
    *scale = 1.0;
    *unit = p->unit;
    if (strcmp(p->unit, "N_per_A") == 0)
        *unit = "N/A";
    else if (strcmp(p->unit, "H") == 0) {
        *scale = 1e3;
        *unit = "mH";
    } else if (strcmp(p->unit, "m") == 0) {
        *scale = 1e3;
        *unit = "mm";
    } else if (strcmp(p->unit, "s") == 0) {
        *scale = 1e6;
        *unit = "us";
    } else if (strcmp(p->unit, "m_per_V2") == 0) {
        *scale = 1e3;
        *unit = "mm/V^2";
    } else if (p->unit[0] == '\0') {
        *scale = 100.0;
        *unit = "%";
    }
}

/* Serialise read-modify-write of a .fitted.ini: an exclusive flock(2) on its
 * folder (the file itself is replaced by rename, so a lock on it would be lost
 * with the old inode). Returns the descriptor to close, -1 with err set. */
static int lock_folder(const char *path, vc_error *err)
{
    char dir[1100];
    const char *slash = strrchr(path, '/');
    if (slash)
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - path) > 0 ? (int)(slash - path) : 1, path);
    else
        snprintf(dir, sizeof dir, ".");
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) {
        vc_error_set(err, VC_ERR_IO, dir, 0, "cannot open the folder to lock it: %s",
                     strerror(errno));
        return -1;
    }
    int rc;
    do
        rc = flock(fd, LOCK_EX);
    while (rc != 0 && errno == EINTR);
    if (rc != 0) {
        vc_error_set(err, VC_ERR_IO, dir, 0, "cannot lock the folder: %s", strerror(errno));
        close(fd);
        return -1;
    }
    return fd;
}

/* `dir/name.fitted.ini` -> `dir/name.kfx.csv` (and the name alone for the key). */
static void kfx_table_path(const char *fitted, char *buf, size_t size, const char **base)
{
    size_t n = strlen(fitted);
    static const char suf[] = ".fitted.ini";
    if (n >= sizeof suf - 1 && strcmp(fitted + n - (sizeof suf - 1), suf) == 0)
        n -= sizeof suf - 1;
    snprintf(buf, size, "%.*s.kfx.csv", (int)n, fitted);
    const char *slash = strrchr(buf, '/');
    *base = slash ? slash + 1 : buf;
}

/* The fitted Kf(x) on 33 points over the measured stroke (the firmware puts it on
 * its own grid, control.h). */
static vc_status write_kfx_table(const char *path, const char *csv, const char *date,
                                 const vc_fit_result *r, vc_error *err)
{
    enum { NP = 33 };
    double data[NP * 2];
    for (int j = 0; j < NP; j++) {
        double x = r->kfx.x_min + (r->kfx.x_max - r->kfx.x_min) * j / (NP - 1);
        data[2 * j] = x;
        data[2 * j + 1] = vc_fit_kfx_eval(r, x);
        if (!(data[2 * j + 1] > 0) || !isfinite(data[2 * j + 1]))
            return vc_error_set(err, VC_ERR_NUMERIC, csv, 0,
                                "fitted Kf(x) is %g N/A at x = %g mm: no table written",
                                data[2 * j + 1], x * 1e3);
    }
    char comment[1400];
    snprintf(comment, sizeof comment,
             "vcoil fit kfx %s %s: Kf(x) polynomial of order %d (BIC) over the measured "
             "stroke %.4g..%.4g mm",
             csv, date, r->kfx.order, r->kfx.x_min * 1e3, r->kfx.x_max * 1e3);
    static const char *const names[2] = {"x_m", "Kf_N_per_A"};
    return vc_csv_write(path, comment, names, 2, data, NP, err);
}

/* The note of an updated key: the record, the date, the interval. */
static void key_note(const vc_fit_result *r, const char *key, const char *csv, const char *date,
                     double conf, char *note, size_t size)
{
    const char *name = strchr(key, '.') + 1;
    const vc_fit_param *p = NULL;
    for (int i = 0; i < r->n_params && !p; i++) {
        const char *pn = r->param[i].name;
        if ((strcmp(name, "kf") == 0 && strcmp(pn, "Kf") == 0) ||
            (strcmp(name, "l") == 0 && strcmp(pn, "L") == 0) ||
            (strcmp(name, "r") == 0 && strcmp(pn, r->r.have_temp ? "R_20degC" : "R") == 0) ||
            (strcmp(name, "hall_k") == 0 && strcmp(pn, "k") == 0) ||
            (strcmp(name, "hall_x0") == 0 && strcmp(pn, "x0") == 0))
            p = &r->param[i];
    }
    double s = 1.0;
    const char *u = "";
    if (p)
        vc_fit_param_display(p, &s, &u);
    int n = snprintf(note, size, "vcoil fit %s %s %s", vc_fit_kind_str(r->kind), csv, date);
    if (p && n > 0 && (size_t)n < size)
        n += snprintf(note + n, size - (size_t)n, ": %.3g %% interval [%.6g, %.6g] %s",
                      conf * 100.0, p->lo * s, p->hi * s, u);
    if (r->kind == VC_FIT_R && !r->r.have_temp && n > 0 && (size_t)n < size)
        snprintf(note + n, size - (size_t)n, "; no T_degC in the record: taken at 20 degC");
}

/* The update's date: the given stamp (--date), else now in UTC (ISO 8601). */
static void update_date(const char *stamp, char *date, size_t size)
{
    if (stamp) {
        snprintf(date, size, "%s", stamp);
        return;
    }
    time_t now = time(NULL);
    struct tm tm;
    if (!gmtime_r(&now, &tm) || !strftime(date, size, "%Y-%m-%dT%H:%M:%SZ", &tm))
        snprintf(date, size, "(no date)");
}

/* Sets the nk fitted keys (and plant.kfx = kfx_base when it is not NULL) in *text,
 * each with its note, and lists in res the values they replace. */
static vc_status edit_keys(const char *design, const char *csv, double conf, const vc_fit_result *r,
                           char **text, const char *const *keys, const double *values, int nk,
                           const char *kfx_base, const char *date, vc_fit_writeback *res,
                           vc_error *err)
{
    int total = nk + (kfx_base ? 1 : 0);
    char old_plant[200] = "";
    for (int k = 0; k < total; k++) {
        const char *key = k < nk ? keys[k] : "plant.kfx";
        char old[200] = "", old_note[300], note[600], val[1100];
        int had = vc_fit_ini_lookup(*text, key, old, sizeof old, old_note, sizeof old_note);
        /* control.X repeats plant.X: listed only when it held another value */
        int again = strncmp(key, "control.", 8) == 0 && strcmp(old_plant, old) == 0;
        if (strncmp(key, "plant.", 6) == 0)
            snprintf(old_plant, sizeof old_plant, "%s", had ? old : "");
        if (had && old[0] && strcmp(old, "auto") != 0 && !again &&
            res->n_replaced < VC_FIT_MAX_DESIGN_KEYS)
            snprintf(res->replaced[res->n_replaced++], sizeof res->replaced[0],
                     "%.20s = %.120s%s%.240s%s",
                     key, old, old_note[0] ? " (" : "", old_note, old_note[0] ? ")" : "");
        key_note(r, key, csv, date, conf, note, sizeof note);
        char *next;
        if (k < nk) {
            next = vc_fit_update_ini(*text, 1, &key, &values[k], note);
        } else {
            snprintf(val, sizeof val, "%s", kfx_base);
            const char *vp = val;
            next = vc_design_edit_ini(*text, 1, &key, &vp, note);
        }
        free(*text);
        *text = next;
        if (!next)
            return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory updating %s",
                                design);
    }
    return VC_OK;
}

/* The updated text must load as a design (named out) before it is written. */
static vc_status check_loads(const char *text, const char *out, vc_error *err)
{
    vc_design_file *chk = NULL;
    vc_status st = vc_design_new(&chk, err);
    if (st == VC_OK)
        st = vc_design_parse_string(chk, text, out, err);
    if (st == VC_OK)
        st = vc_design_check(chk, err);
    vc_design_free(&chk);
    if (st != VC_OK)
        vc_error_prefix(err, "updated design does not load: ");
    return st;
}

/* Writes text to out atomically. The original design is an input the command may not
 * overwrite; a fitted copy (out == design, or the base merged into) is read and replaced
 * on purpose: released from the output guard (core/guard.h); the record is not. */
static vc_status write_fitted(const char *text, const char *out, const char *design,
                              const char *csv, int merged, vc_error *err)
{
    vc_afile f;
    const char *inputs[2] = {csv, design};
    if (strcmp(out, design) == 0 || merged)
        vc_guard_release(out);
    vc_status st = vc_afile_open(&f, out, inputs, strcmp(out, design) == 0 ? 1 : 2, err);
    if (st == VC_OK) {
        fputs(text, f.fp);
        st = vc_afile_commit(&f, err);
    }
    return st;
}

vc_status vc_fit_write_update(const char *design, const char *csv, const char *date_stamp,
                              double confidence, const vc_fit_result *r, vc_fit_writeback *res,
                              vc_error *err)
{
    memset(res, 0, sizeof *res);
    const char *keys[VC_FIT_MAX_DESIGN_KEYS + 1];
    double values[VC_FIT_MAX_DESIGN_KEYS + 1];
    int nk = vc_fit_design_keys(r, keys, values);
    if (nk == 0 && r->kind == VC_FIT_HALL)
        return vc_error_set(err, VC_ERR_INPUT, csv, 0,
                            "--update: the fitted Hall k is not positive (x must grow with "
                            "U_front^2 - U_rear^2: are the front and rear sensors swapped?)");
    res->n_keys = nk;
    for (int k = 0; k < nk; k++) {
        res->keys[k] = keys[k];
        res->values[k] = values[k];
    }
    char date[40];
    update_date(date_stamp, date, sizeof date);
    char *out = res->fitted;
    vc_fit_update_path(design, out, sizeof res->fitted);
    int lfd = lock_folder(out, err);
    if (lfd < 0)
        return VC_ERR_IO;
    /* an existing fitted copy is the base: its other fitted keys stay */
    const char *base = design;
    struct stat sb;
    if (strcmp(out, design) != 0 && stat(out, &sb) == 0) {
        base = out;
        res->merged = 1;
    }
    char *text = NULL;
    vc_design_file *df = NULL;
    vc_status st = vc_design_load(base, NULL, 0, &df, err);
    vc_design_free(&df);
    if (st == VC_OK)
        st = vc_file_read_all(base, &text, NULL, err);
    const char *kfx_base = NULL;
    if (st == VC_OK && r->kind == VC_FIT_KFX) {
        kfx_table_path(out, res->kfx_table, sizeof res->kfx_table, &kfx_base);
        st = write_kfx_table(res->kfx_table, csv, date, r, err);
    }
    if (st == VC_OK)
        st = edit_keys(design, csv, confidence, r, &text, keys, values, nk, kfx_base, date, res, err);
    if (st == VC_OK)
        st = check_loads(text, out, err);
    if (st == VC_OK)
        st = write_fitted(text, out, design, csv, base == out, err);
    free(text);
    close(lfd);
    return st;
}
