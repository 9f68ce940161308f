# tools/mutants/list.sh - the deliberate bugs of tools/mutants.sh, sourced
# by it.  One call a bug:
#   mutant NAME FILE SED-SCRIPT TESTS DESCRIPTION
# SED-SCRIPT is applied with `sed -e` to FILE (it must change it); TESTS are
# build/tests binaries, BINARY:PATTERN to run only the cmocka tests whose
# names match (test_analytic, test_soft); DESCRIPTION is one line.

# --- shading
mutant shade-no-cos src/shade.c \
  's/t = za_min64(t, (int64_t)1 << 31) \* cs >> 30;/t = za_min64(t, (int64_t)1 << 31);/' \
  'test_analytic:test_shading' \
  'diffuse shading without its cos(theta) factor'
mutant shade-ambient-kd src/shade.c \
  's/((int64_t)amb\[k\] \* kdv\[k\]) >> 16/((int64_t)amb[k] * kdv[0]) >> 16/' \
  'test_analytic:test_shading' \
  'the ambient term takes the red kd for every channel'
mutant shade-light-colour src/shade.c \
  's/(((int64_t)col\[k\] \* li->intensity)/(((int64_t)col[0] * li->intensity)/' \
  'test_analytic:test_shading' \
  'a light shades every channel with its red colour'
mutant shade-one-sided src/shade.c \
  's/nn\[k\] = -nn\[k\];/nn[k] = nn[k];/' \
  'test_analytic:test_shading' \
  'no two-sided shading: a patch whose du x dv faces away from the eye is unlit'

# --- subdivision and the B-spline set-up
mutant bspline-inner-rows src/view.c \
  's/{0, 4, 2, 0}, {0, 2, 4, 0}/{0, 5, 1, 0}, {0, 1, 5, 0}/' \
  'test_analytic:test_bspline' \
  'the B-spline to Bezier matrix with wrong inner rows (each still sums to 6)'
mutant subdiv-big-leaves src/subdivide.h \
  's/#define ZA_LEAF_PX 2 /#define ZA_LEAF_PX 8 /' \
  'test_analytic:test_bspline' \
  'subdivision stops at 8 x 8-pixel pieces instead of 2 x 2'

# --- coverage and the eye pass
mutant coverage-trapezoid src/coverage.c \
  '0,/(x - col \* ONE) + (xb - col \* ONE)/s//2 * (x - col * ONE)/' \
  'test_analytic:test_coverage test_coverage' \
  "a slanted edge's last cut in a row counts as a vertical one at its upper end (right-going edges)"
mutant resolve-back-unweighted src/eye_pass.c \
  's/af + (int32_t)(((int64_t)(ONE15 - af) \* ab + ONE15 \/ 2) >> 15)/af + ab/' \
  'test_analytic:test_depth_order' \
  "the resolve adds the back layer's coverage in full, not weighted by what the front leaves"
mutant eye-depth-order src/eye_pass.c \
  's/} else if (code < zf) {/} else if (code > zf) {/' \
  'test_analytic:test_depth_order' \
  'the eye pass puts the farther of two surfaces in front'

# --- shadow bias
mutant bias-no-tan src/shadow_pass.c \
  's/(ZA_BIAS_K0_Q16 + tan_q16(cos_nl))/(ZA_BIAS_K0_Q16)/' \
  'test_bias' \
  'the tan bias without its tan(theta) term: acne on surfaces at a grazing angle'

# --- soft shadows
mutant soft-shape-last-row src/soft_shadow.c \
  '/sl->n_shape = 0;/{n;s/r < N;/r < N - 1;/;}' \
  'test_analytic:test_penumbra_z' \
  "the soft mask loses the light shape's last sample row"
mutant soft-scale-y src/soft_shadow.c \
  's/mul_shr(dc \* sl->da_q16 >> 16, sl->fy_q8, 32)/mul_shr(dc * sl->da_q16 >> 16, sl->fx_q8, 32)/' \
  'test_analytic:test_penumbra_z' \
  "a blocker's image on the light is scaled by the light's x extent along y too"
mutant soft-disc-small src/soft_shadow.c \
  's/a \* a + bb \* bb <= N \* N)/a * a + bb * bb <= N * N \/ 2)/' \
  'test_soft:test_width_sphere' \
  "a sphere light's disc of samples shrunk to 1/sqrt(2) of its radius"
mutant soft-upper-layer-only src/soft_shadow.c \
  '/count_texels += 2;/,/for (int k = 0; k < 2; k++)/s/k < 2;/k < 1;/' \
  'test_analytic:test_penumbra_stacked' \
  'soft shadows look for blockers in the upper layer only'

# --- pixel packing
mutant pack-big-endian src/pixel.c \
  's/\*dst++ = (uint8_t)(p >> (8 \* k));/*dst++ = (uint8_t)(p >> (8 * (f->bytes_per_pixel - 1 - k)));/' \
  'test_pixel' \
  'framebuffer pixels packed big-endian'
