/* scene_parse.c - scene text to za_scene.
 *
 * The text is line based; `#` starts a comment that runs to the end of its
 * line, and tokens are runs of bytes other than white space and `#`.  Every
 * statement stays on its keyword's line, except that a patch's 48
 * control-point numbers may run on over the following lines.
 *
 *   size W H
 *   camera eye X Y Z look X Y Z up X Y Z fov DEG
 *   ambient R G B
 *   light NAME point   X Y Z                           [color R G B] [intensity I]
 *   light NAME sphere  X Y Z radius R                  [color R G B] [intensity I]
 *   light NAME rect    X Y Z edge_u X Y Z edge_v X Y Z [color R G B] [intensity I]
 *   light NAME segment X Y Z X Y Z                     [color R G B] [intensity I]
 *   patch bspline|bezier [kd R G B]   then 16 control points, X Y Z each
 *
 * Errors carry a line: a statement's errors its keyword's line, except that a
 * number which is malformed or out of range reports the line it stands on
 * (this matters only for a patch's continuation lines).  Where a word of the
 * grammar (eye, radius, color...) belongs, a number means the values before
 * it were too many (ZA_ERR_COUNT) and another word is ZA_ERR_UNKNOWN_KEYWORD;
 * a light option given twice is ZA_ERR_DUP_KEYWORD.
 *
 * Numbers are decimals, [+-]digits[.digits] with at least one digit, and go
 * straight to Q16.16 with integer arithmetic, rounded once to nearest with
 * ties away from zero.  A number is out of range when its rounded value does
 * not fit Q16.16 (so -32768 is allowed, 32767.99999 rounds to the largest
 * value and 32767.99999237 and up are refused).
 */
#include <string.h>

#include "zalpha.h"

/* --------------------------------------------------------------- lexing */

typedef struct {
    const char *s;
    size_t len, pos;
    int line;     /* line of s[pos], 1-based */
    int tok_line; /* line of the last token read; 0 before the first */
} za_lexer;

typedef struct {
    const char *p; /* not NUL-terminated; NULL at the end of the text */
    size_t n;
    int line;
    int first; /* the first token on its line */
} za_token;

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

static int is_digit(char c) { return c >= '0' && c <= '9'; }

static za_token lex_next(za_lexer *lx)
{
    za_token t;
    size_t start;

    for (;;) {
        while (lx->pos < lx->len && is_space(lx->s[lx->pos])) {
            if (lx->s[lx->pos] == '\n')
                lx->line++;
            lx->pos++;
        }
        if (lx->pos >= lx->len || lx->s[lx->pos] != '#')
            break;
        while (lx->pos < lx->len && lx->s[lx->pos] != '\n')
            lx->pos++;
    }
    t.line = lx->line;
    t.first = lx->line != lx->tok_line;
    if (lx->pos >= lx->len) {
        t.p = NULL;
        t.n = 0;
        return t;
    }
    start = lx->pos;
    while (lx->pos < lx->len && !is_space(lx->s[lx->pos]) && lx->s[lx->pos] != '#')
        lx->pos++;
    t.p = lx->s + start;
    t.n = lx->pos - start;
    lx->tok_line = t.line;
    return t;
}

static za_token lex_peek(const za_lexer *lx)
{
    za_lexer copy = *lx;
    return lex_next(&copy);
}

/* The token spells the word w exactly (a token may hold NUL bytes). */
static int tok_is(za_token t, const char *w)
{
    size_t i;
    for (i = 0; i < t.n; i++)
        if (w[i] == '\0' || w[i] != t.p[i])
            return 0;
    return w[i] == '\0';
}

static int is_keyword(za_token t)
{
    return tok_is(t, "size") || tok_is(t, "camera") || tok_is(t, "ambient") ||
           tok_is(t, "light") || tok_is(t, "patch");
}

/* -------------------------------------------------------------- numbers */

/* The first 17 fraction digits decide the rounding exactly: a Q16.16 value
 * or tie point k / 2^17 has at most 17 fraction digits, so a decimal whose
 * first 17 fraction digits are F17 lies on the same side of every such point
 * as F17 / 10^17 itself (or on it).  Then
 *     round(F17 / 10^17 * 2^16) = round(F17 / (2 * 5^17)),
 * which fits 64 bits since F17 < 10^17 < 2^57. */
#define FRAC_DIGITS 17
#define POW5_17 ((uint64_t)762939453125u)

/* Parse one decimal into Q16.16.  *whole tells whether the decimal is an
 * integer (no non-zero fraction digit). */
static za_status parse_q16(const char *p, size_t n, za_q16 *out, int *whole)
{
    size_t i = 0;
    int neg = 0, digits = 0, kept = 0, frac_nonzero = 0;
    uint32_t ip = 0; /* integer part, saturated at 32769 */
    uint64_t f17 = 0;
    uint64_t mag;

    if (i < n && (p[i] == '+' || p[i] == '-'))
        neg = p[i++] == '-';
    for (; i < n && is_digit(p[i]); i++, digits++) {
        ip = ip * 10 + (uint32_t)(p[i] - '0');
        if (ip > 32768)
            ip = 32769;
    }
    if (i < n && p[i] == '.') {
        for (i++; i < n && is_digit(p[i]); i++, digits++) {
            if (kept < FRAC_DIGITS) {
                f17 = f17 * 10 + (uint64_t)(p[i] - '0');
                kept++;
            }
            frac_nonzero |= p[i] != '0';
        }
    }
    if (i != n || digits == 0)
        return ZA_ERR_NUMBER;
    for (; kept < FRAC_DIGITS; kept++)
        f17 *= 10;
    mag = ((uint64_t)ip << 16) + (f17 + POW5_17) / (2 * POW5_17);
    if (mag > (neg ? (uint64_t)1 << 31 : ((uint64_t)1 << 31) - 1))
        return ZA_ERR_RANGE;
    *out = (za_q16)(neg ? -(int64_t)mag : (int64_t)mag);
    if (whole)
        *whole = !frac_nonzero;
    return ZA_OK;
}

/* --------------------------------------------------------------- parser */

typedef struct {
    za_lexer lx;
    za_scene *sc;
    int kw_line;  /* line of the statement's keyword */
    int err_line; /* where the error is */
    int seen_size, seen_ambient;
} za_parser;

static za_status fail(za_parser *ps, za_status code, int line)
{
    ps->err_line = line;
    return code;
}

/* Read the statement's next token, which must be on the keyword's line. */
static za_status need(za_parser *ps, za_token *t)
{
    za_token nt = lex_peek(&ps->lx);
    if (nt.p == NULL || nt.first)
        return fail(ps, ZA_ERR_COUNT, ps->kw_line);
    *t = lex_next(&ps->lx);
    return ZA_OK;
}

/* The statement must end here. */
static za_status end_of_line(za_parser *ps)
{
    za_token nt = lex_peek(&ps->lx);
    if (nt.p != NULL && !nt.first)
        return fail(ps, ZA_ERR_COUNT, ps->kw_line);
    return ZA_OK;
}

static za_status number(za_parser *ps, za_token t, za_q16 *v, int *whole)
{
    za_status st = parse_q16(t.p, t.n, v, whole);
    return st == ZA_OK ? ZA_OK : fail(ps, st, t.line);
}

static za_status read_q16(za_parser *ps, za_q16 *v)
{
    za_token t;
    za_status st = need(ps, &t);
    return st != ZA_OK ? st : number(ps, t, v, NULL);
}

/* A value that must not be negative: a colour channel, an intensity... */
static za_status read_q16_nonneg(za_parser *ps, za_q16 *v)
{
    za_status st = read_q16(ps, v);
    if (st == ZA_OK && *v < 0)
        return fail(ps, ZA_ERR_RANGE, ps->lx.tok_line);
    return st;
}

static za_status read_vec3(za_parser *ps, za_vec3 *v)
{
    za_status st = read_q16(ps, &v->x);
    if (st == ZA_OK)
        st = read_q16(ps, &v->y);
    if (st == ZA_OK)
        st = read_q16(ps, &v->z);
    return st;
}

static za_status read_color(za_parser *ps, za_vec3 *v)
{
    za_status st = read_q16_nonneg(ps, &v->x);
    if (st == ZA_OK)
        st = read_q16_nonneg(ps, &v->y);
    if (st == ZA_OK)
        st = read_q16_nonneg(ps, &v->z);
    return st;
}

/* A word the grammar requires here.  A number in its place means the values
 * before it were too many. */
static za_status expect_word(za_parser *ps, const char *w)
{
    za_token t;
    za_q16 dummy;
    za_status st = need(ps, &t);
    if (st != ZA_OK || tok_is(t, w))
        return st;
    if (parse_q16(t.p, t.n, &dummy, NULL) != ZA_ERR_NUMBER)
        return fail(ps, ZA_ERR_COUNT, ps->kw_line);
    return fail(ps, ZA_ERR_UNKNOWN_KEYWORD, t.line);
}

/* ------------------------------------------------------------ keywords */

static za_status parse_size(za_parser *ps)
{
    za_q16 v[2];
    int i, whole;
    za_token t;
    za_status st;

    if (ps->seen_size)
        return fail(ps, ZA_ERR_DUP_KEYWORD, ps->kw_line);
    ps->seen_size = 1;
    for (i = 0; i < 2; i++) {
        st = need(ps, &t);
        if (st == ZA_OK)
            st = number(ps, t, &v[i], &whole);
        if (st != ZA_OK)
            return st;
        if (!whole || v[i] < ZA_Q16_ONE || v[i] > (i ? ZA_MAX_H : ZA_MAX_W) * ZA_Q16_ONE)
            return fail(ps, ZA_ERR_RANGE, t.line);
    }
    ps->sc->width = (int)(v[0] >> 16);
    ps->sc->height = (int)(v[1] >> 16);
    return end_of_line(ps);
}

/* up x (look - eye) == 0, exactly: each product fits int64 (|d| < 2^32,
 * |u| <= 2^31), so the products are compared rather than subtracted. */
static int camera_ok(const za_scene *sc)
{
    int64_t dx = (int64_t)sc->look.x - sc->eye.x;
    int64_t dy = (int64_t)sc->look.y - sc->eye.y;
    int64_t dz = (int64_t)sc->look.z - sc->eye.z;
    int64_t ux = sc->up.x, uy = sc->up.y, uz = sc->up.z;

    if (dx == 0 && dy == 0 && dz == 0)
        return 0;
    return uy * dz != uz * dy || uz * dx != ux * dz || ux * dy != uy * dx;
}

static za_status parse_camera(za_parser *ps)
{
    za_scene *sc = ps->sc;
    za_status st;

    if (sc->has_camera)
        return fail(ps, ZA_ERR_DUP_KEYWORD, ps->kw_line);
    sc->has_camera = 1;
    st = expect_word(ps, "eye");
    if (st == ZA_OK)
        st = read_vec3(ps, &sc->eye);
    if (st == ZA_OK)
        st = expect_word(ps, "look");
    if (st == ZA_OK)
        st = read_vec3(ps, &sc->look);
    if (st == ZA_OK)
        st = expect_word(ps, "up");
    if (st == ZA_OK)
        st = read_vec3(ps, &sc->up);
    if (st == ZA_OK)
        st = expect_word(ps, "fov");
    if (st == ZA_OK)
        st = read_q16(ps, &sc->fov_deg);
    if (st != ZA_OK)
        return st;
    if (sc->fov_deg <= 0 || sc->fov_deg >= 180 * ZA_Q16_ONE)
        return fail(ps, ZA_ERR_RANGE, ps->kw_line);
    st = end_of_line(ps);
    if (st == ZA_OK && !camera_ok(sc))
        return fail(ps, ZA_ERR_BAD_CAMERA, ps->kw_line);
    return st;
}

static za_status parse_ambient(za_parser *ps)
{
    za_status st;

    if (ps->seen_ambient)
        return fail(ps, ZA_ERR_DUP_KEYWORD, ps->kw_line);
    ps->seen_ambient = 1;
    st = read_color(ps, &ps->sc->ambient);
    return st != ZA_OK ? st : end_of_line(ps);
}

static za_status light_name(za_parser *ps, za_light *l)
{
    za_token t;
    size_t i;
    za_status st = need(ps, &t);

    if (st != ZA_OK)
        return st;
    if (t.n >= ZA_NAME_MAX)
        return fail(ps, ZA_ERR_BAD_NAME, t.line);
    for (i = 0; i < t.n; i++) {
        char c = t.p[i];
        if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || is_digit(c) || c == '_'))
            return fail(ps, ZA_ERR_BAD_NAME, t.line);
    }
    memcpy(l->name, t.p, t.n);
    l->name[t.n] = '\0';
    return ZA_OK;
}

static za_status light_shape(za_parser *ps, za_light *l)
{
    za_token t;
    za_status st = need(ps, &t);

    if (st != ZA_OK)
        return st;
    if (tok_is(t, "point")) {
        l->kind = ZA_LIGHT_POINT;
        return read_vec3(ps, &l->pos);
    }
    if (tok_is(t, "sphere")) {
        l->kind = ZA_LIGHT_SPHERE;
        st = read_vec3(ps, &l->pos);
        if (st == ZA_OK)
            st = expect_word(ps, "radius");
        return st != ZA_OK ? st : read_q16_nonneg(ps, &l->radius);
    }
    if (tok_is(t, "rect")) {
        l->kind = ZA_LIGHT_RECT;
        st = read_vec3(ps, &l->pos);
        if (st == ZA_OK)
            st = expect_word(ps, "edge_u");
        if (st == ZA_OK)
            st = read_vec3(ps, &l->edge_u);
        if (st == ZA_OK)
            st = expect_word(ps, "edge_v");
        return st != ZA_OK ? st : read_vec3(ps, &l->edge_v);
    }
    if (tok_is(t, "segment")) {
        l->kind = ZA_LIGHT_SEGMENT;
        st = read_vec3(ps, &l->pos);
        return st != ZA_OK ? st : read_vec3(ps, &l->end);
    }
    return fail(ps, ZA_ERR_UNKNOWN_KEYWORD, t.line);
}

/* [color R G B] [intensity I], in either order, each at most once. */
static za_status light_options(za_parser *ps, za_light *l)
{
    int seen_color = 0, seen_intensity = 0;
    za_token t;
    za_q16 dummy;
    za_status st;

    for (;;) {
        t = lex_peek(&ps->lx);
        if (t.p == NULL || t.first)
            return ZA_OK;
        t = lex_next(&ps->lx);
        if (tok_is(t, "color")) {
            if (seen_color++)
                return fail(ps, ZA_ERR_DUP_KEYWORD, t.line);
            st = read_color(ps, &l->color);
        } else if (tok_is(t, "intensity")) {
            if (seen_intensity++)
                return fail(ps, ZA_ERR_DUP_KEYWORD, t.line);
            st = read_q16_nonneg(ps, &l->intensity);
        } else if (parse_q16(t.p, t.n, &dummy, NULL) != ZA_ERR_NUMBER) {
            st = fail(ps, ZA_ERR_COUNT, ps->kw_line); /* a value too many */
        } else {
            st = fail(ps, ZA_ERR_UNKNOWN_KEYWORD, t.line);
        }
        if (st != ZA_OK)
            return st;
    }
}

static za_status parse_light(za_parser *ps)
{
    za_scene *sc = ps->sc;
    za_light l;
    int i;
    za_status st;

    memset(&l, 0, sizeof l);
    l.color.x = l.color.y = l.color.z = ZA_Q16_ONE;
    l.intensity = ZA_Q16_ONE;
    l.line = ps->kw_line;
    st = light_name(ps, &l);
    if (st == ZA_OK)
        st = light_shape(ps, &l);
    if (st == ZA_OK)
        st = light_options(ps, &l);
    if (st != ZA_OK)
        return st;
    for (i = 0; i < sc->n_lights; i++)
        if (memcmp(sc->lights[i].name, l.name, ZA_NAME_MAX) == 0) /* NUL-padded */
            return fail(ps, ZA_ERR_DUP_LIGHT, ps->kw_line);
    if (sc->n_lights >= ZA_MAX_LIGHTS)
        return fail(ps, ZA_ERR_TOO_MANY_LIGHTS, ps->kw_line);
    sc->lights[sc->n_lights++] = l;
    return ZA_OK;
}

/* One control-point number, on any line; a line that starts with a keyword
 * (or the end of the text) cuts the patch short. */
static za_status patch_number(za_parser *ps, za_q16 *v)
{
    za_token t = lex_peek(&ps->lx);

    if (t.p == NULL || (t.first && is_keyword(t)))
        return fail(ps, ZA_ERR_COUNT, ps->kw_line);
    t = lex_next(&ps->lx);
    return number(ps, t, v, NULL);
}

static za_status parse_patch(za_parser *ps)
{
    za_scene *sc = ps->sc;
    za_patch p;
    za_token t;
    int i;
    za_status st;

    memset(&p, 0, sizeof p);
    p.kd.x = p.kd.y = p.kd.z = 52429; /* 0.8, rounded */
    p.line = ps->kw_line;
    st = need(ps, &t);
    if (st != ZA_OK)
        return st;
    if (tok_is(t, "bspline"))
        p.basis = ZA_BASIS_BSPLINE;
    else if (tok_is(t, "bezier"))
        p.basis = ZA_BASIS_BEZIER;
    else
        return fail(ps, ZA_ERR_UNKNOWN_KEYWORD, t.line);
    t = lex_peek(&ps->lx);
    if (t.p != NULL && !t.first && tok_is(t, "kd")) {
        lex_next(&ps->lx);
        st = read_color(ps, &p.kd);
        if (st != ZA_OK)
            return st;
    }
    for (i = 0; i < 16 && st == ZA_OK; i++) {
        st = patch_number(ps, &p.cp[i].x);
        if (st == ZA_OK)
            st = patch_number(ps, &p.cp[i].y);
        if (st == ZA_OK)
            st = patch_number(ps, &p.cp[i].z);
    }
    if (st != ZA_OK)
        return st;
    t = lex_peek(&ps->lx);
    if (t.p != NULL && !t.first) /* a token after the 48th number */
        return fail(ps, ZA_ERR_COUNT, ps->kw_line);
    if (sc->n_patches >= ZA_MAX_PATCHES)
        return fail(ps, ZA_ERR_TOO_MANY_PATCHES, ps->kw_line);
    sc->patches[sc->n_patches++] = p;
    return ZA_OK;
}

/* ----------------------------------------------------------------- entry */

static void scene_defaults(za_scene *sc)
{
    memset(sc, 0, sizeof *sc);
    sc->width = ZA_MAX_W;
    sc->height = ZA_MAX_H;
}

static za_status parse_all(za_parser *ps)
{
    za_token t;
    za_status st;

    for (;;) {
        t = lex_next(&ps->lx);
        if (t.p == NULL)
            break;
        ps->kw_line = t.line;
        if (tok_is(t, "size"))
            st = parse_size(ps);
        else if (tok_is(t, "camera"))
            st = parse_camera(ps);
        else if (tok_is(t, "ambient"))
            st = parse_ambient(ps);
        else if (tok_is(t, "light"))
            st = parse_light(ps);
        else if (tok_is(t, "patch"))
            st = parse_patch(ps);
        else
            st = fail(ps, ZA_ERR_UNKNOWN_KEYWORD, t.line);
        if (st != ZA_OK)
            return st;
    }
    if (!ps->sc->has_camera)
        return fail(ps, ZA_ERR_NO_CAMERA, 0);
    if (ps->sc->n_patches == 0)
        return fail(ps, ZA_ERR_NO_PATCHES, 0);
    return ZA_OK;
}

za_status za_scene_parse(const char *text, size_t len, za_scene *out, int *err_line)
{
    za_parser ps;
    za_status st;

    memset(&ps, 0, sizeof ps);
    ps.lx.s = text;
    ps.lx.len = text != NULL ? len : 0;
    ps.lx.line = 1;
    ps.sc = out;
    scene_defaults(out);
    st = parse_all(&ps);
    if (err_line != NULL)
        *err_line = st == ZA_OK ? 0 : ps.err_line;
    return st;
}
