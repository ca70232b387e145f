/* cli_common.c - option parsing, error printing, design loading, JSON output. */
#include "cli/cli.h"
#include "core/fileio.h"
#include "core/csv.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int vc_cli_exit_code(vc_status s)
{
    switch (s) {
    case VC_OK: return VC_EXIT_OK;
    case VC_ERR_USAGE: return VC_EXIT_USAGE;
    case VC_ERR_INPUT: return VC_EXIT_INPUT;
    case VC_ERR_IO: return VC_EXIT_INPUT;
    case VC_ERR_NUMERIC: return VC_EXIT_NUMERIC;
    case VC_ERR_CHECK: return VC_EXIT_CHECK;
    case VC_ERR_NOMEM:
    case VC_ERR_INTERNAL: return VC_EXIT_NUMERIC;
    }
    return VC_EXIT_NUMERIC;
}

int vc_cli_fail(const vc_error *err)
{
    char buf[1200];
    vc_error_format(err, buf, sizeof buf);
    fprintf(stderr, "vcoil: error: %s\n", buf);
    return vc_cli_exit_code(err->status);
}

int vc_cli_usage(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("vcoil: error: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputs(" (see --help)\n", stderr);
    va_end(ap);
    return VC_EXIT_USAGE;
}

void vc_cli_log(int level, const char *msg, void *user)
{
    (void)user;
    fprintf(stderr, "%s%s\n", level > 0 ? "vcoil: warning: " : "", msg);
}

static int in_list(const char *const *list, const char *s)
{
    for (; list && *list; list++)
        if (strcmp(*list, s) == 0)
            return 1;
    return 0;
}

int vc_cli_parse(int argc, char **argv, const char *const *own, const char *const *flags,
                 vc_cli_common *c, int (*on_opt)(const char *name, const char *value, void *user),
                 void *user)
{
    memset(c, 0, sizeof *c);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            c->help = 1;
            continue;
        }
        if (strcmp(a, "--json") == 0) {
            c->json = 1;
            continue;
        }
        if (strcmp(a, "--set") == 0 || strncmp(a, "--set=", 6) == 0) {
            const char *v = a[5] == '=' ? a + 6 : (i + 1 < argc ? argv[++i] : NULL);
            if (!v)
                return vc_cli_usage("--set needs section.key=value");
            if (c->n_sets == VC_CLI_MAX_SETS)
                return vc_cli_usage("too many --set options");
            c->sets[c->n_sets++] = v;
            continue;
        }
        if (a[0] == '-' && a[1] != '\0' && !(a[1] >= '0' && a[1] <= '9') && a[1] != '.') {
            char name[64];
            const char *eq = strchr(a, '=');
            size_t nl = eq ? (size_t)(eq - a) : strlen(a);
            if (nl >= sizeof name)
                return vc_cli_usage("unknown option '%s'", a);
            memcpy(name, a, nl);
            name[nl] = '\0';
            if (in_list(own, name)) {
                const char *v = eq ? eq + 1 : (i + 1 < argc ? argv[++i] : NULL);
                if (!v)
                    return vc_cli_usage("%s needs a value", name);
                if (on_opt(name, v, user) != 0)
                    return VC_EXIT_USAGE;
                continue;
            }
            if (!eq && in_list(flags, name)) {
                if (on_opt(name, NULL, user) != 0)
                    return VC_EXIT_USAGE;
                continue;
            }
            return vc_cli_usage("unknown option '%s' for %s", a, argv[0]);
        }
        if (c->n_pos == VC_CLI_MAX_POS)
            return vc_cli_usage("too many arguments");
        c->pos[c->n_pos++] = a;
    }
    return VC_EXIT_OK;
}

int vc_cli_begin(int argc, char **argv, const vc_cli_cmd *cmd, void *user, vc_cli_common *c,
                 vc_design_file **df)
{
    int rc = vc_cli_parse(argc, argv, cmd->own, cmd->flags, c, cmd->on_opt, user);
    if (rc)
        return rc;
    if (c->help) {
        fputs(cmd->usage, stdout);
        return VC_EXIT_OK;
    }
    if (c->n_pos < cmd->min_pos || c->n_pos > cmd->max_pos ||
        (cmd->required && !*cmd->required))
        return vc_cli_usage_text(cmd->usage);
    if (df && (rc = vc_cli_load_design(c->pos[0], c, df)) != 0)
        return rc;
    return VC_CLI_GO_ON;
}

int vc_cli_usage_text(const char *usage)
{
    fputs(usage, stderr);
    return VC_EXIT_USAGE;
}

int vc_cli_distinct_outputs(const char *const *names, const char *const *paths, int n)
{
    for (int a = 0; a < n; a++)
        for (int b = a + 1; b < n; b++)
            if (paths[a] && paths[b] && (strcmp(paths[a], paths[b]) == 0 || vc_file_same(paths[a], paths[b])))
                return vc_cli_usage("%s and %s name one file '%s' (two outputs, one path)", names[a],
                                    names[b], paths[b]);
    return 0;
}

int vc_cli_quantity(const char *name, const char *value, vc_dim dim, double *out)
{
    vc_error err;
    vc_error_clear(&err);
    if (vc_units_parse(value, dim, out, &err) != VC_OK) {
        fprintf(stderr, "vcoil: error: %s: %s\n", name, err.msg);
        return 1;
    }
    return 0;
}

int vc_cli_symmetry(const char *value, int *sym)
{
    vc_symmetry s;
    if (vc_symmetry_parse(value, &s) != VC_OK) {
        fprintf(stderr, "vcoil: error: --symmetry: '%s' is not quarter, half or full\n", value);
        return 1;
    }
    *sym = (int)s;
    return 0;
}

int vc_cli_ctl_opt(const char *name, const char *value, vc_ctl_opts *co)
{
    vc_error e;
    vc_error_clear(&e);
    if (strcmp(name, "--filter") == 0)
        return vc_cli_choice(vc_ctl_filter_parse(value, co, &e), &e);
    if (strcmp(name, "--law") == 0)
        return vc_cli_choice(vc_ctl_law_parse(value, &co->law, &e), &e);
    if (strcmp(name, "--no-dead-comp") == 0) {
        co->dead_comp = 0;
        return 0;
    }
    if (strcmp(name, "--kalman-q") != 0)
        return -1;
    char *end;
    co->kalman_q = strtod(value, &end);
    if (*end || !(co->kalman_q > 0)) {
        fprintf(stderr, "vcoil: error: --kalman-q: '%s' is not a positive number\n", value);
        return 1;
    }
    return 0;
}

int vc_cli_fail_design(vc_error *err, const char *design)
{
    if (err->file[0] == '\0')
        snprintf(err->file, sizeof err->file, "%s", design);
    return vc_cli_fail(err);
}

FILE *vc_cli_text(const vc_cli_common *c)
{
    return c->json ? stderr : stdout;
}

int vc_cli_done(vc_status st, const vc_error *err, cJSON *json)
{
    if (st != VC_OK) {
        cJSON_Delete(json);
        return vc_cli_fail(err);
    }
    return json ? vc_cli_print_json(json) : VC_EXIT_OK;
}

vc_status vc_cli_data_dir(char *out, size_t size, vc_error *err)
{
    char exe[VC_PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    exe[n > 0 ? n : 0] = '\0';
    return vc_path_data_dir(getenv("VCOIL_DATA"), n > 0 ? exe : NULL, out, size, err);
}

int vc_cli_choice(vc_status st, const vc_error *e)
{
    if (st == VC_OK)
        return 0;
    fprintf(stderr, "vcoil: error: %s\n", e->msg);
    return 1;
}

const char *vc_cli_default_action(char *buf, size_t size)
{
    char data[VC_PATH_MAX];
    vc_error err;
    vc_error_clear(&err);
    if (vc_cli_data_dir(data, sizeof data, &err) != VC_OK ||
        vc_path_join(data, "actions/grand.ini", buf, size, &err) != VC_OK)
        return NULL;
    return buf;
}

int vc_cli_load_design(const char *path, const vc_cli_common *c, vc_design_file **out)
{
    vc_error err;
    vc_error_clear(&err);
    char data[VC_PATH_MAX];
    vc_status s = vc_cli_data_dir(data, sizeof data, &err);
    if (s == VC_OK)
        s = vc_design_load_data(path, c->sets, c->n_sets, data, out, &err);
    if (s != VC_OK)
        return vc_cli_fail(&err);
    return VC_EXIT_OK;
}

/* JSON is UTF-8 (RFC 8259, 8.1): a byte that is not part of a valid sequence (a
 * Latin-1 file name, a --set value) is printed as U+FFFD, never passed through. */
static void put_utf8(const char *text, FILE *fp)
{
    const unsigned char *p = (const unsigned char *)text;
    while (*p) {
        unsigned c = *p;
        int n = c < 0x80 ? 0 : c >= 0xc2 && c <= 0xdf ? 1 : (c & 0xf0) == 0xe0 ? 2 : c >= 0xf0 && c <= 0xf4 ? 3 : -1;
        int ok = n >= 0;
        for (int k = 1; ok && k <= n; k++)
            ok = (p[k] & 0xc0) == 0x80;
        if (ok && n == 2)
            ok = !(c == 0xe0 && p[1] < 0xa0) && !(c == 0xed && p[1] >= 0xa0);
        if (ok && n == 3)
            ok = !(c == 0xf0 && p[1] < 0x90) && !(c == 0xf4 && p[1] >= 0x90);
        if (!ok) {
            fputs("\xef\xbf\xbd", fp);
            p++;
            continue;
        }
        fwrite(p, 1, (size_t)n + 1, fp);
        p += n + 1;
    }
    fputc('\n', fp);
}

int vc_cli_print_json(cJSON *root)
{
    char *text = cJSON_Print(root);
    cJSON_Delete(root);
    if (!text) {
        fprintf(stderr, "vcoil: error: out of memory printing JSON\n");
        return VC_EXIT_NUMERIC;
    }
    put_utf8(text, stdout);
    cJSON_free(text);
    return VC_EXIT_OK;
}

int vc_cli_sweep_parse(const char *spec, vc_sweep *sw)
{
    memset(sw, 0, sizeof *sw);
    const char *eq = strchr(spec, '=');
    const char *c1 = eq ? strchr(eq + 1, ':') : NULL;
    const char *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
    char from[64], to[64], *end;
    if (!eq || !c1 || !c2 || (size_t)(eq - spec) >= sizeof sw->key || c1 - eq - 1 >= 64 ||
        c2 - c1 - 1 >= 64)
        return vc_cli_usage("--sweep: '%s' is not SECTION.KEY=FROM:TO:STEPS", spec);
    memcpy(sw->key, spec, (size_t)(eq - spec));
    memcpy(from, eq + 1, (size_t)(c1 - eq - 1));
    from[c1 - eq - 1] = '\0';
    memcpy(to, c1 + 1, (size_t)(c2 - c1 - 1));
    to[c2 - c1 - 1] = '\0';
    long n = strtol(c2 + 1, &end, 10);
    if (*end || end == c2 + 1 || n < 1 || n > 1000)
        return vc_cli_usage("--sweep: '%s' wants 1..1000 steps", spec);
    sw->steps = (int)n;
    char *dot = strchr(sw->key, '.');
    if (!dot)
        return vc_cli_usage("--sweep: '%s' is not SECTION.KEY", sw->key);
    *dot = '\0';
    sw->index = vc_design_find(sw->key, dot + 1);
    *dot = '.';
    sw->name = dot + 1;
    if (sw->index < 0)
        return vc_cli_usage("--sweep: unknown design key '%s'", sw->key);
    const vc_key *k = vc_design_key(sw->index);
    vc_error err;
    vc_error_clear(&err);
    if (k->type == VC_KEY_INT) {
        sw->is_int = 1;
        sw->unit = "";
        sw->unit_scale = 1;
        sw->from = strtod(from, &end);
        int bad = *end != '\0' || end == from;
        sw->to = strtod(to, &end);
        if (bad || *end != '\0' || end == to)
            return vc_cli_usage("--sweep: %s takes integers, got '%s' and '%s'", sw->key, from, to);
        return 0;
    }
    if (k->type != VC_KEY_QTY)
        return vc_cli_usage("--sweep: %s is not a numeric design key", sw->key);
    if (vc_units_parse(from, k->dim, &sw->from, &err) != VC_OK ||
        vc_units_parse(to, k->dim, &sw->to, &err) != VC_OK)
        return vc_cli_usage("--sweep: %s: %s", sw->key, err.msg);
    sw->unit = vc_dim_display_unit(k->dim);
    sw->unit_scale = 1;
    sw->unit_offset = 0;
    if (sw->unit[0])
        vc_units_lookup(sw->unit, NULL, &sw->unit_scale, &sw->unit_offset);
    return 0;
}
