/* fuzz_bench.c - libFuzzer harness: bench records read leniently (core/csv
 * vc_csv_opts), mapped to a fit kind's columns (fit_record.c) and fitted. The first
 * byte picks the kind, the second the separator; a first line "@cols MAP" is taken
 * as a --columns mapping. Every accepted record holds finite numbers only. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "fit/fit.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 2)
        return 0;
    vc_fit_kind kind = (vc_fit_kind)(data[0] % VC_FIT_KIND_COUNT_);
    static const char seps[4] = {0, ',', ';', '\t'};
    char *text = malloc(size - 1);
    if (!text)
        return 0;
    memcpy(text, data + 2, size - 2);
    text[size - 2] = '\0';
    vc_fit_record_opts ro = {.sep = seps[data[1] % 4]};
    char *body = text;
    if (strncmp(text, "@cols ", 6) == 0) {
        char *nl = strchr(text, '\n');
        if (nl) {
            *nl = '\0';
            ro.columns = text + 6;
            body = nl + 1;
        }
    }
    vc_csv *c = NULL;
    vc_error err;
    if (vc_fit_record_parse(kind, body, "fuzz.csv", &ro, &c, &err) == VC_OK) {
        for (long j = 0; j < (long)c->n_rows * c->n_cols; j++)
            if (!isfinite(c->data[j]))
                __builtin_trap();
        vc_fit_data d;
        double *tbuf = NULL;
        if (c->n_rows <= 2000 && vc_fit_data_from_csv(kind, c, &d, &tbuf, &err) == VC_OK) {
            vc_fit_options o;
            vc_fit_options_default(&o);
            o.max_iter = 50;
            vc_fit_result *r = NULL;
            if (vc_fit_run(kind, &d, &o, &r, &err) == VC_OK)
                vc_fit_result_free(&r);
        }
        free(tbuf);
        vc_csv_free(&c);
    }
    free(text);
    return 0;
}
