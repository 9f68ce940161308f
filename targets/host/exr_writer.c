/* exr_writer.c - scanline OpenEXR output through OpenEXRCore (see the header).
 *
 * The write sequence (OpenEXRCore 3.1): start_write -> add_part ->
 * initialize_required_attr_simple -> add_channel ... -> write_header; then
 * one chunk at a time; at the end finish.  The library lists the channels
 * sorted by name, as the file stores them: they are matched by name.
 *
 * The sinks convert every sample straight into the chunk as the file lays
 * it out (per scanline, each channel's samples in the file's channel
 * order), so that NONE is written as it stands and ZIP / ZIPS are encoded
 * here: OpenEXR's byte reordering and predictor (below), then ISA-L's igzip
 * (zlib format), a tenth of the instructions of OpenEXRCore 3.1's own ZIP
 * encoder (zlib) for smaller files (README).  RLE and PIZ go through
 * OpenEXRCore's encode pipeline, its channels pointed into the same chunk.
 * A chunk whose lines are all 0 is encoded once per file and size, its
 * bytes written again for every other such chunk.
 *
 * Built as C11: OpenEXRCore's headers use an anonymous union.
 */
#include "exr_writer.h"
#include "out_file.h"
#include "za_pixel.h"

#include <errno.h>
#include <isa-l/igzip_lib.h>
#include <OpenEXR/openexr.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define EXRW_MAX_CH (5 + 2 * ZA_MAX_LIGHTS) /* the oracle's files add ndl.NAME */
#define EXRW_NAME_MAX (4 + ZA_NAME_MAX) /* "vis." + light name + NUL */
/* igzip's level for ZIP and ZIPS (README: sizes and instructions of each
 * level on the shipped scenes), and the work space it asks for. */
#define EXRW_ZIP_LEVEL 1
#define EXRW_ZIP_LEVEL_BUF ISAL_DEF_LVL1_DEFAULT

/* Samples are stored into the chunk in memory order, and EXR files are
 * little-endian. */
#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "exr_writer.c needs a little-endian host"
#endif

/* Channel order of an image file as the sink fills it. */
enum { CH_R, CH_G, CH_B, CH_A, CH_Z, CH_VIS0 };

typedef struct {
    char name[EXRW_NAME_MAX];
    exr_pixel_type_t type;
    int bytes;  /* per sample: 2 (HALF) or 4 (FLOAT) */
    size_t off; /* where its samples start in a packed scanline */
} exrw_chan;

struct exrw {
    char *path, *tmp;
    exr_context_t ctx; /* NULL once finished */
    int width, height, n_vis;
    int lines;   /* scanlines per chunk */
    int next_y;  /* next line expected */
    int chunk_y; /* first line of the buffered chunk */
    int nch;
    exrw_chan ch[EXRW_MAX_CH];
    exrw_compression codec;
    size_t line_bytes; /* one scanline of every channel */
    uint8_t *pack;     /* the buffered chunk as the file lays it out: lines * line_bytes */
    struct isal_zstream *zip;     /* ZIP, ZIPS: the encoder, */
    uint8_t *zlevel, *zin, *zout; /* its work space, the chunk predicted, deflated */
    /* zin holds the chunk of zin_n bytes (0: none yet) predicted from
     * lines spanning zin_span (as span): it is 128 wherever those spans
     * made no difference but at byte 0, the raw first byte
     * (exrw_zip_predict) */
    int *zin_span;
    size_t zin_n;
    exr_encode_pipeline_t pipe;   /* RLE, PIZ */
    int pipe_live;
    /* Per line of the chunk, [span[2 l], span[2 l + 1]): where its samples
     * may be non-zero (lo >= hi: the line is 0 throughout); the buffer is 0
     * elsewhere. */
    int *span;
    /* Every codec but NONE: the bytes written for a chunk of empty_n raw
     * bytes that are all 0 (empty_len of them), kept from the first such
     * chunk; 0 before.  Such a chunk encodes to the same bytes wherever it
     * lies, and most of a frame is empty. */
    uint8_t *empty;
    size_t empty_n, empty_len;
    exr_result_t (*compress_fn)(exr_encode_pipeline_t *);
    int failed; /* something went wrong: the file will not be committed */
    int closed; /* the temporary file is complete */
    int float_only; /* opened by exrw_open_float: takes exrw_float_line only */
};

/* ------------------------------------------------------------ messages */

/* OpenEXRCore reports through a callback; keep its last message so it can
 * be printed once, with the file name (the host is single-threaded). */
static char exrw_msg[256];

static void exrw_on_error(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    (void)ctxt;
    snprintf(exrw_msg, sizeof exrw_msg, "%s", msg ? msg : exr_get_default_error_message(code));
}

static void exrw_fail(exrw *w, const char *what, exr_result_t rv)
{
    if (!w->failed)
        fprintf(stderr, "zalpha: %s: %s: %s\n", w->path, what,
                exrw_msg[0] ? exrw_msg : exr_get_default_error_message(rv));
    exrw_msg[0] = '\0';
    w->failed = 1;
}

/* --------------------------------------------------------- conversions */

/* Every 16-bit code's half, converted once (a frame converts a million),
 * without floats: v / 8192 (Q3.13, v >= 1) is 2^e times 1.f for e =
 * floor(log2 v) - 13, a normal half of exponent field e + 15 whose 11
 * significant bits are v's leading ones, rounded to nearest, ties to even,
 * as imath_float_to_half rounds (test_e2e compares every code with it). */
static uint16_t half_of_q3_13[65536], half_of_q1_15[65536];
static int half_tables_ready;

static void half_tables(void)
{
    if (half_tables_ready)
        return;
    half_of_q3_13[0] = 0;
    for (uint32_t v = 1, b = 0; v < 2048; v++) { /* 11 bits or fewer: exact (b = floor(log2 v)) */
        b += v == 2u << b;
        half_of_q3_13[v] = (uint16_t)(((b + 2) << 10) + (v << (10 - b)) - 1024);
    }
    /* v = m 2^s + r: significand m (11 bits), r below its last bit */
    for (uint32_t s = 1; s <= 5; s++)
        for (uint32_t m = 1024; m < 2048; m++) {
            uint32_t h = ((s + 12) << 10) + m - 1024, half = 1u << (s - 1), r;
            uint16_t *t = half_of_q3_13 + (m << s);
            for (r = 0; r < half; r++)
                t[r] = (uint16_t)h;
            t[half] = (uint16_t)(h + (m & 1)); /* (m 2047 rounding up carries into the exponent) */
            for (r = half + 1; r < 2 * half; r++)
                t[r] = (uint16_t)(h + 1);
        }
    /* v / 32768 is v / 8192 a quarter: for v >= 2 both halves are normal
     * (>= 2^-14), rounded alike, their exponents 2 apart (the loop runs
     * over every code, so that it vectorizes; codes 0 and 1 after it) */
    for (uint32_t v = 0; v < 65536; v++)
        half_of_q1_15[v] = (uint16_t)(half_of_q3_13[v] - (2u << 10));
    half_of_q1_15[0] = 0;
    half_of_q1_15[1] = 1u << 9; /* 2^-15 = 2^9 times the least subnormal half, 2^-24 */
    half_tables_ready = 1;
}

static uint16_t q3_13_to_half(za_q3_13 v) { return half_of_q3_13[v]; }
static uint16_t q1_15_to_half(za_q1_15 v) { return half_of_q1_15[v]; }
static float q16_to_float(za_q16 v) { return (float)((double)v / 65536.0); }

/* ------------------------------------------------------- compression */

static const struct {
    const char *name;
    exr_compression_t exr;
} exrw_codecs[] = {
    [EXRW_NONE] = {"none", EXR_COMPRESSION_NONE}, [EXRW_RLE] = {"rle", EXR_COMPRESSION_RLE},
    [EXRW_ZIPS] = {"zips", EXR_COMPRESSION_ZIPS}, [EXRW_ZIP] = {"zip", EXR_COMPRESSION_ZIP},
    [EXRW_PIZ] = {"piz", EXR_COMPRESSION_PIZ},
};
#define EXRW_N_CODECS (int)(sizeof exrw_codecs / sizeof exrw_codecs[0])

static exrw_compression exrw_codec = EXRW_COMPRESSION_DEFAULT;

int exrw_compression_parse(const char *name, exrw_compression *c)
{
    for (int i = 0; i < EXRW_N_CODECS; i++)
        if (!strcmp(name, exrw_codecs[i].name)) {
            *c = (exrw_compression)i;
            return 0;
        }
    return -1;
}

void exrw_set_compression(exrw_compression c) { exrw_codec = c; }

/* ---------------------------------------------------------- the writer */

static void exrw_free(exrw *w)
{
    free(w->zip);
    free(w->zlevel);
    free(w->pack);
    free(w->zin);
    free(w->zout);
    free(w->span);
    free(w->zin_span);
    free(w->empty);
    free(w->path);
    free(w->tmp);
    free(w);
}

/* Finish the OpenEXR context, whatever state it is in. */
static void exrw_end_ctx(exrw *w)
{
    exr_result_t rv;
    if (w->pipe_live) {
        exr_encoding_destroy(w->ctx, &w->pipe);
        w->pipe_live = 0;
    }
    if (w->ctx) {
        rv = exr_finish(&w->ctx);
        w->ctx = NULL;
        if (rv != EXR_ERR_SUCCESS)
            exrw_fail(w, "cannot finish the file", rv);
    }
}

/* Each channel's place in a packed scanline, in the file's channel order. */
static int exrw_layout(exrw *w)
{
    const exr_attr_chlist_t *list = NULL;
    size_t off = 0;
    int c, k;
    if (exr_get_channels(w->ctx, 0, &list) != EXR_ERR_SUCCESS || list->num_channels != w->nch)
        return -1;
    for (k = 0; k < list->num_channels; k++) {
        for (c = 0; c < w->nch; c++)
            if (strcmp(list->entries[k].name.str, w->ch[c].name) == 0)
                break;
        if (c == w->nch || list->entries[k].pixel_type != w->ch[c].type)
            return -1;
        w->ch[c].off = off;
        off += (size_t)w->ch[c].bytes * (size_t)w->width;
    }
    w->line_bytes = off;
    return 0;
}

/* Create PATH.tmp.PID with these channels and write its header. */
static exrw *exrw_create(const char *path, int width, int height, int nch,
                         const char *const names[], const exr_pixel_type_t types[])
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    exr_result_t rv = EXR_ERR_SUCCESS;
    int32_t lines = 0;
    int part = 0, c, longnames = 0, zip;
    size_t tmplen, size;
    exrw *w;

    if (width < 1 || height < 1 || nch < 1 || nch > EXRW_MAX_CH) {
        fprintf(stderr, "zalpha: %s: bad image layout (%d x %d, %d channels)\n", path,
                width, height, nch);
        return NULL;
    }
    if (out_file_check("zalpha", path) != 0)
        return NULL;
    half_tables();
    w = calloc(1, sizeof *w);
    if (!w || !(w->path = strdup(path))) {
        fprintf(stderr, "zalpha: %s: %s\n", path, strerror(ENOMEM));
        free(w);
        return NULL;
    }
    tmplen = strlen(path) + 32;
    w->tmp = malloc(tmplen);
    if (!w->tmp) {
        fprintf(stderr, "zalpha: %s: %s\n", path, strerror(ENOMEM));
        exrw_free(w);
        return NULL;
    }
    snprintf(w->tmp, tmplen, "%s.tmp.%ld", path, (long)getpid());
    w->width = width;
    w->height = height;
    w->nch = nch;
    w->codec = exrw_codec;
    for (c = 0; c < nch; c++) {
        if (strlen(names[c]) >= sizeof w->ch[c].name) {
            fprintf(stderr, "zalpha: %s: channel name too long: %s\n", path, names[c]);
            exrw_free(w);
            return NULL;
        }
        strcpy(w->ch[c].name, names[c]);
        if (strlen(names[c]) > 31)
            longnames = 1; /* EXR names beyond 31 bytes need the long-name flag */
        w->ch[c].type = types[c];
        w->ch[c].bytes = types[c] == EXR_PIXEL_HALF ? 2 : 4;
    }

    exrw_msg[0] = '\0';
    init.error_handler_fn = exrw_on_error;
    rv = exr_start_write(&w->ctx, w->tmp, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv != EXR_ERR_SUCCESS) {
        w->ctx = NULL;
        exrw_fail(w, "cannot create the file", rv);
        unlink(w->tmp);
        exrw_free(w);
        return NULL;
    }
    rv = exr_add_part(w->ctx, NULL, EXR_STORAGE_SCANLINE, &part);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_initialize_required_attr_simple(w->ctx, part, width, height,
                                                 exrw_codecs[w->codec].exr);
    if (rv == EXR_ERR_SUCCESS && longnames)
        rv = exr_set_longname_support(w->ctx, 1);
    /* pLinear only steers lossy codecs; 0 is what OpenEXR's C++ API writes. */
    for (c = 0; c < nch && rv == EXR_ERR_SUCCESS; c++)
        rv = exr_add_channel(w->ctx, part, names[c], types[c], EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_write_header(w->ctx);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_scanlines_per_chunk(w->ctx, part, &lines);
    if (rv == EXR_ERR_SUCCESS && (lines < 1 || lines > 256))
        rv = EXR_ERR_INVALID_ATTR;
    if (rv != EXR_ERR_SUCCESS) {
        exrw_fail(w, "cannot write the header", rv);
        exrw_discard(w);
        return NULL;
    }
    w->lines = lines;
    if (exrw_layout(w) != 0) {
        exrw_fail(w, "cannot lay out the channels", EXR_ERR_INVALID_ARGUMENT);
        exrw_discard(w);
        return NULL;
    }
    size = (size_t)lines * w->line_bytes;
    zip = w->codec == EXRW_ZIP || w->codec == EXRW_ZIPS;
    w->pack = calloc(1, size);
    w->span = calloc((size_t)lines * 2, sizeof *w->span);
    if (w->codec != EXRW_NONE)
        w->empty = malloc(size);
    if (zip) {
        w->zin = malloc(size);
        w->zout = malloc(size);
        w->zin_span = calloc((size_t)lines * 2, sizeof *w->zin_span);
        if (w->zin)
            memset(w->zin, 128, size);
        /* Cleared: isal_deflate_stateless_init leaves fields of the stream
         * that igzip then reads (valgrind), and the bytes it writes must
         * not depend on what the heap held before. */
        w->zip = calloc(1, sizeof *w->zip);
        w->zlevel = calloc(1, EXRW_ZIP_LEVEL_BUF);
    }
    if (!w->pack || !w->span || (w->codec != EXRW_NONE && !w->empty) ||
        (zip && (!w->zin || !w->zout || !w->zin_span || !w->zip || !w->zlevel))) {
        fprintf(stderr, "zalpha: %s: %s\n", path, strerror(ENOMEM));
        w->failed = 1;
        exrw_discard(w);
        return NULL;
    }
    return w;
}

/* OpenEXRCore 3.1's ZIP encoder keeps the deflated bytes when they are
 * exactly as long as the raw ones, and its decoder then takes them for raw
 * data (OpenEXR issue #2306, fixed upstream after 3.4).  Its RLE and PIZ
 * encoders are held to the same rule: such chunks are stored raw (sizes
 * equal means "not compressed" to every reader). */
static exr_result_t exrw_compress_guard(exr_encode_pipeline_t *p)
{
    exrw *w = p->encoding_user_data;
    exr_result_t rv = w->compress_fn(p);
    if (rv == EXR_ERR_SUCCESS && p->compressed_buffer != p->packed_buffer &&
        p->compressed_bytes >= p->packed_bytes) {
        if (p->compressed_alloc_size < p->packed_bytes)
            return EXR_ERR_OUT_OF_MEMORY;
        memcpy(p->compressed_buffer, p->packed_buffer, p->packed_bytes);
        p->compressed_bytes = p->packed_bytes;
    }
    return rv;
}

static void exrw_hook_compress(exrw *w)
{
    w->pipe.encoding_user_data = w;
    if (w->pipe.compress_fn && w->pipe.compress_fn != exrw_compress_guard) {
        w->compress_fn = w->pipe.compress_fn;
        w->pipe.compress_fn = exrw_compress_guard;
    }
}

/* The loops below work in blocks of this many bytes: a fixed trip count
 * lets the compiler vectorize them at -O2. */
#define EXRW_BLOCK 16

/* Bytes [a0, b0) of p but not [a1, b1) (none when a1 >= b1) set to v. */
static void exrw_fill_outside(uint8_t *p, int v, size_t a0, size_t b0, size_t a1, size_t b1)
{
    size_t s;
    if (a1 >= b1)
        a1 = b1 = b0;
    if (a0 < a1 && a0 < b0)
        memset(p + a0, v, (a1 < b0 ? a1 : b0) - a0);
    s = a0 > b1 ? a0 : b1;
    if (s < b0)
        memset(p + s, v, b0 - s);
}

/* OpenEXR's ZIP pre-pass makes of n packed bytes p the even bytes then the
 * odd ones (h = n / 2 of each), then replaces every byte but the first by
 * its difference from the one before, plus 128, mod 256 (adding 128 flips
 * the top bit).  Bytes k in [a, e) of each half, 0 < a, e <= h, into lo
 * and hi (the halves apart, so that the compiler needs no alias check to
 * vectorize). */
static void exrw_predict_run(const uint8_t *restrict p, size_t a, size_t e, uint8_t *restrict lo,
                             uint8_t *restrict hi)
{
    size_t k = a, j;
    for (; k + EXRW_BLOCK <= e; k += EXRW_BLOCK)
        for (j = 0; j < EXRW_BLOCK; j++) {
            lo[k + j] = (uint8_t)((p[2 * (k + j)] - p[2 * (k + j) - 2]) ^ 128);
            hi[k + j] = (uint8_t)((p[2 * (k + j) + 1] - p[2 * (k + j) - 1]) ^ 128);
        }
    for (; k < e; k++) {
        lo[k] = (uint8_t)((p[2 * k] - p[2 * k - 2]) ^ 128);
        hi[k] = (uint8_t)((p[2 * k + 1] - p[2 * k - 1]) ^ 128);
    }
}

/* Bytes k and h + k of the predicted chunk for k in [a, b), b <= h + 1,
 * into d: byte 0 is p[0], byte h is p[1] less p[n - 2] (the last even
 * byte), the others as exrw_predict_run. */
static void exrw_predict(const uint8_t *p, size_t n, size_t a, size_t b, uint8_t *d)
{
    size_t h = n / 2;
    if (a == 0 || b > h)
        d[h] = (uint8_t)((p[1] - p[n - 2]) ^ 128);
    if (a == 0 && b > 0)
        d[a++] = p[0];
    if (a < b && a < h)
        exrw_predict_run(p, a, b < h ? b : h, d, d + h);
}

/* Where line l's channel c, its samples 0 outside span [lo, hi) (bytes
 * [ps, pe) of the chunk), can make bytes k and h + k of the predicted
 * chunk differ from 128 (a difference reads the byte before): k in
 * [ps / 2, pe / 2 + 1) = [*a, *b).  0 when nowhere. */
static int exrw_predicted(const exrw *w, int l, int c, const int *span, size_t *a, size_t *b)
{
    size_t base = (size_t)l * w->line_bytes + w->ch[c].off, bytes = (size_t)w->ch[c].bytes;
    if (span[2 * l] >= span[2 * l + 1])
        return 0;
    *a = (base + (size_t)span[2 * l] * bytes) / 2;
    *b = (base + (size_t)span[2 * l + 1] * bytes) / 2 + 1;
    return 1;
}

/* The packed chunk (n bytes) predicted into zin, computed only where its
 * lines' spans make it differ from 128, after the last chunk's differences
 * (n0 bytes) outside those are undone.  Whole lines in a row are one run. */
static void exrw_zip_predict(exrw *w, size_t n)
{
    size_t n0 = w->zin_n, h0 = n0 / 2, a0, b0, a1, b1, run_a = 0, run_b = 0;
    int lines = (int)(n / w->line_bytes), l, c;
    const int *s = w->span, *s0 = w->zin_span;
    for (l = 0; l < (int)(n0 / w->line_bytes); l++)
        for (c = 0; c < w->nch; c++) {
            if ((n0 == n && s0[2 * l] == s[2 * l] && s0[2 * l + 1] == s[2 * l + 1]) ||
                !exrw_predicted(w, l, c, s0, &a0, &b0))
                break; /* the same span, or none: nothing to undo on this line */
            if (n0 != n || !exrw_predicted(w, l, c, s, &a1, &b1))
                a1 = b1 = 0;
            exrw_fill_outside(w->zin, 128, a0, b0, a1, b1);
            exrw_fill_outside(w->zin, 128, h0 + a0, h0 + b0 < n0 ? h0 + b0 : n0, h0 + a1,
                              h0 + b1 < n0 ? h0 + b1 : n0);
        }
    for (l = 0; l < lines; l++) {
        if (s[2 * l] == 0 && s[2 * l + 1] == w->width) { /* [l LB / 2, (l + 1) LB / 2 + 1) */
            size_t a = (size_t)l * w->line_bytes / 2;
            if (a + 1 != run_b) {
                if (run_a < run_b)
                    exrw_predict(w->pack, n, run_a, run_b, w->zin);
                run_a = a;
            }
            run_b = a + w->line_bytes / 2 + 1;
            continue;
        }
        for (c = 0; c < w->nch; c++)
            if (exrw_predicted(w, l, c, s, &a1, &b1))
                exrw_predict(w->pack, n, a1, b1, w->zin);
    }
    if (run_a < run_b)
        exrw_predict(w->pack, n, run_a, run_b, w->zin);
    w->zin[0] = w->pack[0];
    memcpy(w->zin_span, s, (size_t)lines * 2 * sizeof *s);
    w->zin_n = n;
}

/* The packed chunk (n bytes) predicted and deflated into zout: *len its
 * length, or 0 when that is not shorter than n.  0, or -1 when igzip fails
 * otherwise. */
static int exrw_zip(exrw *w, size_t n, size_t *len)
{
    int rc;
    struct isal_zstream *z = w->zip;
    exrw_zip_predict(w, n); /* n is even: samples are 2 or 4 bytes */
    isal_deflate_stateless_init(z);
    z->level = EXRW_ZIP_LEVEL;
    z->level_buf = w->zlevel;
    z->level_buf_size = EXRW_ZIP_LEVEL_BUF;
    z->gzip_flag = IGZIP_ZLIB;
    z->end_of_stream = 1;
    z->flush = NO_FLUSH;
    z->next_in = w->zin;
    z->avail_in = (uint32_t)n;
    z->next_out = w->zout;
    z->avail_out = (uint32_t)(n - 1);
    rc = isal_deflate_stateless(z);
    *len = rc == COMP_OK ? z->total_out : 0;
    return rc == COMP_OK || rc == STATELESS_OVERFLOW ? 0 : -1;
}

/* RLE and PIZ: OpenEXRCore's encode pipeline, reading the packed chunk. */
static exr_result_t exrw_encode_pipeline(exrw *w)
{
    exr_chunk_info_t cinfo;
    exr_result_t rv;
    int c, k, first = !w->pipe_live;

    rv = exr_write_scanline_chunk_info(w->ctx, 0, w->chunk_y, &cinfo);
    if (rv == EXR_ERR_SUCCESS && cinfo.height != w->next_y - w->chunk_y)
        rv = EXR_ERR_INCORRECT_CHUNK;
    if (rv == EXR_ERR_SUCCESS) {
        rv = first ? exr_encoding_initialize(w->ctx, 0, &cinfo, &w->pipe)
                   : exr_encoding_update(w->ctx, 0, &cinfo, &w->pipe);
        if (first && rv == EXR_ERR_SUCCESS)
            w->pipe_live = 1;
    }
    for (k = 0; rv == EXR_ERR_SUCCESS && k < w->pipe.channel_count; k++) {
        exr_coding_channel_info_t *ci = &w->pipe.channels[k];
        for (c = 0; c < w->nch; c++)
            if (strcmp(ci->channel_name, w->ch[c].name) == 0)
                break;
        if (c == w->nch || ci->data_type != (uint16_t)w->ch[c].type) {
            rv = EXR_ERR_INVALID_ARGUMENT;
            break;
        }
        ci->user_bytes_per_element = (int16_t)w->ch[c].bytes;
        ci->user_data_type = (uint16_t)w->ch[c].type;
        ci->user_pixel_stride = w->ch[c].bytes;
        ci->user_line_stride = (int32_t)w->line_bytes;
        ci->encode_from_ptr = w->pack + w->ch[c].off;
    }
    if (rv == EXR_ERR_SUCCESS && w->pipe.channel_count != w->nch)
        rv = EXR_ERR_INVALID_ARGUMENT;
    if (rv == EXR_ERR_SUCCESS && first)
        rv = exr_encoding_choose_default_routines(w->ctx, 0, &w->pipe);
    if (rv == EXR_ERR_SUCCESS) {
        exrw_hook_compress(w);
        rv = exr_encoding_run(w->ctx, 0, &w->pipe);
    }
    return rv;
}

/* Encode and write the buffered lines chunk_y .. next_y-1.  A deflated
 * chunk must be shorter than the raw one (a reader takes a chunk as long
 * as the raw data for raw data): otherwise the raw bytes are written. */
static int exrw_flush(exrw *w)
{
    size_t n = (size_t)(w->next_y - w->chunk_y) * w->line_bytes, len = n;
    const uint8_t *data = w->pack;
    exr_result_t rv;
    int l, empty = w->empty != NULL;

    for (l = 0; empty && l < w->next_y - w->chunk_y; l++)
        empty = w->span[2 * l] >= w->span[2 * l + 1];
    if (empty && w->empty_n == n) {
        rv = exr_write_scanline_chunk(w->ctx, 0, w->chunk_y, w->empty, w->empty_len);
    } else if (w->codec == EXRW_RLE || w->codec == EXRW_PIZ) {
        rv = exrw_encode_pipeline(w);
        /* what the pipeline wrote (OpenEXRCore's default_write_chunk) */
        data = w->pipe.compressed_buffer;
        len = (size_t)w->pipe.compressed_bytes;
    } else {
        size_t z = 0;
        if (w->zip && exrw_zip(w, n, &z) != 0) {
            fprintf(stderr, "zalpha: %s: igzip cannot compress\n", w->path);
            w->failed = 1;
            return -1;
        }
        if (z > 0) {
            data = w->zout;
            len = z;
        }
        rv = exr_write_scanline_chunk(w->ctx, 0, w->chunk_y, data, len);
    }
    if (rv != EXR_ERR_SUCCESS) {
        exrw_fail(w, "cannot write scanlines", rv);
        return -1;
    }
    if (empty && w->empty_n != n && len <= n) { /* the file's first empty chunk of n bytes */
        memcpy(w->empty, data, len);
        w->empty_n = n;
        w->empty_len = len;
    }
    w->chunk_y = w->next_y;
    return 0;
}

/* Where line y of channel c goes in the chunk buffer. */
static void *exrw_row(exrw *w, int c, int y)
{
    return w->pack + (size_t)(y - w->chunk_y) * w->line_bytes + w->ch[c].off;
}

/* After line next_y was stored, its samples 0 outside [lo, hi): flush
 * when the chunk or the image is complete. */
static int exrw_line_done(exrw *w, int lo, int hi)
{
    int l = w->next_y - w->chunk_y;
    w->span[2 * l] = lo;
    w->span[2 * l + 1] = hi;
    w->next_y++;
    if (w->next_y - w->chunk_y == w->lines || w->next_y == w->height)
        return exrw_flush(w);
    return 0;
}

/* The OR of n samples from p: in blocks of EXRW_BLOCK (vectorized), then
 * one at a time. */
#define EXRW_OR_RUN(type, p, n, bits)                                   \
    do {                                                                \
        const type *q_ = (p);                                           \
        type acc_[EXRW_BLOCK] = {0};                                    \
        int k_ = 0;                                                     \
        for (; k_ + EXRW_BLOCK <= (n); k_ += EXRW_BLOCK)                \
            for (int j_ = 0; j_ < EXRW_BLOCK; j_++)                     \
                acc_[j_] |= q_[k_ + j_];                                \
        for (; k_ < (n); k_++)                                          \
            acc_[0] |= q_[k_];                                          \
        for (int j_ = 0; j_ < EXRW_BLOCK; j_++)                         \
            (bits) |= (uint32_t)acc_[j_];                               \
    } while (0)

/* Whether every channel but A is 0 over [lo, hi). */
static int exrw_zero_run(const za_scanline *line, int lo, int hi)
{
    uint32_t bits = 0;
    int n = hi - lo, v;
    EXRW_OR_RUN(za_q3_13, line->r + lo, n, bits);
    EXRW_OR_RUN(za_q3_13, line->g + lo, n, bits);
    EXRW_OR_RUN(za_q3_13, line->b + lo, n, bits);
    EXRW_OR_RUN(za_q16, line->z + lo, n, bits);
    for (v = 0; v < line->n_vis; v++)
        EXRW_OR_RUN(za_q1_15, line->vis[v] + lo, n, bits);
    return bits == 0;
}

int exrw_sink(void *ctx, const za_scanline *line)
{
    exrw *w = ctx;
    uint16_t *r, *g, *b, *a;
    uint8_t *z; /* floats, stored by memcpy: with an odd width and 1 or 3
                 * lights a line is 2 mod 4 bytes, so Z may be misaligned */
    int x, v, c, lo, hi, lo0, hi0;
    const int *held;

    if (w->failed || w->closed)
        return 1;
    if (line->y != w->next_y || line->width != w->width || line->n_vis != w->n_vis ||
        w->nch != CH_VIS0 + w->n_vis || w->float_only) {
        fprintf(stderr, "zalpha: %s: unexpected scanline %d (width %d, %d lights)\n", w->path,
                line->y, line->width, line->n_vis);
        w->failed = 1;
        return 1;
    }
    r = exrw_row(w, CH_R, line->y);
    g = exrw_row(w, CH_G, line->y);
    b = exrw_row(w, CH_B, line->y);
    a = exrw_row(w, CH_A, line->y);
    z = exrw_row(w, CH_Z, line->y);
    /* most of a frame is empty: convert only between the first and the
     * last pixel with A > 0 when every channel is 0 outside them (its
     * half is 0 bits, half_of_*[0], as is 0.0f), else the whole row;
     * looking only inside what the line does not promise 0 */
    za_scanline_span(line, &lo0, &hi0);
    for (hi = hi0; hi > lo0 && line->a[hi - 1] == 0; hi--)
        ;
    for (lo = lo0; lo < hi && line->a[lo] == 0; lo++)
        ;
    if (!exrw_zero_run(line, lo0, lo) || !exrw_zero_run(line, hi, hi0))
        lo = lo0, hi = hi0;
    /* zeros where the buffer's line held samples the new ones do not
     * overwrite (it is 0 outside its span) */
    held = w->span + 2 * (line->y - w->chunk_y);
    if (held[0] < held[1] && (held[0] < lo || held[1] > hi))
        for (c = 0; c < w->nch; c++) {
            size_t size = (size_t)w->ch[c].bytes;
            exrw_fill_outside(exrw_row(w, c, line->y), 0, (size_t)held[0] * size,
                              (size_t)held[1] * size, (size_t)lo * size, (size_t)hi * size);
        }
    for (x = lo; x < hi; x++) {
        r[x] = q3_13_to_half(line->r[x]);
        g[x] = q3_13_to_half(line->g[x]);
        b[x] = q3_13_to_half(line->b[x]);
        a[x] = q1_15_to_half(line->a[x]);
        float zf = q16_to_float(line->z[x]);
        memcpy(z + 4 * (size_t)x, &zf, sizeof zf);
    }
    for (v = 0; v < w->n_vis; v++) {
        uint16_t *out = exrw_row(w, CH_VIS0 + v, line->y);
        for (x = lo; x < hi; x++)
            out[x] = q1_15_to_half(line->vis[v][x]);
    }
    return exrw_line_done(w, lo, hi) != 0;
}

exrw *exrw_open(const char *path, int width, int height, int n_lights,
                const char *const light_names[])
{
    static const char *const base[] = {"R", "G", "B", "A", "Z"};
    char vis[ZA_MAX_LIGHTS][EXRW_NAME_MAX];
    const char *names[EXRW_MAX_CH];
    exr_pixel_type_t types[EXRW_MAX_CH];
    exrw *w;
    int c, i;

    if (n_lights < 0 || n_lights > ZA_MAX_LIGHTS) {
        fprintf(stderr, "zalpha: %s: %d lights (at most %d)\n", path, n_lights, ZA_MAX_LIGHTS);
        return NULL;
    }
    for (c = 0; c < CH_VIS0; c++) {
        names[c] = base[c];
        types[c] = c == CH_Z ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF;
    }
    for (i = 0; i < n_lights; i++) {
        for (c = 0; c < i; c++)
            if (strcmp(light_names[c], light_names[i]) == 0) {
                fprintf(stderr, "zalpha: %s: two lights named %s\n", path, light_names[i]);
                return NULL;
            }
        if (strlen(light_names[i]) + 5 > sizeof vis[i] || light_names[i][0] == '\0') {
            fprintf(stderr, "zalpha: %s: bad light name \"%s\"\n", path, light_names[i]);
            return NULL;
        }
        snprintf(vis[i], sizeof vis[i], "vis.%s", light_names[i]);
        names[CH_VIS0 + i] = vis[i];
        types[CH_VIS0 + i] = EXR_PIXEL_HALF;
    }
    w = exrw_create(path, width, height, CH_VIS0 + n_lights, names, types);
    if (w)
        w->n_vis = n_lights;
    return w;
}

int exrw_close(exrw *w)
{
    if (w->closed)
        return 0;
    if (!w->failed && w->next_y != w->height) {
        fprintf(stderr, "zalpha: %s: only %d of %d scanlines arrived\n", w->path, w->next_y,
                w->height);
        w->failed = 1;
    }
    exrw_end_ctx(w);
    if (w->failed) {
        unlink(w->tmp);
        return -1;
    }
    w->closed = 1;
    return 0;
}

int exrw_commit(exrw *w)
{
    if (!w->closed || w->failed) {
        exrw_discard(w);
        return -1;
    }
    if (rename(w->tmp, w->path) != 0) {
        fprintf(stderr, "zalpha: %s: cannot rename %s: %s\n", w->path, w->tmp, strerror(errno));
        exrw_discard(w);
        return -1;
    }
    exrw_free(w);
    return 0;
}

void exrw_discard(exrw *w)
{
    if (!w)
        return;
    w->failed = 1; /* finishing a half-written context is not an error to report */
    exrw_end_ctx(w);
    exrw_msg[0] = '\0';
    if (unlink(w->tmp) != 0 && errno != ENOENT)
        fprintf(stderr, "zalpha: %s: cannot remove %s: %s\n", w->path, w->tmp, strerror(errno));
    exrw_free(w);
}

/* ---------------------------------------------------- float-only files */

exrw *exrw_open_float(const char *path, int width, int height, int nch, const char *const names[])
{
    exr_pixel_type_t types[EXRW_MAX_CH];
    exrw *w;
    int c;
    if (nch < 1 || nch > EXRW_MAX_CH) {
        fprintf(stderr, "zalpha: %s: %d channels (at most %d)\n", path, nch, EXRW_MAX_CH);
        return NULL;
    }
    for (c = 0; c < nch; c++)
        types[c] = EXR_PIXEL_FLOAT;
    w = exrw_create(path, width, height, nch, names, types);
    if (w)
        w->float_only = 1;
    return w;
}

int exrw_float_line(exrw *w, int y, const float *const rows[])
{
    int c;
    if (w->failed || w->closed)
        return 1;
    if (y != w->next_y || !w->float_only) {
        fprintf(stderr, "zalpha: %s: unexpected float line %d\n", w->path, y);
        w->failed = 1;
        return 1;
    }
    for (c = 0; c < w->nch; c++)
        memcpy(exrw_row(w, c, y), rows[c], sizeof(float) * (size_t)w->width);
    return exrw_line_done(w, 0, w->width) != 0;
}

/* ------------------------------------------------------------ light maps */

/* Channel order of a light map as written here (the file sorts them). */
enum { LM_UPPER_Z, LM_LOWER_Z, LM_UPPER_A, LM_LOWER_A, LM_NCH };

exrw *exrw_light_map(const char *path, int light)
{
    static const char *const names[LM_NCH] = {"upper.Z", "lower.Z", "upper.A", "lower.A"};
    static const exr_pixel_type_t types[LM_NCH] = {EXR_PIXEL_FLOAT, EXR_PIXEL_FLOAT,
                                                   EXR_PIXEL_HALF, EXR_PIXEL_HALF};
    static za_q16 depth[ZA_LIGHT_MAP_SIZE];
    static za_q1_15 alpha[ZA_LIGHT_MAP_SIZE];
    za_light_map_info info;
    za_status s = ZA_OK;
    exrw *w;
    int x, y, layer;

    /* The row buffers hold ZA_LIGHT_MAP_SIZE entries, zalpha.h's bound; the
     * size the core reports is checked against it all the same. */
    s = za_light_map_row(light, 0, 0, depth, alpha, &info);
    if (s != ZA_OK) {
        fprintf(stderr, "zalpha: %s: light %d: %s\n", path, light, za_status_message(s));
        return NULL;
    }
    if (info.width < 1 || info.width > ZA_LIGHT_MAP_SIZE || info.height < 1 ||
        info.height > ZA_LIGHT_MAP_SIZE) {
        fprintf(stderr, "zalpha: %s: light %d: bad light map size %d x %d\n", path, light,
                info.width, info.height);
        return NULL;
    }
    w = exrw_create(path, info.width, info.height, LM_NCH, names, types);
    if (!w)
        return NULL;
    for (y = 0; y < w->height && !w->failed; y++) {
        for (layer = 0; layer < 2; layer++) {
            float *z = exrw_row(w, layer ? LM_LOWER_Z : LM_UPPER_Z, y);
            uint16_t *a = exrw_row(w, layer ? LM_LOWER_A : LM_UPPER_A, y);
            s = za_light_map_row(light, layer, y, depth, alpha, &info);
            if (s != ZA_OK) {
                fprintf(stderr, "zalpha: %s: light %d, layer %d, row %d: %s\n", path, light,
                        layer, y, za_status_message(s));
                w->failed = 1;
                break;
            }
            if (info.width != w->width || info.height != w->height) {
                fprintf(stderr, "zalpha: %s: light %d: light map size changed\n", path, light);
                w->failed = 1;
                break;
            }
            for (x = 0; x < w->width; x++) {
                z[x] = q16_to_float(depth[x]);
                a[x] = q1_15_to_half(alpha[x]);
            }
        }
        if (!w->failed && exrw_line_done(w, 0, w->width) != 0)
            break;
    }
    if (exrw_close(w) != 0) {
        exrw_discard(w);
        return NULL;
    }
    return w;
}
