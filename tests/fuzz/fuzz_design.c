/* fuzz_design.c - libFuzzer harness: design-file parsing over the defaults. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/design.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    vc_design_file *df = NULL;
    vc_error err;
    if (vc_design_new(&df, &err) == VC_OK) {
        if (vc_design_parse_string(df, text, "fuzz.ini", &err) == VC_OK) {
            vc_design_check(df, &err);
            char *ini = vc_design_to_ini(df);
            free(ini);
        }
        vc_design_free(&df);
    }
    free(text);
    return 0;
}
