/* bump.c - host tool: copy a generated header with one #define moved up by one ulp of
 * float, the precision the target runs (so the change survives the header's double
 * literal being rounded to float). Usage: fwt_bump IN OUT NAME. The target build then
 * must disagree with the host float build on some commands: the comparison sees the
 * last bit of a parameter. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: fwt_bump IN OUT NAME\n");
        return 2;
    }
    FILE *fi = fopen(argv[1], "r"), *fo = fopen(argv[2], "w");
    if (!fi || !fo) {
        perror("fwt_bump");
        return 2;
    }
    char line[4096], def[160];
    snprintf(def, sizeof def, "#define %s ", argv[3]);
    int done = 0;
    while (fgets(line, sizeof line, fi)) {
        if (!done && strncmp(line, def, strlen(def)) == 0) {
            float v = (float)strtod(line + strlen(def), NULL);
            fprintf(fo, "#define %s %.9g /* one float ulp above the generated value */\n",
                    argv[3], (double)nextafterf(v, INFINITY));
            done = 1;
        } else {
            fputs(line, fo);
        }
    }
    fclose(fi);
    if (fclose(fo) != 0 || !done) {
        fprintf(stderr, "fwt_bump: %s not found in %s\n", argv[3], argv[1]);
        return 1;
    }
    return 0;
}
