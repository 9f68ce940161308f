/* scene_round_trip.h - a scene through za_scene_write and back through
 * za_scene_parse, for test_testbed and the scene fuzz harness. */
#ifndef ZT_SCENE_ROUND_TRIP_H
#define ZT_SCENE_ROUND_TRIP_H

#include "zalpha.h"

/* Write s and parse the text into back.  Returns the parse's status
 * (ZA_ERR_SINK if the text could not be held), *line its error line.  Then
 * clears the source lines of both scenes' lights and patches, the only
 * fields the writer does not promise to keep (zalpha.h). */
za_status scene_round_trip(za_scene *s, za_scene *back, int *line);

#endif
