/* testbed.c - the 48 valuators and the eye orbit (see za_testbed.h). */
#include "za_testbed.h"

#define ONE_Q16 65536

static za_q16 *coord(za_vec3 *p, int axis)
{
    return axis == 0 ? &p->x : axis == 1 ? &p->y : &p->z;
}

void za_testbed_init(za_testbed *t, za_scene *s)
{
    t->scene = s;
    t->selected = 0;
    t->orbit = 0;
    t->eye0 = s->eye;
}

za_q16 za_valuator(const za_testbed *t, int i)
{
    za_vec3 *p = &t->scene->patches[0].cp[i / 3];
    return za_clamp32(*coord(p, i % 3), -ONE_Q16, ONE_Q16);
}

void za_testbed_select(za_testbed *t, int delta)
{
    t->selected = ((t->selected + delta) % ZA_VALUATORS + ZA_VALUATORS) % ZA_VALUATORS;
}

void za_testbed_adjust(za_testbed *t, int delta)
{
    za_q16 *c = coord(&t->scene->patches[0].cp[t->selected / 3], t->selected % 3);
    int64_t v = (int64_t)*c + (int64_t)delta * ZA_VALUATOR_STEP_Q16;
    if (*c >= -ONE_Q16 && *c <= ONE_Q16)
        v = za_max64(-ONE_Q16, za_min64(ONE_Q16, v));
    *c = (za_q16)za_max64(INT32_MIN, za_min64(INT32_MAX, v));
}

/* A far eye orbiting may leave Q16.16: it stops at the edge. */
static za_q16 sat_q16(int64_t v)
{
    return (za_q16)za_max64(INT32_MIN, za_min64(INT32_MAX, v));
}

/* eye = look + Ry(angle) (eye0 - look), recomputed from eye0 each time so
 * that rounding never accumulates over many presses.  Ry turns +z towards
 * +x: seen from an eye on +z looking at -z, that moves the eye right. */
void za_testbed_orbit(za_testbed *t, int delta)
{
    za_scene *s = t->scene;
    za_q2_30 sn, cs;
    int64_t dx = (int64_t)t->eye0.x - s->look.x, dz = (int64_t)t->eye0.z - s->look.z;
    t->orbit = (t->orbit + delta) % (360 / ZA_ORBIT_STEP_DEG);
    za_sincos_deg((za_q16)(t->orbit * ZA_ORBIT_STEP_DEG * ONE_Q16), &sn, &cs);
    s->eye.x = sat_q16(s->look.x + za_round_shift64(dx * cs + dz * sn, 30));
    s->eye.y = t->eye0.y;
    s->eye.z = sat_q16(s->look.z + za_round_shift64(dz * cs - dx * sn, 30));
}
