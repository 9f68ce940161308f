/* fuzz_exr.c - the tests' EXR reader (targets/host/exr_reader.c) on any
 * bytes as a file.
 *
 * Properties (exr_reader.h): a loaded image holds at most EXRR_MAX_SAMPLES
 * samples and named channels, each found by its name; a refusal leaves a
 * message and an empty image; nothing leaks either way (LeakSanitizer). */
#include <string.h>

#include "exr_reader.h"
#include "fuzz.h"

int fuzz_exr(const uint8_t *data, size_t size)
{
    exrr_image img;
    char err[300];

    if (exrr_load(fuzz_file(data, size), &img, err, sizeof err) != 0) {
        FUZZ_CHECK(err[0] != '\0');
        FUZZ_CHECK(img.n_channels == 0 && img.channels == NULL);
        return 0;
    }
    FUZZ_CHECK(img.width >= 1 && img.height >= 1 && img.n_channels >= 1);
    FUZZ_CHECK((long long)img.width * img.height * img.n_channels <= EXRR_MAX_SAMPLES);
    for (int c = 0; c < img.n_channels; c++) {
        FUZZ_CHECK(img.channels[c].name != NULL && img.channels[c].data != NULL);
        FUZZ_CHECK(exrr_find(&img, img.channels[c].name) != NULL);
    }
    exrr_free(&img);
    return 0;
}
