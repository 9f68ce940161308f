/* fb_action.h - what a button or key asks zalpha-fb to do.
 *
 * Its own header because both input.h (the actions it returns) and
 * board_config.h (a line per action) need it; include input.h. */
#ifndef FB_ACTION_H
#define FB_ACTION_H

typedef enum {
    FB_ACT_NONE = 0,
    FB_ACT_NEXT,        /* select the next valuator */
    FB_ACT_PREV,        /* select the previous one */
    FB_ACT_INC,         /* raise the selected value by 1/16 */
    FB_ACT_DEC,         /* lower it */
    FB_ACT_ORBIT_LEFT,  /* orbit the eye left (10 degrees) */
    FB_ACT_ORBIT_RIGHT, /* orbit it right */
    FB_ACT_PAINT,       /* paint the scene; from a painted image, any action returns */
    FB_ACT_QUIT,
    FB_ACT_COUNT
} fb_action;

/* "next","prev","inc","dec","left","right","paint","quit"; "none" for
 * FB_ACT_NONE, "?" for anything out of range. */
const char *fb_action_name(fb_action a);
/* The action named name (one of the eight above), or -1 if unknown. */
int fb_action_from_name(const char *name);

#endif
