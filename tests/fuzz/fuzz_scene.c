/* fuzz_scene.c - the scene parser on any bytes.
 *
 * Properties: the error line is 0 on success and otherwise a line of the
 * text (or 0); a parsed scene is within the grammar's limits; and
 * za_scene_write's promise (zalpha.h): its text parses back to the same
 * scene, every field but the source lines. */
#include <string.h>

#include "../scene_round_trip.h"
#include "fuzz.h"
#include "zalpha.h"

int fuzz_scene(const uint8_t *data, size_t size)
{
    static za_scene sc, back;
    int line = -1, lines = 1;
    za_status st = za_scene_parse((const char *)data, size, &sc, &line);

    for (size_t i = 0; i < size; i++)
        lines += data[i] == '\n';
    FUZZ_CHECK(za_status_message(st) != NULL);
    FUZZ_CHECK(st == ZA_OK ? line == 0 : line >= 0 && line <= lines);
    if (st != ZA_OK)
        return 0;
    FUZZ_CHECK(sc.width >= 1 && sc.width <= ZA_MAX_W && sc.height >= 1 && sc.height <= ZA_MAX_H);
    FUZZ_CHECK(sc.has_camera && sc.fov_deg > 0 && sc.fov_deg < 180 * ZA_Q16_ONE);
    FUZZ_CHECK(sc.n_patches >= 1 && sc.n_patches <= ZA_MAX_PATCHES);
    FUZZ_CHECK(sc.n_lights >= 0 && sc.n_lights <= ZA_MAX_LIGHTS);

    FUZZ_CHECK(scene_round_trip(&sc, &back, &line) == ZA_OK);
    FUZZ_CHECK(memcmp(&sc, &back, sizeof sc) == 0); /* both zeroed first by the parser */
    return 0;
}
