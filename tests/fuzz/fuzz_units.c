/* fuzz_units.c - libFuzzer harness: the unit parser on arbitrary text, for every dimension. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/units.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 256)
        return 0;
    char buf[257];
    memcpy(buf, data, size);
    buf[size] = '\0';
    for (int d = 0; d < VC_DIM_COUNT_; d++) {
        double v;
        vc_error err;
        vc_units_parse(buf, (vc_dim)d, &v, &err);
    }
    return 0;
}
