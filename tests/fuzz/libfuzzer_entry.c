/* libfuzzer_entry.c - libFuzzer's entry point for one harness: built once
 * per harness with -DFUZZ_FN=fuzz_NAME (mk/fuzz.mk). */
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return FUZZ_FN(data, size);
}
