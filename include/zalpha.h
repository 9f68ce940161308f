/* zalpha.h - the portable core's public interface.
 *
 * Conventions, stated once:
 *  - World: right-handed, y up, Q16.16 scene units (za_q16).
 *  - Image: x grows to the right, y downwards, pixel (0,0) top-left, pixel
 *    centres at +0.5.  At most ZA_MAX_W x ZA_MAX_H pixels.
 *  - Patches: 16 control points in row-major order, rows r = 0..3 along v,
 *    columns c = 0..3 along u.
 *  - The core never allocates, never does I/O and never uses floating point:
 *    results come back as za_status codes with a scene line number; images
 *    leave through a scanline sink.
 *
 * Configuration (define before including, or on the command line; the
 * core and its users must agree):
 *   ZA_MAX_PATCHES     static patch limit                        (default 512)
 *   ZA_MAX_LIGHTS      static light limit, 1..8                  (default 4)
 *   ZA_MAX_LEAVES      leaf pieces a frame may cut, over every light buffer
 *                      and every eye pass (default 2^24; 64 * ZA_MAX_PATCHES
 *                      .. 2^31): the bound on a frame's work, see za_render
 *   ZA_MAX_W, ZA_MAX_H largest image, 16..4096 each              (default 512 512)
 *   ZA_LIGHT_MAP_SIZE  texels per side of each light's buffers,
 *                      a multiple of 16 in 16..4096              (default 512;
 *                      the fuzz build uses 32 so that a frame takes milliseconds)
 * A small microcontroller may want -DZA_MAX_W=256 -DZA_MAX_H=256
 * -DZA_LIGHT_MAP_SIZE=256 (a quarter of the buffers).
 */
#ifndef ZALPHA_H
#define ZALPHA_H

#include <stddef.h>
#include <stdint.h>

#include "za_fixed.h"

#ifndef ZA_MAX_W
#define ZA_MAX_W 512
#endif
#ifndef ZA_MAX_H
#define ZA_MAX_H 512
#endif
#if ZA_MAX_W < 16 || ZA_MAX_W > 4096 || ZA_MAX_H < 16 || ZA_MAX_H > 4096
#error "ZA_MAX_W and ZA_MAX_H must be 16..4096"
#endif
#ifndef ZA_LIGHT_MAP_SIZE
#define ZA_LIGHT_MAP_SIZE 512
#endif
#if ZA_LIGHT_MAP_SIZE < 16 || ZA_LIGHT_MAP_SIZE > 4096 || ZA_LIGHT_MAP_SIZE % 16 != 0
#error "ZA_LIGHT_MAP_SIZE must be a multiple of 16 in 16..4096"
#endif
#ifndef ZA_MAX_PATCHES
#define ZA_MAX_PATCHES 512
#endif
#ifndef ZA_MAX_LIGHTS
#define ZA_MAX_LIGHTS 4
#endif
#if ZA_MAX_LIGHTS < 1 || ZA_MAX_LIGHTS > 8
#error "ZA_MAX_LIGHTS must be 1..8"
#endif
#ifndef ZA_MAX_LEAVES
#define ZA_MAX_LEAVES (1L << 24)
#endif
/* at least one leaf a patch for every pass of the default options, and
 * counts that fit 32 bits */
#if ZA_MAX_LEAVES < 64 * ZA_MAX_PATCHES || ZA_MAX_LEAVES > 2147483648
#error "ZA_MAX_LEAVES must be 64 * ZA_MAX_PATCHES .. 2^31"
#endif
#define ZA_NAME_MAX 32 /* light name, including the terminating NUL */

/* ------------------------------------------------------------------ scene */

typedef struct {
    za_q16 x, y, z;
} za_vec3; /* Q16.16 each */

typedef enum {
    ZA_LIGHT_POINT,
    ZA_LIGHT_SPHERE,
    ZA_LIGHT_RECT,
    ZA_LIGHT_SEGMENT
} za_light_kind;

typedef struct {
    char name[ZA_NAME_MAX]; /* [A-Za-z0-9_]+ */
    za_light_kind kind;
    za_vec3 pos;            /* point: position; sphere, rect: centre; segment: first end */
    za_vec3 end;            /* segment: second end */
    za_vec3 edge_u, edge_v; /* rect: the two full edge vectors */
    za_q16 radius;          /* sphere */
    za_vec3 color;          /* linear RGB, default 1 1 1 */
    za_q16 intensity;       /* default 1 */
    int line;               /* scene line that declared it */
} za_light;

typedef enum { ZA_BASIS_BSPLINE, ZA_BASIS_BEZIER } za_basis;

typedef struct {
    za_basis basis;
    za_vec3 kd;     /* diffuse reflectance, default 0.8 0.8 0.8 */
    za_vec3 cp[16]; /* control points, row-major (r along v, c along u) */
    int line;
} za_patch;

typedef struct {
    int width, height;         /* 1..ZA_MAX_W, 1..ZA_MAX_H, default ZA_MAX_W ZA_MAX_H */
    int has_camera;
    za_vec3 eye, look, up;     /* camera: position, point looked at, up hint */
    za_q16 fov_deg;            /* vertical field of view, degrees, (0, 180) */
    za_vec3 ambient;           /* ambient light, default 0 0 0 */
    int n_lights;
    za_light lights[ZA_MAX_LIGHTS];
    int n_patches;
    za_patch patches[ZA_MAX_PATCHES];
} za_scene;

/* --------------------------------------------------------------- results */

typedef enum {
    ZA_OK = 0,
    ZA_ERR_UNKNOWN_KEYWORD,  /* a line starts with a word the grammar lacks */
    ZA_ERR_COUNT,            /* too few or too many tokens for the keyword */
    ZA_ERR_NUMBER,           /* a token that should be a number is not one */
    ZA_ERR_RANGE,            /* a number outside Q16.16 or outside its allowed range */
    ZA_ERR_TOO_MANY_PATCHES, /* more than ZA_MAX_PATCHES */
    ZA_ERR_TOO_MANY_LIGHTS,  /* more than ZA_MAX_LIGHTS */
    ZA_ERR_DUP_LIGHT,        /* a light name used twice */
    ZA_ERR_BAD_NAME,         /* light name not [A-Za-z0-9_]+ or too long */
    ZA_ERR_NO_CAMERA,        /* the scene never says `camera` */
    ZA_ERR_DUP_KEYWORD,      /* `camera`, `size` or `ambient` given twice */
    ZA_ERR_BAD_CAMERA,       /* eye == look, or up parallel to the view */
    ZA_ERR_NO_PATCHES,       /* nothing to render */
    ZA_ERR_SCENE_RANGE,      /* the scene's extent overflows the renderer's formats */
    ZA_ERR_SINK,             /* the scanline sink reported a failure */
    ZA_ERR_STOPPED,          /* the progress callback asked to stop */
    ZA_ERR_BUDGET            /* the leaf budget is below one leaf a patch a pass */
} za_status;

/* A short English message for a status (static storage). */
const char *za_status_message(za_status s);

/* Parse scene text (not NUL-terminated; len bytes).  On failure returns the
 * code and stores the 1-based line in *err_line (0 when not tied to a line).
 * *out is fully initialised with the defaults first. */
za_status za_scene_parse(const char *text, size_t len, za_scene *out, int *err_line);

/* Write a scene back as scene-file text, in pieces through `sink` (return
 * non-zero from it to stop: ZA_ERR_SINK).  Every number is the shortest
 * decimal (at most 5 fraction digits) that parses back to the same Q16.16
 * value, so za_scene_parse of the text gives the scene back exactly. */
typedef int (*za_text_sink)(void *ctx, const char *text, size_t len);
za_status za_scene_write(const za_scene *s, za_text_sink sink, void *ctx);

/* -------------------------------------------------------------- rendering */

typedef enum { ZA_BIAS_TAN, ZA_BIAS_CONST } za_bias_mode;

/* How area lights (sphere, rect, segment of non-zero size) cast shadows;
 * point lights always cast hard shadows.
 *   SOFT       the two-z, two-alpha buffers, blockers' union over the light
 *   FOSSUM     the report's method as written (n / m with the mean depth)
 *   REFERENCE  the average hard shadow of reference_samples points spread
 *              over the light (brute force; one buffer reused)
 *   HARD       every light as a point at its centre */
typedef enum { ZA_SHADOW_SOFT, ZA_SHADOW_FOSSUM, ZA_SHADOW_REFERENCE, ZA_SHADOW_HARD } za_shadow_mode;

#define ZA_REFERENCE_DEFAULT 64
#define ZA_REFERENCE_MAX 4096

typedef struct {
    za_bias_mode bias;      /* default ZA_BIAS_TAN */
    za_shadow_mode shadow;  /* default ZA_SHADOW_SOFT */
    int reference_samples;  /* REFERENCE: 1..ZA_REFERENCE_MAX, default 64 */
    int six_buffers;        /* SOFT, FOSSUM: also the layers' area coverage (the report's
                               six-buffer variant, section 2.3); default 0 */
    int light_maps;         /* also draw the layers of lights shadowed by the alias-free test
                               (which needs none), for za_light_map_row; default 0 */
    uint32_t max_leaves;    /* the frame's leaf budget, 1..2^31; default ZA_MAX_LEAVES */
} za_options;

void za_options_default(za_options *o);

typedef enum { ZA_PHASE_LIGHTS, ZA_PHASE_PAINT } za_phase;

/* Called while rendering, done <= total within a phase: in the light phase
 * once a patch per light, in the paint phase ZA_PROGRESS_PER_PATCH times a
 * patch per pass.  Return 0 to go on, non-zero to stop: za_render then
 * returns ZA_ERR_STOPPED soon after (the leaves of the patch being
 * subdivided are skipped) and za_resolve has nothing to stream. */
#define ZA_PROGRESS_PER_PATCH 32
typedef int (*za_progress_fn)(void *ctx, za_phase phase, int done, int total);

typedef struct {
    uint32_t leaves_light; /* leaf pieces written into light buffers */
    uint32_t leaves_eye;   /* leaf pieces painted (per eye pass) */
    uint32_t dropped;      /* pieces dropped at the depth limit or the near plane */
    int max_depth;         /* deepest subdivision level used */
    uint32_t soft_receivers;  /* soft / fossum: points whose visibility was evaluated */
    uint64_t soft_texels;     /* soft / fossum: layer texels examined for them */
    uint64_t leaves_walked;   /* leaves the frame's walks gave their passes (all light builds and
                                 eye passes, dropped ones included): <= leaves_planned */
    uint64_t leaves_planned;  /* the a-priori bound its depths were chosen for: <= budget, except
                                 with REFERENCE: + one build and one pass per light sample */
    uint32_t budget;          /* the frame's leaf budget (za_options.max_leaves) */
    uint32_t coarser;         /* patch views split less deep than they asked, to fit the budget */
    int coarser_patch;        /* the first of them (patch index), -1 when none */
    int coarser_depth;        /* the depth it was given */
    int coarser_light;        /* its view: a light's index, -1 for the eye */
} za_stats;

/* Build every light's depth buffer and paint the scene into the eye buffers.
 * The scene must stay alive until the last za_resolve call.
 *
 * Bounded work: before cutting any leaf, the subdivision depths are chosen
 * so that the frame cuts at most opt->max_leaves leaves.  An eye pass cuts
 * at most 4^depth leaves of a patch (the walk is uniform); a light build
 * cuts exactly the leaves its sizing walk counted (the walk is adaptive).
 * The two eye passes may take 3/4 of the budget, the light builds share
 * the rest (REFERENCE: each light sample's build and paint pass repeat one
 * build's share and one pass, so that the eye's depths are the same in
 * every mode).  Within a view the patches are sized one level at a time
 * (from the deepest level every patch can afford); when the next level
 * would not fit, every patch still wanting more stops at the current
 * level: a coarser image (eye pieces over 8x8 pixels are not drawn, coarse
 * light pieces are flat), reported in stats->coarser*, never longer work.
 * ZA_ERR_BUDGET when even one leaf a patch a pass does not fit. */
za_status za_render(const za_scene *scene, const za_options *opt,
                    za_progress_fn progress, void *progress_ctx, za_stats *stats);

/* One resolved scanline.  Arrays hold `width` entries and are only valid
 * during the sink call.  zero_left, zero_right: every channel is 0 in the
 * first zero_left and the last zero_right entries (a promise the producer
 * may make, zero_left + zero_right <= width; 0 and 0: none), so that a sink
 * need not look there. */
typedef struct {
    int y, width;
    int zero_left, zero_right;
    const za_q3_13 *r, *g, *b; /* linear, premultiplied by coverage */
    const za_q1_15 *a;         /* coverage, 0..1 */
    const za_q16 *z;           /* eye-space depth along the view axis; 0 where empty */
    int n_vis;
    const za_q1_15 *vis[ZA_MAX_LIGHTS]; /* per light, visibility in [0,1] */
} za_scanline;

/* Return 0 to continue, non-zero to stop (za_resolve then returns ZA_ERR_SINK). */
typedef int (*za_scanline_sink)(void *ctx, const za_scanline *line);

/* Stream the last render's image, top row first. */
za_status za_resolve(za_scanline_sink sink, void *ctx);

/* A light's buffers (after za_render), for --light-maps.  Each light keeps
 * two layers per texel: the upper (closest surface) and the lower (the next
 * surface); each with a depth along the light's axis (Q16.16 scene units, 0
 * where empty) and an alpha (Q1.15): with ZA_SHADOW_FOSSUM the layer's
 * visibility of the light, otherwise its (point-sampled) coverage, 1 where
 * the layer holds a surface.  A point light (the alias-free test) has
 * layers only when the render's options asked for light_maps (else
 * ZA_ERR_RANGE). */
typedef struct {
    int width, height;
} za_light_map_info;
za_status za_light_map_row(int light, int layer, int y, za_q16 *depth, za_q1_15 *alpha,
                           za_light_map_info *info);

#endif
