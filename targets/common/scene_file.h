/* scene_file.h - read a scene file and parse it with the core.
 *
 * The text goes into one static buffer of SCENE_FILE_MAX bytes (a larger
 * file is an error), then za_scene_parse.  Diagnostics go to stderr in the
 * compiler style editors understand:
 *   FILE:LINE: message     a parse error tied to a line
 *   FILE: message          a parse error not tied to a line (line 0)
 *   FILE: strerror         an I/O error
 */
#ifndef ZX_SCENE_FILE_H
#define ZX_SCENE_FILE_H

#include "zalpha.h"

#define SCENE_FILE_MAX (4u << 20) /* 4 MiB */

/* 0 on success; -1 after printing the diagnostic. */
int scene_file_load(const char *path, za_scene *scene);

#endif
