/* coverage.c - exact integer area coverage (see coverage.h). */
#include <string.h>

#include "coverage.h"

#define ONE ZA_SUBPX_ONE
#define N ZA_COVER_CELLS

/* The cells' sums, in coordinates relative to the box's corner (every
 * vertex then lies in [0, nx * ONE) x [0, ny * ONE): a cell's row and
 * column are its coordinates' floors, and the cut points, which depend on
 * differences of coordinates only, are those of the absolute ones). */
typedef struct {
    int32_t cover; /* sum of signed dy, Q.7 */
    int32_t area;  /* sum of signed dy * (fx_a + fx_b), Q.14 */
} cell;

static int32_t floor_cell(int32_t x) { return za_asr32(x, ZA_SUBPX_BITS); }

/* floor(a / b) for b > 0 (za_div_floor64 without the divisor's sign). */
static ZA_ALWAYS_INLINE int64_t floor_by_positive(int64_t a, int64_t b)
{
    int64_t q = a / b;
    return q - (a % b < 0);
}

/* Every cell an edge reaches lies in the box: its rows run from its upper
 * end's to its lower end's, its row cuts lie between its ends' x (floors
 * of values there), and a row segment's columns from the one holding its
 * left end (the left end exclusive when walking leftwards) to its right
 * end's. */
static ZA_ALWAYS_INLINE void add(cell *c, int32_t dy, int32_t fsum)
{
    c->cover += dy;
    c->area += dy * fsum;
}

/* One edge's part inside pixel row `row` (its cells), from (xa, ya) down
 * to (xb, yb). */
static ZA_ALWAYS_INLINE void row_segment(cell *row, int32_t xa, int32_t ya, int32_t xb, int32_t yb, int sign)
{
    int64_t dy = yb - ya;
    int32_t x = xa, y = ya, col;
    if (xa == xb) {
        col = floor_cell(xa);
        add(&row[col], sign * (int32_t)dy, 2 * (xa - col * ONE));
        return;
    }
    if (xa < xb) {
        int64_t dx = xb - xa;
        for (col = floor_cell(xa);; col++) {
            int32_t xn = (col + 1) * ONE, yn;
            if (xn >= xb) {
                add(&row[col], sign * (yb - y), (x - col * ONE) + (xb - col * ONE));
                return;
            }
            yn = ya + (int32_t)((int64_t)(xn - xa) * dy / dx); /* >= 0 over > 0: the floor */
            add(&row[col], sign * (yn - y), (x - col * ONE) + ONE);
            x = xn;
            y = yn;
        }
    } else {
        int64_t dx = xa - xb;
        for (col = floor_cell(xa - 1);; col--) {
            int32_t xn = col * ONE, yn;
            if (xn <= xb) {
                add(&row[col], sign * (yb - y), (x - col * ONE) + (xb - col * ONE));
                return;
            }
            yn = ya + (int32_t)((int64_t)(xa - xn) * dy / dx); /* >= 0 over > 0: the floor */
            add(&row[col], sign * (yn - y), x - col * ONE);
            x = xn;
            y = yn;
        }
    }
}

/* An edge, always walked from its upper end so that both pieces sharing it
 * cut it at the same points. */
static ZA_ALWAYS_INLINE void edge(cell a[N][N], int32_t x0, int32_t y0, int32_t x1, int32_t y1)
{
    int sign = 1;
    int64_t dx, dy;
    int32_t xa, ya, row, last;
    if (y0 == y1)
        return;
    if (y0 > y1) {
        int32_t t = x0;
        x0 = x1;
        x1 = t;
        t = y0;
        y0 = y1;
        y1 = t;
        sign = -1;
    }
    dx = (int64_t)x1 - x0;
    dy = (int64_t)y1 - y0;
    xa = x0;
    ya = y0;
    last = floor_cell(y1 - 1);
    for (row = floor_cell(y0); row < last; row++) {
        int32_t yb = (row + 1) * ONE;
        int32_t xb = x0 + (int32_t)floor_by_positive(dx * (yb - y0), dy);
        row_segment(a[row], xa, ya, xb, yb, sign);
        xa = xb;
        ya = yb;
    }
    row_segment(a[last], xa, ya, x1, y1, sign);
}

/* The polygon's box (Q24.7) into lo[2] (x, y), hi[2], its cells into the rest. */
static ZA_ALWAYS_INLINE int box_of(const int32_t *sx, const int32_t *sy, int n, int32_t lo[2], int32_t hi[2],
                                   int32_t *x0, int32_t *y0, int *nx, int *ny)
{
    int32_t xmin = sx[0], xmax = sx[0], ymin = sy[0], ymax = sy[0];
    for (int i = 1; i < n; i++) {
        xmin = za_min32(xmin, sx[i]);
        xmax = za_max32(xmax, sx[i]);
        ymin = za_min32(ymin, sy[i]);
        ymax = za_max32(ymax, sy[i]);
    }
    lo[0] = xmin, lo[1] = ymin, hi[0] = xmax, hi[1] = ymax;
    *x0 = floor_cell(xmin);
    *y0 = floor_cell(ymin);
    *nx = (int)(floor_cell(xmax) - *x0 + 1);
    *ny = (int)(floor_cell(ymax) - *y0 + 1);
    return *nx <= N && *ny <= N;
}

int za_cover_box(const int32_t *sx, const int32_t *sy, int n, int32_t *x0, int32_t *y0, int *nx, int *ny)
{
    int32_t lo[2], hi[2];
    return box_of(sx, sy, n, lo, hi, x0, y0, nx, ny);
}

int za_cover_polygon(const int32_t *sx, const int32_t *sy, int n, za_cover *out)
{
    cell a[N][N];
    int32_t rx[ZA_LEAF_MAX_VERTS + 1], ry[ZA_LEAF_MAX_VERTS + 1], ox, oy;
    int64_t total = 0, twice = 0;
    if (n > ZA_LEAF_MAX_VERTS || !box_of(sx, sy, n, out->lo, out->hi, &out->x0, &out->y0, &out->nx, &out->ny))
        return 0;
    ox = out->x0 * ONE;
    oy = out->y0 * ONE;
    for (int i = 0; i < n; i++) {
        rx[i] = sx[i] - ox;
        ry[i] = sy[i] - oy;
    }
    rx[n] = rx[0];
    ry[n] = ry[0];
    /* orientation from the exact area of the corners (shoelace, the same
     * relative to any origin), not from the rounded cells, so that slivers
     * agree with their neighbours */
    for (int i = 0; i < n; i++)
        twice += (int64_t)rx[i] * ry[i + 1] - (int64_t)rx[i + 1] * ry[i];
    if (twice == 0)
        return 0;
    out->orient = twice > 0 ? -1 : 1; /* the cells count the other way round */
    memset(a, 0, (size_t)out->ny * sizeof a[0]);
    for (int i = 0; i < n; i++)
        edge(a, rx[i], ry[i], rx[i + 1], ry[i + 1]);
    /* cells where a folded piece cancels itself are clamped at 0; an empty
     * piece (the signed cells summing to 0) has no coverage */
    for (int r = 0; r < out->ny; r++) {
        int32_t run = 0;
        for (int c = 0; c < out->nx; c++) {
            int32_t v;
            run += a[r][c].cover;
            v = 2 * ONE * run - a[r][c].area;
            total += v;
            v *= out->orient;
            out->c[r][c] = v > 0 ? v : 0;
        }
    }
    return total != 0;
}
