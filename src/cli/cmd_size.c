/* cmd_size.c - `vcoil size DESIGN`: the presizing of paper 2.5.1 (Table 1) with
 * Ipopt and NLopt, the turns and wire choice of 2.6, sweeps and the Pareto front. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"

static const char USAGE[] =
    "usage: vcoil size DESIGN [--profile F]... [--optimizer nlopt|ipopt|both] [--plot MAP.png]\n"
    "                  [--history H.png] [--sweep SECTION.KEY=FROM:TO:STEPS] [--pareto N]\n"
    "                  [--csv F.csv] [--field analytic|fem] [--write SIZED.ini] [--set S.K=V]... [--json]\n"
    "Minimises the Joule energy E_j = int R i^2 dt over the bundle height h_b and thickness\n"
    "l_b (paper 2.5.1) for each profile alone and for all together (optim.objective), under\n"
    "the width and mass constraints and the [limits] a design sets; then picks the wire and\n"
    "turns that keep the drive's voltage and current with the largest margin (paper 2.6).\n"
    "--profile F   a CSV profile or a built-in kind (default: optim.profiles)\n"
    "--plot F      E_j over (h_b, l_b) with the constraint boundaries and both optima\n"
    "--history F   the convergence history of both solvers\n"
    "--sweep K=A:B:N  re-size for N values of a design key (e.g. key.width=10mm:18mm:9)\n"
    "--pareto N    N points of the Joule energy / coil mass front (epsilon constraint)\n"
    "--csv F       the sweep or Pareto table as CSV\n"
    "--field W     Kf from eq. 7 (analytic) or from the FEM in the loop (fem; default optim.field):\n"
    "              E_j with the centre Kf and with Kf(x), the KKT residual, FEM solves\n"
    "--write F     the input design with the sized geometry, magnets, iron, wire and turns,\n"
    "              each changed line commented with its origin and old value (never the input)\n";

enum { MAX_PROF = VC_SIZE_MAX_PROFILES };

typedef struct {
    const char *profiles[MAX_PROF];
    int n_profiles;
    int optimizer; /* 0 nlopt, 1 ipopt, 2 both; -1: the design's */
    const char *plot, *history, *sweep, *csv, *write;
    int pareto;
    int field_set;
    vc_field field;
} size_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    size_opts *o = user;
    vc_error e;
    vc_error_clear(&e);
    if (strcmp(name, "--profile") == 0) {
        if (o->n_profiles == MAX_PROF) {
            fprintf(stderr, "vcoil: error: at most %d profiles\n", MAX_PROF);
            return 1;
        }
        o->profiles[o->n_profiles++] = value;
    } else if (strcmp(name, "--optimizer") == 0) {
        vc_optimizer which;
        if (vc_cli_choice(vc_optimizer_parse(value, &which, &e), &e))
            return 1;
        o->optimizer = (int)which; /* the choice's value: 0 nlopt, 1 ipopt, 2 both */
    } else if (strcmp(name, "--plot") == 0) {
        o->plot = value;
    } else if (strcmp(name, "--history") == 0) {
        o->history = value;
    } else if (strcmp(name, "--sweep") == 0) {
        o->sweep = value;
    } else if (strcmp(name, "--field") == 0) {
        if (vc_cli_choice(vc_field_parse(value, &o->field, &e), &e))
            return 1;
        o->field_set = 1;
    } else if (strcmp(name, "--write") == 0) {
        o->write = value;
    } else if (strcmp(name, "--csv") == 0) {
        o->csv = value;
    } else if (strcmp(name, "--pareto") == 0) {
        char *end = NULL; /* strict: "5x" is no count */
        long n = strtol(value, &end, 10);
        o->pareto = end != value && !*end && n >= 2 && n <= 500 ? (int)n : 0;
        if (o->pareto < 2 || o->pareto > 500) {
            fprintf(stderr, "vcoil: error: --pareto: need 2..500 points\n");
            return 1;
        }
    }
    return 0;
}

static vc_app_size_opts app_opts(const size_opts *o)
{
    vc_app_size_opts a = {.n_profiles = o->n_profiles, .optimizer = o->optimizer,
                          .plot = o->pareto ? NULL : o->plot, .history = o->history,
                          .field_set = o->field_set, .field = o->field, .write = o->write};
    for (int k = 0; k < o->n_profiles; k++)
        a.profiles[k] = o->profiles[k];
    return a;
}

static int do_sweep(vc_design_file *df, const vc_cli_common *c, const size_opts *o)
{
    vc_sweep sw;
    int rc = vc_cli_sweep_parse(o->sweep, &sw);
    if (rc)
        return rc;
    if (sw.steps < 2)
        return vc_cli_usage("--sweep: a sizing sweep needs at least 2 steps");
    vc_app_size_opts ao = app_opts(o);
    ao.plot = o->plot;
    ao.history = NULL;
    vc_size_sweep_result r;
    vc_error err;
    vc_error_clear(&err);
    vc_size_opts so = vc_app_size_lib_opts(&ao);
    vc_status st = vc_size_sweep(df, &so, ao.profiles, ao.n_profiles, &sw, c->n_sets + 1, o->csv,
                                 ao.plot, &r, &err);
    vc_app_size_sweep_render_text(vc_cli_text(c), &ao, &sw, &r);
    rc = vc_cli_done(st, &err, st == VC_OK && c->json ? vc_app_size_sweep_render_json(&sw, &r) : NULL);
    vc_size_sweep_free(&r);
    return rc;
}

/* Epsilon-constraint Pareto front of E_j against coil mass, after the sizing r. */
static int do_pareto(const vc_design *d, const vc_cli_common *c, const size_opts *o,
                     const vc_size_result *r)
{
    vc_size_pareto_result pr;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_size_pareto(d, r, o->pareto, o->csv, o->plot, &pr, &err);
    vc_app_pareto_render_text(vc_cli_text(c), &pr);
    int rc = vc_cli_done(st, &err, st == VC_OK && c->json ? vc_app_pareto_render_json(&pr) : NULL);
    vc_size_pareto_free(&pr);
    return rc;
}

/* A sizing that printed a result may still have failed: a solver that stopped before
 * converging is a numerical failure (exit 3, with its residual), a wire choice that
 * breaks the drive's limits a failed check (exit 4, naming the limit). */
static int size_verdict(const char *design, const vc_size_result *r)
{
    for (int i = 0; i < r->n_runs; i++)
        for (int q = 0; q < 2; q++) {
            const vc_size_optimum *p = &r->run[i].opt[q];
            if (p->ok && !p->r.converged) {
                fprintf(stderr,
                        "vcoil: error: %s: the sizing did not converge (%s: %s; KKT residual "
                        "%.3g, constraint violation %.3g after %ld evaluations; optim.max_eval "
                        "caps them)\n",
                        design, r->run[i].name, p->r.status_msg,
                        p->r.kkt_residual, p->r.max_violation, p->r.evaluations);
                return VC_EXIT_NUMERIC;
            }
        }
    if (r->have_wire && r->wire_warning[0]) {
        fprintf(stderr, "vcoil: error: %s: no wire keeps the drive limits (%.4g V / %.4g A: "
                        "limits.voltage_peak_max or drive.supply, limits.current_peak_max or "
                        "drive.current_max): %s\n",
                design, r->V_max_V, r->I_max_A, r->wire_warning);
        return VC_EXIT_CHECK;
    }
    return VC_EXIT_OK;
}

static int do_size(vc_design_file *df, const vc_cli_common *c, const size_opts *o)
{
    vc_app_size_opts ao = app_opts(o);
    vc_error err;
    vc_error_clear(&err);
    vc_size_result *r = malloc(sizeof *r);
    if (!r)
        return vc_cli_fail(&(vc_error){.status = VC_ERR_NOMEM, .msg = "out of memory"});
    vc_status st = vc_app_size(df, &ao, r, &err);
    int rc = VC_EXIT_OK;
    if (st == VC_OK || r->n_runs > 0)
        vc_app_size_render_text(vc_cli_text(c), stderr, r);
    if (st != VC_OK) {
        rc = vc_cli_fail(&err);
    } else if (r->infeasible) {
        fprintf(stderr, "vcoil: error: %s: the limits cannot all be met: %s\n", c->pos[0], r->why);
        rc = VC_EXIT_CHECK;
    } else if (o->pareto) {
        rc = do_pareto(&df->d, c, o, r);
    } else if (c->json) {
        rc = vc_cli_print_json(vc_app_size_render_json(c->pos[0], r));
    }
    if (rc == VC_EXIT_OK && st == VC_OK && !r->infeasible)
        rc = size_verdict(c->pos[0], r);
    vc_size_free(r);
    free(r);
    return rc;
}

int vc_cli_size(int argc, char **argv)
{
    static const char *const own[] = {"--profile", "--optimizer", "--plot", "--history", "--sweep",
                                      "--csv", "--pareto", "--field", "--write", NULL};
    static const vc_cli_cmd cmd = {USAGE, own, NULL, on_opt, 1, 1, NULL};
    vc_cli_common c;
    size_opts o;
    memset(&o, 0, sizeof o);
    o.optimizer = -1;
    vc_design_file *df = NULL;
    int rc = vc_cli_begin(argc, argv, &cmd, &o, &c, &df);
    if (rc != VC_CLI_GO_ON)
        return rc;
    const char *const out_names[] = {"--plot", "--history", "--write", "--csv"};
    const char *const outs[] = {o.plot, o.history, o.write, o.csv};
    if ((rc = vc_cli_distinct_outputs(out_names, outs, 4)) != 0) {
        vc_design_free(&df);
        return rc;
    }
    if (o.optimizer < 0)
        o.optimizer = (int)df->d.optim.optimizer; /* the same values: 0 nlopt, 1 ipopt, 2 both */
    rc = o.sweep ? do_sweep(df, &c, &o) : do_size(df, &c, &o);
    vc_design_free(&df);
    return rc;
}
