/* camera.c - zalpha's pinhole camera in double (src/view.c, za_view_camera). */
#include <math.h>

#include "oracle.h"

void zo_camera_set(const za_scene *s, zo_camera *c)
{
    zo_vec up = zo_q16_vec(&s->up);
    c->eye = zo_q16_vec(&s->eye);
    c->fwd = zo_norm(zo_sub(zo_q16_vec(&s->look), c->eye));
    c->right = zo_norm(zo_cross(c->fwd, up));
    c->up = zo_norm(zo_cross(c->right, c->fwd));
    c->focal = s->height / 2.0 / tan(zo_q16(s->fov_deg) / 2 * ZO_PI / 180);
    c->cx = s->width / 2.0;
    c->cy = s->height / 2.0;
}

zo_vec zo_camera_ray(const zo_camera *c, double px, double py)
{
    zo_vec d = zo_add(zo_scale(c->right, (px - c->cx) / c->focal), zo_scale(c->up, (c->cy - py) / c->focal));
    return zo_add(d, c->fwd);
}
