/* formats.h - the core's packed integer formats, named once (private).
 *
 * Screen and buffer positions
 *   Q24.7 piece corners      pixels (or light texels) * 2^ZA_SUBPX_BITS
 *   Q.8 texel offsets        light texels * 2^ZA_TEXEL_BITS (soft shadows)
 *
 * A light layer texel, uint32:  code << 8 | tag
 *   code  24 bits, 1/z affine over [1/far, 1/near] of the light's depth
 *         range: 0 empty, 1 farthest .. ZA_CODE_MAX nearest
 *   tag   8 bits: the patch (7 bits) << 1 | the piece's orientation on the
 *         light's screen (1 bit); the fossum method overwrites it with the
 *         layer's visibility (0..255)
 *
 * A thin record (light_thin.h: a texel a light piece narrower than a
 * texel crosses), 3 x uint32:
 *   pos   the texel's index (y * ZA_LIGHT_MAP_SIZE + x) << 8 | the tag
 *   near  the piece's nearest code << 8 | one end of its spine in the texel
 *   far   its farthest code << 8 | the other end
 * where an end (the low byte of near and far) is x << 4 | y, each 0..15
 * in 1/15 of the texel from its top-left corner: the spine (the segment
 * between the piece's two corners farthest apart) clipped to the texel,
 * rounded to nearest
 *
 * Eye depth codes, of [w_lo, w_hi] (the eye view's depth range, homogeneous)
 *   Q0.32 depth code         uint32, the full code (eye_pass.c depth_code)
 *   front layer word  zf     uint32: code's top 24 bits << 8 | tag (as a
 *                            light texel's tag, orientation on the eye's screen)
 *   back layer        zb     uint16: the code's top 16 bits
 *
 * A pixel's surface (the front layer's point nearest the pixel centre, for
 * the shadow pass)
 *   depth word               uint32: the Q0.32 depth code at the pixel
 *                            centre, its top 24 bits << 8 | the surface's
 *                            patch (7 bits; the front tag's is its layer's
 *                            first piece's) << 1 | whether its piece holds
 *                            the centre (1 bit)
 *   normal word              uint32: octahedral x (14 bits) << 18 |
 *                            octahedral y (14 bits) << 4 | back source (4 bits)
 *       octahedral: Q1.13 + 8192 (offset binary) of the unit normal's
 *       octahedral map, the normal turned towards the eye;
 *       back source: which pixel's surface stands for this pixel's back
 *       layer: 0 itself, 1..8 a neighbour (eye_pass.c za_back_offset).
 *   front orientations       uint16: the screen orientation of the piece
 *                            the surface was recorded from (bit 15) | the
 *                            front layer's coverage by pieces of
 *                            orientation 1, Q1.14, saturating (bits 0..14)
 *   front sheets             uint16: the coverage of the front layer's
 *                            pieces of its first piece's patch facing the
 *                            other way on screen (high byte) and the same
 *                            way (low byte), each Q1.7, saturating
 */
#ifndef ZA_FORMATS_H
#define ZA_FORMATS_H

#include <stdint.h>

#define ZA_SUBPX_BITS 7 /* piece corners: Q24.7 */
#define ZA_SUBPX_ONE (1 << ZA_SUBPX_BITS)

#define ZA_TEXEL_BITS 8 /* texel offsets: Q.8 */
#define ZA_TEXEL_ONE (1 << ZA_TEXEL_BITS)
#define ZA_TEXEL_HALF (ZA_TEXEL_ONE / 2)

#define ZA_CODE_MAX ((1 << 24) - 1) /* nearest light layer code */
#define ZA_TAG_BITS 0xFFu           /* a texel's (or zf's) tag */
#define ZA_TAG_PATCH 0xFEu          /* the tag's patch bits */

static inline int32_t za_layer_code(uint32_t texel) { return (int32_t)(texel >> 8); }
static inline uint32_t za_texel(int32_t code, uint32_t tag) { return (uint32_t)code << 8 | tag; }
static inline uint32_t za_tag(int patch, int orient) { return (uint32_t)(patch & 0x7F) << 1 | (orient != 0); }

#define ZA_THIN_SUB 15 /* a thin record's spine ends: 1/15 texel, 0..15 */
static inline uint32_t za_thin_end(int x, int y) { return (uint32_t)x << 4 | (uint32_t)y; }
static inline int za_thin_x(uint32_t word) { return (int)(word >> 4 & 15u); }
static inline int za_thin_y(uint32_t word) { return (int)(word & 15u); }

#define ZA_SD_CODE 0xFFFFFF00u /* a surface depth word's code */
#define ZA_SD_PATCH 0xFEu      /* its patch bits */
#define ZA_SD_HELD 1u          /* its piece holds the pixel centre */

#define ZA_FO_REC 0x8000u   /* front orientations: the surface's piece's */
#define ZA_FO_COVER 0x7FFFu /* orientation 1's coverage, Q1.14 */

#define ZA_OCT_BITS 14
#define ZA_OCT_ONE (1 << (ZA_OCT_BITS - 1)) /* 1.0 in the octahedral Q1.13 */
#define ZA_BACK_BITS 0xFu

#endif
