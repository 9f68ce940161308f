/* fuzz_exr.c - the tests' EXR reader (targets/host/exr_reader.c) on any
 * bytes as a file.
 *
 * Properties (exr_reader.h): a loaded image has a sane data window and
 * named channels, each found by its name; a refusal leaves a message and
 * an empty image; nothing leaks either way (LeakSanitizer). */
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
    FUZZ_CHECK(img.width >= 1 && img.height >= 1 && (int64_t)img.width * img.height <= (int64_t)1 << 28);
    FUZZ_CHECK(img.n_channels >= 1);
    for (int c = 0; c < img.n_channels; c++) {
        FUZZ_CHECK(img.channels[c].name != NULL && img.channels[c].data != NULL);
        FUZZ_CHECK(exrr_find(&img, img.channels[c].name) != NULL);
    }
    exrr_free(&img);
    return 0;
}
