/* fuzz_csv.c - libFuzzer harness: the CSV reader on arbitrary text. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/csv.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    vc_csv *c = NULL;
    vc_error err;
    if (vc_csv_parse(text, "fuzz.csv", &c, &err) == VC_OK) {
        int t = vc_csv_col(c, "t_s");
        if (t >= 0)
            vc_csv_check_increasing(c, t, &err);
        vc_csv_free(&c);
    }
    free(text);
    return 0;
}
