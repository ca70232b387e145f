/* cmd_design.c - `vcoil design show DESIGN` and `vcoil design schema`. */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"

static const char USAGE[] =
    "usage: vcoil design show DESIGN [--set S.K=V]... [--json]\n"
    "       vcoil design schema [--markdown | --json]\n"
    "show: the effective design, each value with its unit and origin (file:line, default, --set)\n"
    "schema: every key with its unit, default, allowed range and meaning\n";

static void range_str(const vc_key *k, char *buf, int size)
{
    char a[64], b[64];
    if (k->type == VC_KEY_QTY) {
        const char *u = vc_dim_display_unit(k->dim);
        vc_units_format(k->min, u, a, sizeof a);
        vc_units_format(k->max, u, b, sizeof b);
        snprintf(buf, (size_t)size, "%s%s .. %s", k->min_open ? "> " : "", a, b);
    } else if (k->type == VC_KEY_INT) {
        snprintf(buf, (size_t)size, "%.0f .. %.0f", k->min, k->max);
    } else if (k->type == VC_KEY_ENUM) {
        snprintf(buf, (size_t)size, "%s", k->choices);
    } else {
        snprintf(buf, (size_t)size, "text");
    }
}

/* A '|' inside a Markdown table cell must be escaped. */
static void md_escape(const char *in, char *out, size_t size)
{
    size_t j = 0;
    for (; *in && j + 3 < size; in++) {
        if (*in == '|')
            out[j++] = '\\';
        out[j++] = *in;
    }
    out[j] = '\0';
}

static int schema(int markdown, int json)
{
    int n = vc_design_n_keys();
    if (json) {
        cJSON *arr = cJSON_CreateArray();
        for (int i = 0; i < n; i++) {
            const vc_key *k = vc_design_key(i);
            cJSON *o = cJSON_CreateObject();
            char r[160];
            range_str(k, r, sizeof r);
            cJSON_AddStringToObject(o, "section", k->section);
            cJSON_AddStringToObject(o, "key", k->name);
            cJSON_AddStringToObject(o, "unit", k->type == VC_KEY_QTY ? vc_dim_si_unit(k->dim) : "");
            cJSON_AddStringToObject(o, "dimension", k->type == VC_KEY_QTY ? vc_dim_str(k->dim) : "");
            if (k->def)
                cJSON_AddStringToObject(o, "default", k->def);
            else
                cJSON_AddNullToObject(o, "default");
            cJSON_AddStringToObject(o, "range", r);
            cJSON_AddStringToObject(o, "meaning", k->meaning);
            cJSON_AddItemToArray(arr, o);
        }
        return vc_cli_print_json(arr);
    }
    if (markdown) {
        puts("| key | unit | default | range | meaning |\n| --- | --- | --- | --- | --- |");
    }
    const char *sec = "";
    for (int i = 0; i < n; i++) {
        const vc_key *k = vc_design_key(i);
        char r[160];
        range_str(k, r, sizeof r);
        const char *unit = k->type == VC_KEY_QTY ? vc_dim_display_unit(k->dim) : "";
        const char *def = k->def ? k->def : "(required)";
        if (markdown) {
            char re[320], me[640];
            md_escape(r, re, sizeof re);
            md_escape(k->meaning, me, sizeof me);
            printf("| `%s.%s` | %s | %s | %s | %s |\n", k->section, k->name, unit[0] ? unit : "-",
                   def[0] ? def : "(empty)", re, me);
            continue;
        }
        if (strcmp(sec, k->section) != 0) {
            printf("%s[%s]\n", i ? "\n" : "", k->section);
            sec = k->section;
        }
        printf("  %-22s %-8s default %-16s range %-24s %s\n", k->name, unit[0] ? unit : "-",
               def[0] ? def : "(empty)", r, k->meaning);
    }
    return VC_EXIT_OK;
}

static int show(const char *path, const vc_cli_common *c)
{
    vc_design_file *df = NULL;
    int rc = vc_cli_load_design(path, c, &df);
    if (rc)
        return rc;
    int n = vc_design_n_keys();
    if (c->json) {
        cJSON *root = cJSON_CreateObject();
        cJSON_AddStringToObject(root, "design", path);
        for (int i = 0; i < n; i++) {
            const vc_key *k = vc_design_key(i);
            char name[96], val[VC_DESIGN_STR + 32], origin[600];
            snprintf(name, sizeof name, "%s.%s", k->section, k->name);
            cJSON *o = cJSON_CreateObject();
            vc_design_format(df, i, val, sizeof val);
            cJSON_AddStringToObject(o, "value", val);
            const void *f = (const char *)&df->d + k->offset;
            if (k->type == VC_KEY_QTY)
                vc_cli_json_num(o, "si", *(const double *)f);
            else if (k->type == VC_KEY_INT || k->type == VC_KEY_ENUM)
                cJSON_AddNumberToObject(o, "si", *(const int *)f);
            cJSON_AddStringToObject(o, "unit", k->type == VC_KEY_QTY ? vc_dim_si_unit(k->dim) : "");
            if (df->origin[i] == VC_ORIGIN_FILE)
                snprintf(origin, sizeof origin, "%s:%d", path, df->line[i]);
            else if (df->origin[i] == VC_ORIGIN_SET)
                snprintf(origin, sizeof origin, "--set #%d", df->line[i]);
            else
                snprintf(origin, sizeof origin, "default");
            cJSON_AddStringToObject(o, "origin", origin);
            cJSON_AddItemToObject(root, name, o);
        }
        vc_design_free(&df);
        return vc_cli_print_json(root);
    }
    const char *sec = "";
    printf("# effective design from %s\n", path);
    for (int i = 0; i < n; i++) {
        const vc_key *k = vc_design_key(i);
        char val[VC_DESIGN_STR + 32], origin[600];
        if (strcmp(sec, k->section) != 0) {
            printf("%s[%s]\n", i ? "\n" : "", k->section);
            sec = k->section;
        }
        vc_design_format(df, i, val, sizeof val);
        if (df->origin[i] == VC_ORIGIN_FILE)
            snprintf(origin, sizeof origin, "%s:%d", path, df->line[i]);
        else if (df->origin[i] == VC_ORIGIN_SET)
            snprintf(origin, sizeof origin, "--set #%d", df->line[i]);
        else
            snprintf(origin, sizeof origin, "default");
        char kv[VC_DESIGN_STR + 64];
        snprintf(kv, sizeof kv, "%s = %s", k->name, val);
        printf("%-40s ; %s\n", kv, origin);
    }
    vc_design_free(&df);
    return VC_EXIT_OK;
}

typedef struct {
    int markdown;
} design_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    (void)value;
    design_opts *o = user;
    if (strcmp(name, "--markdown") == 0)
        o->markdown = 1;
    return 0;
}

int vc_cli_design(int argc, char **argv)
{
    static const char *const flags[] = {"--markdown", NULL};
    vc_cli_common c;
    design_opts o = {0};
    int rc = vc_cli_parse(argc, argv, NULL, flags, &c, on_opt, &o);
    if (rc)
        return rc;
    if (c.help) {
        fputs(USAGE, stdout);
        return VC_EXIT_OK;
    }
    if (c.n_pos >= 1 && strcmp(c.pos[0], "schema") == 0 && c.n_pos == 1)
        return schema(o.markdown, c.json);
    if (c.n_pos == 2 && strcmp(c.pos[0], "show") == 0)
        return show(c.pos[1], &c);
    fputs(USAGE, stderr);
    return VC_EXIT_USAGE;
}
