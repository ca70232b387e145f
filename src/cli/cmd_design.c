/* cmd_design.c - `vcoil design show DESIGN` and `vcoil design schema`. */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"

static const char USAGE[] =
    "usage: vcoil design show DESIGN [--set S.K=V]... [--json]\n"
    "       vcoil design schema [--markdown | --json]\n"
    "show: the effective design, each value with its unit and origin (file:line, default, --set)\n"
    "schema: every key with its unit, default, allowed range and meaning\n";

static int show(const char *path, const vc_cli_common *c)
{
    vc_design_file *df = NULL;
    int rc = vc_cli_load_design(path, c, &df);
    if (rc)
        return rc;
    if (c->json) {
        rc = vc_cli_print_json(vc_app_design_render_json(path, df));
    } else {
        vc_app_design_render_text(stdout, path, df);
        rc = VC_EXIT_OK;
    }
    vc_design_free(&df);
    return rc;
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
    static const vc_cli_cmd cmd = {USAGE, NULL, flags, on_opt, 0, VC_CLI_MAX_POS, NULL};
    vc_cli_common c;
    design_opts o = {0};
    int rc = vc_cli_begin(argc, argv, &cmd, &o, &c, NULL);
    if (rc != VC_CLI_GO_ON)
        return rc;
    if (c.n_pos == 1 && strcmp(c.pos[0], "schema") == 0) {
        if (c.json)
            return vc_cli_print_json(vc_app_schema_render_json());
        vc_app_schema_render_text(stdout, o.markdown);
        return VC_EXIT_OK;
    }
    if (c.n_pos == 2 && strcmp(c.pos[0], "show") == 0)
        return show(c.pos[1], &c);
    return vc_cli_usage_text(USAGE);
}
