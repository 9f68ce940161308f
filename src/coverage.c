/* coverage.c - exact integer area coverage (see coverage.h). */
#include <string.h>

#include "coverage.h"

#define ONE ZA_SUBPX_ONE
#define N ZA_COVER_CELLS

typedef struct {
    int32_t gx, gy;
    int nx, ny;
    int32_t cover[N][N]; /* sum of signed dy, Q.7 */
    int32_t area[N][N];  /* sum of signed dy * (fx_a + fx_b), Q.14 */
} accum;

static int32_t floor_cell(int32_t x) { return za_asr32(x, ZA_SUBPX_BITS); }

/* Every cell an edge reaches lies in the box: its rows run from its upper
 * end's to its lower end's, its row cuts lie between its ends' x (floors
 * of values there), and a row segment's columns from the one holding its
 * left end (the left end exclusive when walking leftwards) to its right
 * end's. */
static inline void add(accum *a, int32_t row, int32_t col, int32_t dy, int32_t fsum)
{
    int r = (int)(row - a->gy), c = (int)(col - a->gx);
    a->cover[r][c] += dy;
    a->area[r][c] += dy * fsum;
}

/* One edge's part inside pixel row `row`, from (xa, ya) down to (xb, yb). */
static void row_segment(accum *a, int32_t row, int32_t xa, int32_t ya, int32_t xb, int32_t yb,
                        int sign)
{
    int64_t dy = yb - ya;
    int32_t x = xa, y = ya, col;
    if (xa == xb) {
        col = floor_cell(xa);
        add(a, row, col, sign * (int32_t)dy, 2 * (xa - col * ONE));
        return;
    }
    if (xa < xb) {
        int64_t dx = xb - xa;
        for (col = floor_cell(xa);; col++) {
            int32_t xn = (col + 1) * ONE, yn;
            if (xn >= xb) {
                add(a, row, col, sign * (yb - y), (x - col * ONE) + (xb - col * ONE));
                return;
            }
            yn = ya + (int32_t)za_div_floor64((int64_t)(xn - xa) * dy, dx);
            add(a, row, col, sign * (yn - y), (x - col * ONE) + ONE);
            x = xn;
            y = yn;
        }
    } else {
        int64_t dx = xa - xb;
        for (col = floor_cell(xa - 1);; col--) {
            int32_t xn = col * ONE, yn;
            if (xn <= xb) {
                add(a, row, col, sign * (yb - y), (x - col * ONE) + (xb - col * ONE));
                return;
            }
            yn = ya + (int32_t)za_div_floor64((int64_t)(xa - xn) * dy, dx);
            add(a, row, col, sign * (yn - y), x - col * ONE);
            x = xn;
            y = yn;
        }
    }
}

/* An edge, always walked from its upper end so that both pieces sharing it
 * cut it at the same points. */
static void edge(accum *a, int32_t x0, int32_t y0, int32_t x1, int32_t y1)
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
    for (row = floor_cell(y0); row <= last; row++) {
        int32_t yb = (row + 1) * ONE < y1 ? (row + 1) * ONE : y1;
        int32_t xb = yb == y1 ? x1 : x0 + (int32_t)za_div_floor64(dx * (yb - y0), dy);
        row_segment(a, row, xa, ya, xb, yb, sign);
        xa = xb;
        ya = yb;
    }
}

int za_cover_box(const int32_t *sx, const int32_t *sy, int n, int32_t *x0, int32_t *y0, int *nx, int *ny)
{
    int32_t xmin = sx[0], xmax = sx[0], ymin = sy[0], ymax = sy[0];
    for (int i = 1; i < n; i++) {
        xmin = za_min32(xmin, sx[i]);
        xmax = za_max32(xmax, sx[i]);
        ymin = za_min32(ymin, sy[i]);
        ymax = za_max32(ymax, sy[i]);
    }
    *x0 = floor_cell(xmin);
    *y0 = floor_cell(ymin);
    *nx = (int)(floor_cell(xmax) - *x0 + 1);
    *ny = (int)(floor_cell(ymax) - *y0 + 1);
    return *nx <= N && *ny <= N;
}

int za_cover_polygon(const int32_t *sx, const int32_t *sy, int n, za_cover *out)
{
    accum a;
    int64_t total = 0, twice = 0;
    if (!za_cover_box(sx, sy, n, &a.gx, &a.gy, &a.nx, &a.ny))
        return 0;
    /* orientation from the exact area of the corners (shoelace), not from
     * the rounded cells, so that slivers agree with their neighbours */
    for (int i = 0; i < n; i++) {
        int j = i + 1 == n ? 0 : i + 1;
        twice += (int64_t)sx[i] * sy[j] - (int64_t)sx[j] * sy[i];
    }
    if (twice == 0)
        return 0;
    out->orient = twice > 0 ? -1 : 1; /* the cells count the other way round */
    memset(a.cover, 0, (size_t)a.ny * sizeof a.cover[0]);
    memset(a.area, 0, (size_t)a.ny * sizeof a.area[0]);
    for (int i = 0; i < n; i++) {
        int j = i + 1 == n ? 0 : i + 1;
        edge(&a, sx[i], sy[i], sx[j], sy[j]);
    }
    out->x0 = a.gx;
    out->y0 = a.gy;
    out->nx = a.nx;
    out->ny = a.ny;
    /* cells where a folded piece cancels itself are clamped at 0; an empty
     * piece (the signed cells summing to 0) has no coverage */
    for (int r = 0; r < a.ny; r++) {
        int32_t run = 0;
        for (int c = 0; c < a.nx; c++) {
            int32_t v;
            run += a.cover[r][c];
            v = 2 * ONE * run - a.area[r][c];
            total += v;
            v *= out->orient;
            out->c[r][c] = v > 0 ? v : 0;
        }
    }
    return total != 0;
}
