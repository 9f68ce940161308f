/* scene_file.c - a scene file into za_scene (see the header). */
#include "scene_file.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

/* One byte more than the limit, to tell "exactly 4 MiB" from "larger". */
static char scene_text[SCENE_FILE_MAX + 1];

int scene_file_load(const char *path, za_scene *scene)
{
    FILE *f = fopen(path, "rb");
    size_t len;
    int line = 0, err;
    za_status s;

    if (!f) {
        fprintf(stderr, "%s: %s\n", path, strerror(errno));
        return -1;
    }
    errno = 0;
    len = fread(scene_text, 1, sizeof scene_text, f);
    err = ferror(f) ? (errno ? errno : EIO) : 0;
    fclose(f);
    if (err) {
        fprintf(stderr, "%s: %s\n", path, strerror(err));
        return -1;
    }
    if (len > SCENE_FILE_MAX) {
        fprintf(stderr, "%s: larger than %u MiB\n", path, SCENE_FILE_MAX >> 20);
        return -1;
    }
    s = za_scene_parse(scene_text, len, scene, &line);
    if (s != ZA_OK) {
        if (line > 0)
            fprintf(stderr, "%s:%d: %s\n", path, line, za_status_message(s));
        else
            fprintf(stderr, "%s: %s\n", path, za_status_message(s));
        return -1;
    }
    return 0;
}
