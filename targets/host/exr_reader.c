/* exr_reader.c - OpenEXR scanline files into float arrays (see the header).
 *
 * The read sequence (OpenEXRCore 3.1): start_read (parses the header) ->
 * get_count / get_storage / get_data_window / get_channels ->
 * per chunk read_scanline_chunk_info, decoding_initialize (first) or
 * decoding_update, point every channel at its float destination,
 * decoding_choose_default_routines (first), decoding_run; then
 * decoding_destroy and finish.
 *
 * Built as C11: OpenEXRCore's headers use an anonymous union.
 */
#include "exr_reader.h"

#include <OpenEXR/openexr.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char exrr_msg[256];

static void exrr_on_error(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    (void)ctxt;
    snprintf(exrr_msg, sizeof exrr_msg, "%s", msg ? msg : exr_get_default_error_message(code));
}

static void exrr_err(char *err, size_t errlen, const char *what, exr_result_t rv)
{
    if (errlen)
        snprintf(err, errlen, "%s: %s", what,
                 exrr_msg[0] ? exrr_msg : exr_get_default_error_message(rv));
    exrr_msg[0] = '\0';
}

static const char *exrr_compression_name(exr_compression_t c)
{
    static const char *const names[] = {"none", "rle",  "zips", "zip",  "piz",
                                        "pxr24", "b44", "b44a", "dwaa", "dwab"};
    return (unsigned)c < sizeof names / sizeof names[0] ? names[c] : "unknown";
}

void exrr_free(exrr_image *img)
{
    int c;
    for (c = 0; c < img->n_channels; c++) {
        free(img->channels[c].name);
        free(img->channels[c].data);
    }
    free(img->channels);
    memset(img, 0, sizeof *img);
}

const exrr_channel *exrr_find(const exrr_image *img, const char *name)
{
    int c;
    for (c = 0; c < img->n_channels; c++)
        if (strcmp(img->channels[c].name, name) == 0)
            return &img->channels[c];
    return NULL;
}

/* Decode every chunk into the float arrays. */
static exr_result_t exrr_decode(exr_context_t ctx, exrr_image *img, const exr_attr_box2i_t *dw)
{
    exr_decode_pipeline_t pipe = EXR_DECODE_PIPELINE_INITIALIZER;
    exr_chunk_info_t cinfo;
    exr_result_t rv = EXR_ERR_SUCCESS;
    int32_t lines = 0;
    int live = 0, y, k;
    const exrr_channel *ch;

    rv = exr_get_scanlines_per_chunk(ctx, 0, &lines);
    if (rv == EXR_ERR_SUCCESS && lines < 1)
        rv = EXR_ERR_INVALID_ATTR;
    for (y = dw->min.y; rv == EXR_ERR_SUCCESS && y <= dw->max.y; y += lines) {
        rv = exr_read_scanline_chunk_info(ctx, 0, y, &cinfo);
        if (rv != EXR_ERR_SUCCESS)
            break;
        if (cinfo.start_y < dw->min.y || cinfo.height < 1 ||
            cinfo.start_y + cinfo.height - 1 > dw->max.y || cinfo.width != img->width) {
            rv = EXR_ERR_CORRUPT_CHUNK;
            break;
        }
        if (!live) {
            rv = exr_decoding_initialize(ctx, 0, &cinfo, &pipe);
            live = rv == EXR_ERR_SUCCESS;
        } else {
            rv = exr_decoding_update(ctx, 0, &cinfo, &pipe);
        }
        for (k = 0; rv == EXR_ERR_SUCCESS && k < pipe.channel_count; k++) {
            exr_coding_channel_info_t *ci = &pipe.channels[k];
            ch = exrr_find(img, ci->channel_name);
            if (!ch || ci->height != cinfo.height || ci->width != img->width) {
                rv = EXR_ERR_CORRUPT_CHUNK;
                break;
            }
            ci->decode_to_ptr = (uint8_t *)(ch->data + (size_t)(cinfo.start_y - dw->min.y) *
                                                           (size_t)img->width);
            ci->user_pixel_stride = (int32_t)sizeof(float);
            ci->user_line_stride = (int32_t)(sizeof(float) * (size_t)img->width);
            ci->user_bytes_per_element = (int16_t)sizeof(float);
            ci->user_data_type = EXR_PIXEL_FLOAT;
        }
        if (rv == EXR_ERR_SUCCESS && y == dw->min.y)
            rv = exr_decoding_choose_default_routines(ctx, 0, &pipe);
        if (rv == EXR_ERR_SUCCESS)
            rv = exr_decoding_run(ctx, 0, &pipe);
    }
    if (live)
        exr_decoding_destroy(ctx, &pipe);
    return rv;
}

int exrr_load(const char *path, exrr_image *img, char *err, size_t errlen)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    exr_context_t ctx = NULL;
    exr_result_t rv;
    exr_storage_t storage;
    exr_compression_t comp;
    exr_attr_box2i_t dw;
    const exr_attr_chlist_t *chl = NULL;
    int count = 0, c;
    int64_t w64, h64;

    memset(img, 0, sizeof *img);
    if (errlen)
        err[0] = '\0';
    exrr_msg[0] = '\0';
    init.error_handler_fn = exrr_on_error;
    rv = exr_start_read(&ctx, path, &init);
    if (rv != EXR_ERR_SUCCESS) {
        exrr_err(err, errlen, "cannot open", rv);
        if (ctx)
            exr_finish(&ctx);
        return -1;
    }
    rv = exr_get_count(ctx, &count);
    if (rv == EXR_ERR_SUCCESS && count != 1) {
        snprintf(err, errlen, "%d parts (expected 1)", count);
        goto fail_quiet;
    }
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_storage(ctx, 0, &storage);
    if (rv == EXR_ERR_SUCCESS && storage != EXR_STORAGE_SCANLINE) {
        snprintf(err, errlen, "not a scanline image");
        goto fail_quiet;
    }
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_compression(ctx, 0, &comp);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_data_window(ctx, 0, &dw);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_channels(ctx, 0, &chl);
    if (rv != EXR_ERR_SUCCESS) {
        exrr_err(err, errlen, "cannot read the header", rv);
        goto fail_quiet;
    }
    w64 = (int64_t)dw.max.x - dw.min.x + 1;
    h64 = (int64_t)dw.max.y - dw.min.y + 1;
    /* The header alone decides how much memory the image takes, here and in
     * OpenEXRCore's decoder (a 557-byte file claiming 84 million columns
     * asked it for 3.5 GB): bound the samples before anything is allocated. */
    if (w64 < 1 || h64 < 1 || w64 > EXRR_MAX_SAMPLES || h64 > EXRR_MAX_SAMPLES ||
        w64 * h64 > EXRR_MAX_SAMPLES || w64 * h64 * chl->num_channels > EXRR_MAX_SAMPLES) {
        snprintf(err, errlen, "unreasonable image %lld x %lld, %d channels (at most %lld samples)",
                 (long long)w64, (long long)h64, chl->num_channels, (long long)EXRR_MAX_SAMPLES);
        goto fail_quiet;
    }
    img->width = (int)w64;
    img->height = (int)h64;
    img->x_min = dw.min.x;
    img->y_min = dw.min.y;
    snprintf(img->compression, sizeof img->compression, "%s", exrr_compression_name(comp));
    if (chl->num_channels < 1) {
        snprintf(err, errlen, "no channels");
        goto fail_quiet;
    }
    img->channels = calloc((size_t)chl->num_channels, sizeof *img->channels);
    if (!img->channels) {
        snprintf(err, errlen, "out of memory");
        goto fail_quiet;
    }
    for (c = 0; c < chl->num_channels; c++) {
        const exr_attr_chlist_entry_t *e = &chl->entries[c];
        exrr_channel *ch = &img->channels[c];
        img->n_channels = c + 1;
        if (e->x_sampling != 1 || e->y_sampling != 1) {
            snprintf(err, errlen, "channel %s is subsampled", e->name.str);
            goto fail_quiet;
        }
        ch->type = (exrr_type)e->pixel_type;
        ch->name = malloc((size_t)e->name.length + 1);
        ch->data = calloc((size_t)img->width * (size_t)img->height, sizeof(float));
        if (!ch->name || !ch->data) {
            snprintf(err, errlen, "out of memory");
            goto fail_quiet;
        }
        memcpy(ch->name, e->name.str, (size_t)e->name.length);
        ch->name[e->name.length] = '\0';
    }
    rv = exrr_decode(ctx, img, &dw);
    if (rv != EXR_ERR_SUCCESS) {
        exrr_err(err, errlen, "cannot decode", rv);
        goto fail_quiet;
    }
    rv = exr_finish(&ctx);
    if (rv != EXR_ERR_SUCCESS) {
        exrr_err(err, errlen, "cannot close", rv);
        exrr_free(img);
        return -1;
    }
    return 0;

fail_quiet:
    exr_finish(&ctx);
    exrr_free(img);
    exrr_msg[0] = '\0';
    return -1;
}
