/* host_main.c - the host twin of the Cortex-M4F harness: the same replay (replay.c)
 * compiled by the host compiler with the same VC_FW_REAL and -ffp-contract=off.
 * Usage: fw_replay_host TRACE OUT TOL  (TOL a hex float, 0x0p+0 for bit for bit);
 * writes each command's bits to OUT and the statistics line to stdout; exit 0 when
 * no command is off the simulation by more than TOL. */
#include <stdio.h>
#include <stdlib.h>

#include "replay.h"

int main(int argc, char **argv)
{
    double tol;
    if (argc != 4 || !fwt_hex_double(argv[3], &tol)) {
        fprintf(stderr, "usage: fw_replay_host TRACE OUT TOL(hex float)\n");
        return 2;
    }
    FILE *fp = fopen(argv[1], "rb");
    if (!fp) {
        perror(argv[1]);
        return 2;
    }
    static char text[1 << 22], out[1 << 20];
    size_t n = fread(text, 1, sizeof text, fp);
    int full = !feof(fp);
    fclose(fp);
    if (full) {
        fprintf(stderr, "%s: larger than %zu bytes\n", argv[1], sizeof text);
        return 2;
    }
    fwt_stats st;
    long w = fwt_replay(text, n, tol, NULL, 0, out, sizeof out, &st);
    if (w < 0) {
        if (st.bad_line)
            fprintf(stderr, "%s:%ld: malformed line\n", argv[1], st.bad_line);
        else
            fprintf(stderr, "%s: the action model's rest was not found\n", argv[1]);
        return 2;
    }
    FILE *fo = fopen(argv[2], "wb");
    if (!fo || fwrite(out, 1, (size_t)w, fo) != (size_t)w || fclose(fo) != 0) {
        perror(argv[2]);
        return 2;
    }
    char line[512];
    fwt_format(&st, line, sizeof line);
    fputs(line, stdout);
    return st.updates > 0 && st.mismatches == 0 ? 0 : 1;
}
