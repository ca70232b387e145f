/* cmd_fit.c - `vcoil fit KIND FILE.csv` and `vcoil fit compare`: bench fits (paper 3.1). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"

int vc_cli_fit(int argc, char **argv);

static const char USAGE[] =
    "usage: vcoil fit KIND FILE.csv [--json] [--plot F.png] [--update DESIGN] [options]\n"
    "       vcoil fit compare KF.csv DYNAMIC.csv [--kf-columns MAP] [--dynamic-columns MAP]\n"
    "                         [--json] [options]\n"
    "Bench fits of a built actuator (paper 3.1) with 95 % intervals. KIND and its columns\n"
    "(any order, extra columns allowed):\n"
    "  kf       i_A,F_N            F = Kf i + F0, outliers rejected (bisquare)\n"
    "  r        i_A,V_V[,T_degC]   V = R i + V0; with T_degC also R at 20 degC\n"
    "  l        t_s,V_V,i_A        blocked-coil voltage step: i = (V/R)(1 - exp(-(t-t0) R/L))\n"
    "  dynamic  t_s,V_V,i_A,x_m    V = R i + L di/dt + Kf dx/dt (eq. 4), regression-filter\n"
    "                              derivatives; warns when the record is poorly conditioned\n"
    "  kfx      x_m,i_A,F_N        Kf(x) polynomial, order by BIC: centre, loss at the stroke\n"
    "                              ends, the stroke limit where Kf falls to --limit of the centre\n"
    "  hall     x_m,U_front_V,U_rear_V  x = k (U_front^2 - U_rear^2) + x0 (eq. 2), deviation\n"
    "                              from linearity in % of range, and a higher-order map\n"
    "  compare  Kf from force (kf) against Kf from back-EMF (dynamic), 1 N/A = 1 V s/m\n"
    "options:\n"
    "  --json              JSON on stdout (SI, unit in each key), the summary on stderr\n"
    "  --plot F.png        data, fit and residuals (.png, .svg or .pdf)\n"
    "  --update DESIGN     write DESIGN.fitted.ini with the measured kf / r / l set in\n"
    "                      [plant] and [control], hall's k and x0 in [sensors], kfx's\n"
    "                      Kf(x) as a table DESIGN.kfx.csv that plant.kfx names. The\n"
    "                      original is never changed; an existing DESIGN.fitted.ini is\n"
    "                      merged into (other fitted keys kept, replaced ones listed),\n"
    "                      each value commented with its record and date\n"
    "  --sep S             the record's separator: ',', ';' or 'tab' (default: detected)\n"
    "  --columns MAP       map the record's columns: i_A=Current,F_N=Force; a unit in\n"
    "                      the key (i_mA=Current) or in the name (\"Current (mA)\") scales\n"
    "                      it. Without it, i_mA, \"i (mA)\", \"Current (mA)\" or a name\n"
    "                      over a units row are also found\n"
    "  --kf-columns MAP, --dynamic-columns MAP\n"
    "                      compare: the map of the kf record and of the dynamic record\n"
    "                      (default: --columns for both)\n"
    "  --header-row N      the header is line N (default: the line above the first data\n"
    "                      rows or their units row, after any metadata block)\n"
    "  --confidence P      interval level (default 0.95)\n"
    "  --no-robust         keep every point (no outlier rejection)\n"
    "  --window N          dynamic: filter window in samples (odd; default about 1 ms)\n"
    "  --cond-warn C       dynamic: warn above this condition number (default 30)\n"
    "  --max-order N       kfx: highest polynomial order tried (default 6)\n"
    "  --limit F           kfx: stroke-limit fraction of the centre Kf (default 0.82)\n"
    "  --order N           hall: order of the higher-order map (default: BIC over 2..5)\n"
    "  --alpha A           r: temperature coefficient in 1/K (default copper, 0.00393)\n"
    "Records are read as instruments write them: a metadata block before the header, a\n"
    "UTF-8 BOM, quoted fields, ';' with decimal commas, tabs, a units row under the\n"
    "header, trailing separators, #, % or // comments, timestamps (ISO 8601 date-times,\n"
    "hh:mm:ss.s; counted from the first row), units such as kgf, lbf, mN, mA, mV, degF,\n"
    "in (docs/fit.md, \"Bench files\").\n"
    "exit codes: 0 ok, 1 usage, 2 bad input (file:line), 3 the fit did not converge\n";

typedef struct {
    vc_fit_options fo;
    const char *plot;
    const char *update;
    vc_fit_record_opts rec;
    const char *kf_columns, *dyn_columns; /* compare: a map per record */
} fit_cli;

static int parse_num(const char *name, const char *value, double lo, double hi, double *out)
{
    char *end = NULL;
    double v = strtod(value, &end);
    if (!end || *end != '\0' || !(v >= lo && v <= hi)) {
        fprintf(stderr, "vcoil: error: %s %s (expected a number in [%g, %g])\n", name, value, lo,
                hi);
        return 1;
    }
    *out = v;
    return 0;
}

static int on_opt(const char *name, const char *value, void *user)
{
    fit_cli *o = user;
    double v = 0.0;
    if (strcmp(name, "--plot") == 0)
        o->plot = value;
    else if (strcmp(name, "--update") == 0)
        o->update = value;
    else if (strcmp(name, "--columns") == 0)
        o->rec.columns = value;
    else if (strcmp(name, "--kf-columns") == 0)
        o->kf_columns = value;
    else if (strcmp(name, "--dynamic-columns") == 0)
        o->dyn_columns = value;
    else if (strcmp(name, "--header-row") == 0) {
        if (parse_num(name, value, 1, 1e6, &v))
            return 1;
        if (v != floor(v)) {
            fprintf(stderr, "vcoil: error: --header-row %s (expected a line number)\n", value);
            return 1;
        }
        o->rec.header_row = (int)v;
    }
    else if (strcmp(name, "--sep") == 0) {
        if (strcmp(value, ",") == 0 || strcmp(value, ";") == 0)
            o->rec.sep = value[0];
        else if (strcmp(value, "tab") == 0 || strcmp(value, "\t") == 0 || strcmp(value, "\\t") == 0)
            o->rec.sep = '\t';
        else {
            fprintf(stderr, "vcoil: error: --sep '%s' (expected ',', ';' or tab)\n", value);
            return 1;
        }
    } else if (strcmp(name, "--no-robust") == 0)
        o->fo.robust = 0;
    else if (strcmp(name, "--confidence") == 0) {
        if (parse_num(name, value, 0.5, 0.9999, &o->fo.confidence))
            return 1;
    } else if (strcmp(name, "--window") == 0) {
        if (parse_num(name, value, 5, 255, &v))
            return 1;
        o->fo.filter_window = (int)v;
    } else if (strcmp(name, "--cond-warn") == 0) {
        if (parse_num(name, value, 1, 1e12, &o->fo.cond_warn))
            return 1;
    } else if (strcmp(name, "--max-order") == 0) {
        if (parse_num(name, value, 0, VC_FIT_MAX_ORDER, &v))
            return 1;
        o->fo.kfx_max_order = (int)v;
    } else if (strcmp(name, "--limit") == 0) {
        if (parse_num(name, value, 0.01, 0.999, &o->fo.kfx_limit))
            return 1;
    } else if (strcmp(name, "--order") == 0) {
        if (parse_num(name, value, 1, VC_FIT_MAX_ORDER, &v))
            return 1;
        o->fo.hall_order = (int)v;
    } else if (strcmp(name, "--alpha") == 0) {
        if (parse_num(name, value, 0, 0.1, &o->fo.alpha_per_K))
            return 1;
    }
    return 0;
}

/* How a parameter is shown to people: scale and unit. */
static int cmd_compare(const vc_cli_common *c, const fit_cli *o)
{
    if (c->n_pos != 3)
        return vc_cli_usage_text(USAGE);
    if (o->plot || o->update)
        return vc_cli_usage("fit compare takes no --plot or --update");
    vc_app_fit_compare_opts co = {c->pos[1], c->pos[2], o->fo, o->rec, o->rec};
    if (o->kf_columns)
        co.rec.columns = o->kf_columns;
    if (o->dyn_columns)
        co.rec_emf.columns = o->dyn_columns;
    vc_app_fit_compare_result r;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_app_fit_compare(&co, &r, &err);
    if (st == VC_OK)
        vc_app_fit_compare_render_text(vc_cli_text(c), &co, &r);
    int rc = vc_cli_done(st, &err, st == VC_OK && c->json ? vc_app_fit_compare_render_json(&co, &r) : NULL);
    vc_app_fit_compare_free(&r);
    return rc;
}

static int cmd_fit(const vc_cli_common *c, const fit_cli *o, vc_fit_kind kind)
{
    vc_app_fit_opts fo = {kind, c->pos[1], o->fo, o->plot, o->update, o->rec, NULL};
    vc_app_fit_result r;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_app_fit(&fo, &r, &err);
    if (r.r) /* the fit ran: its summary also when the plot or the update failed */
        vc_app_fit_render_text(vc_cli_text(c), &fo, &r);
    int rc = vc_cli_done(st, &err, st == VC_OK && c->json ? vc_app_fit_render_json(&fo, &r) : NULL);
    vc_app_fit_free(&r);
    return rc;
}

int vc_cli_fit(int argc, char **argv)
{
    static const char *const own[] = {"--plot", "--update", "--confidence", "--window",
                                      "--cond-warn", "--max-order", "--limit", "--order",
                                      "--alpha", "--sep", "--columns", "--kf-columns",
                                      "--dynamic-columns", "--header-row", NULL};
    static const char *const flags[] = {"--no-robust", NULL};
    static const vc_cli_cmd cmd = {USAGE, own, flags, on_opt, 0, VC_CLI_MAX_POS, NULL};
    vc_cli_common c;
    fit_cli o;
    memset(&o, 0, sizeof o);
    vc_fit_options_default(&o.fo);
    o.fo.log = vc_cli_log;
    int rc = vc_cli_begin(argc, argv, &cmd, &o, &c, NULL);
    if (rc != VC_CLI_GO_ON)
        return rc;
    if (c.n_sets > 0)
        return vc_cli_usage("fit reads no design: --set does not apply");
    if (c.n_pos < 1)
        return vc_cli_usage_text(USAGE);
    if (strcmp(c.pos[0], "compare") == 0)
        return cmd_compare(&c, &o);
    int kind = vc_fit_kind_parse(c.pos[0]);
    if (kind < 0)
        return vc_cli_usage("unknown fit kind '%s' (kf, r, l, dynamic, kfx, hall or compare)",
                            c.pos[0]);
    if (c.n_pos != 2)
        return vc_cli_usage_text(USAGE);
    if (o.kf_columns || o.dyn_columns)
        return vc_cli_usage("--kf-columns and --dynamic-columns are for fit compare (use --columns)");
    return cmd_fit(&c, &o, (vc_fit_kind)kind);
}
