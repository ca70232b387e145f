/* main.c - vcoil: the command table and top-level help. */
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "cli/cli.h"
#include "core/guard.h"

typedef struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command COMMANDS[] = {
    {"design", vc_cli_design, "design show DESIGN | design schema: the effective design, every key"},
    {"model", vc_cli_model, "model DESIGN: the analytic actuator (D, e, B, N, R, mass, Kf, L)"},
    {"profile", vc_cli_profile, "profile gen KIND -o F.csv | profile check F.csv: force profiles"},
    {"mesh", vc_cli_mesh, "mesh DESIGN -o FILE.msh [--vtk F.vtu]: the cross-section mesh"},
    {"fem", vc_cli_fem, "fem DESIGN [--current A] [--plot F.png]: one magnetostatic solve"},
    {"size", vc_cli_size, "size DESIGN [--profile F]...: presizing optimisation, turns and wire"},
    {"transient", vc_cli_transient, "transient DESIGN --profile F: drive, coil circuit and control loop checks"},
    {"firmware", vc_cli_firmware, "firmware DESIGN -o FILE.h: the firmware loop's parameter header"},
    {"haptic", vc_cli_haptic, "haptic DESIGN --drive dip|press|finger: the closed haptic loop against the acoustic action"},
    {"fit", vc_cli_fit, "fit kf|r|l|dynamic|kfx|hall|compare FILE.csv: bench fits with uncertainty"},
    {"study", vc_cli_study, "study DESIGN --vary K=normal(M,SD) -o DIR: tolerance and design studies"},
    {"run", vc_cli_run, "run DESIGN -o DIR: the whole pipeline into DIR"},
};
enum { N_COMMANDS = sizeof COMMANDS / sizeof COMMANDS[0] };

static void help(FILE *fp)
{
    fputs("vcoil - size and characterise moving-coil (voice-coil) linear actuators\n\n"
          "usage: vcoil COMMAND [options]   (vcoil COMMAND --help for its options)\n\n"
          "commands:\n",
          fp);
    for (int i = 0; i < N_COMMANDS; i++)
        fprintf(fp, "  %-9s %s\n", COMMANDS[i].name, COMMANDS[i].summary);
    fputs("\ncommon options of commands that read a design:\n"
          "  --set SECTION.KEY=VALUE  override a design value (units allowed, repeatable)\n"
          "  --json                   machine-readable result on stdout (SI, unit in each key)\n\n"
          "exit codes: 0 ok, 1 usage, 2 bad input, 3 numerical failure, 4 a check failed\n",
          fp);
}

/* stdout is an output too: a result that did not reach it (a full disk, a closed
 * pipe) is a failed command, not exit 0. */
static int finish(int rc)
{
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "vcoil: error: cannot write the output to stdout\n");
        return rc ? rc : VC_EXIT_INPUT;
    }
    return rc;
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off(); /* once per process: GSL reports by status, never aborts (docs/architecture.md) */
    vc_guard_install_signals();  /* temporaries removed on SIGINT/SIGTERM (core/guard.h) */
    if (argc < 2) {
        help(stderr);
        return VC_EXIT_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
        strcmp(argv[1], "help") == 0) {
        help(stdout);
        return finish(VC_EXIT_OK);
    }
    for (int i = 0; i < N_COMMANDS; i++)
        if (strcmp(argv[1], COMMANDS[i].name) == 0)
            return finish(COMMANDS[i].run(argc - 1, argv + 1));
    fprintf(stderr, "vcoil: error: unknown command '%s' (see vcoil --help)\n", argv[1]);
    return VC_EXIT_USAGE;
}
