/* budget_note.h - the warning a program prints when za_render made patches
 * coarser to fit the frame's leaf budget (za_stats.coarser*), in the style
 * of the scene errors:
 *   FILE:LINE: warning: leaf budget (N a frame): patch P split to depth D
 *   in the eye (coarser patch views: M)
 * LINE is the patch's line in the scene file. */
#ifndef ZX_BUDGET_NOTE_H
#define ZX_BUDGET_NOTE_H

#include "zalpha.h"

/* Nothing when no patch was made coarser. */
void budget_note(const char *path, const za_scene *s, const za_stats *st);

#endif
