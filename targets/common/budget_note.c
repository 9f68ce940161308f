/* budget_note.c - the leaf budget's warning (see the header). */
#include "budget_note.h"

#include <stdio.h>

void budget_note(const char *path, const za_scene *s, const za_stats *st)
{
    int p = st->coarser_patch;
    if (!st->coarser || p < 0 || p >= s->n_patches)
        return;
    fprintf(stderr, "%s:%d: warning: leaf budget (%lu a frame): patch %d split to depth %d in %s%s (coarser patch views: %lu)\n",
            path, s->patches[p].line, (unsigned long)st->budget, p, st->coarser_depth,
            st->coarser_light < 0 ? "the eye" : "light ",
            st->coarser_light < 0 ? "" : s->lights[st->coarser_light].name, (unsigned long)st->coarser);
}
