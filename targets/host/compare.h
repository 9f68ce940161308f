/* compare.h - `zalpha compare TRUTH.exr IMAGE.exr`: how far an image (a
 * zalpha render) is from a truth (a zalpha-oracle render, which adds
 * ndl.NAME channels), per light over facing and penumbra pixels, and in
 * coverage, depth and colour; optionally an error map (PNG) and limits
 * that make the exit status fail (for scripts: tools/oracle_check.sh).
 * `zalpha compare --help` states every definition. */
#ifndef ZX_COMPARE_H
#define ZX_COMPARE_H

/* argv[0] is "compare".  Returns the exit status: 0 within the limits, 1
 * a limit exceeded or an error (message on stderr), 2 usage. */
int compare_main(int argc, char **argv);

#endif
