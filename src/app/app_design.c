/* app_design.c - the effective design (each value with its unit and origin) and the
 * schema (every key with its unit, default, range and meaning), as text and JSON. */
#include <stdio.h>
#include <string.h>

#include "app/app.h"
#include "core/units.h"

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

/* Where key i's value comes from: FILE:LINE, --set #N, default, or for a value
 * another key set, that key, its table and where it was given ("magnet.grade N52 in
 * data/materials/magnets.csv (d.ini:37)"). */
static void origin_str(const vc_design_file *df, const char *path, int i, char *buf, size_t size)
{
    if (df->origin[i] == VC_ORIGIN_FILE) {
        snprintf(buf, size, "%s:%d", path, df->line[i]);
    } else if (df->origin[i] == VC_ORIGIN_SET) {
        snprintf(buf, size, "--set #%d", df->line[i]);
    } else if (df->origin[i] == VC_ORIGIN_DERIVED && df->line[i] >= 0 &&
               df->line[i] < vc_design_n_keys() && df->origin[df->line[i]] != VC_ORIGIN_DERIVED) {
        int from = df->line[i];
        const vc_key *k = vc_design_key(from);
        char val[VC_DESIGN_STR + 32], where[600];
        vc_design_format(df, from, val, sizeof val);
        origin_str(df, path, from, where, sizeof where);
        /* the one derivation: magnet.grade's row of the grade table (core/design.c) */
        snprintf(buf, size, "%s.%s %.64s in %.300s/materials/magnets.csv (%.200s)", k->section, k->name, val,
                 df->d.files.data, where);
    } else {
        snprintf(buf, size, "default");
    }
}

cJSON *vc_app_schema_render_json(void)
{
    cJSON *arr = cJSON_CreateArray();
    for (int i = 0; i < vc_design_n_keys(); i++) {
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
    return arr;
}

void vc_app_schema_render_text(FILE *fp, int markdown)
{
    if (markdown)
        fputs("| key | unit | default | range | meaning |\n| --- | --- | --- | --- | --- |\n", fp);
    const char *sec = "";
    for (int i = 0; i < vc_design_n_keys(); i++) {
        const vc_key *k = vc_design_key(i);
        char r[160];
        range_str(k, r, sizeof r);
        const char *unit = k->type == VC_KEY_QTY ? vc_dim_display_unit(k->dim) : "";
        const char *def = k->def ? k->def : "(required)";
        if (markdown) {
            char re[320], me[640];
            md_escape(r, re, sizeof re);
            md_escape(k->meaning, me, sizeof me);
            fprintf(fp, "| `%s.%s` | %s | %s | %s | %s |\n", k->section, k->name, unit[0] ? unit : "-",
                    def[0] ? def : "(empty)", re, me);
            continue;
        }
        if (strcmp(sec, k->section) != 0) {
            fprintf(fp, "%s[%s]\n", i ? "\n" : "", k->section);
            sec = k->section;
        }
        fprintf(fp, "  %-22s %-8s default %-16s range %-24s %s\n", k->name, unit[0] ? unit : "-",
                def[0] ? def : "(empty)", r, k->meaning);
    }
}

cJSON *vc_app_design_render_json(const char *path, const vc_design_file *df)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "design", path);
    for (int i = 0; i < vc_design_n_keys(); i++) {
        const vc_key *k = vc_design_key(i);
        char name[96], val[VC_DESIGN_STR + 32], origin[600];
        snprintf(name, sizeof name, "%s.%s", k->section, k->name);
        cJSON *o = cJSON_CreateObject();
        vc_design_format(df, i, val, sizeof val);
        cJSON_AddStringToObject(o, "value", val);
        const void *f = (const char *)&df->d + k->offset;
        if (k->type == VC_KEY_QTY)
            vc_app_json_num(o, "si", *(const double *)f);
        else if (k->type == VC_KEY_INT || k->type == VC_KEY_ENUM)
            cJSON_AddNumberToObject(o, "si", *(const int *)f);
        cJSON_AddStringToObject(o, "unit", k->type == VC_KEY_QTY ? vc_dim_si_unit(k->dim) : "");
        origin_str(df, path, i, origin, sizeof origin);
        cJSON_AddStringToObject(o, "origin", origin);
        cJSON_AddItemToObject(root, name, o);
    }
    return root;
}

void vc_app_design_render_text(FILE *fp, const char *path, const vc_design_file *df)
{
    const char *sec = "";
    fprintf(fp, "# effective design from %s\n", path);
    for (int i = 0; i < vc_design_n_keys(); i++) {
        const vc_key *k = vc_design_key(i);
        char val[VC_DESIGN_STR + 32], origin[600];
        if (strcmp(sec, k->section) != 0) {
            fprintf(fp, "%s[%s]\n", i ? "\n" : "", k->section);
            sec = k->section;
        }
        vc_design_format(df, i, val, sizeof val);
        origin_str(df, path, i, origin, sizeof origin);
        char kv[VC_DESIGN_STR + 64];
        snprintf(kv, sizeof kv, "%s = %s", k->name, val);
        fprintf(fp, "%-40s ; %s\n", kv, origin);
    }
}
