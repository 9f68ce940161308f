/* out_file.h - outputs are written to a temporary name and renamed over
 * the target, so a target that exists must be a regular file: renaming
 * over /dev/null (as root) or a FIFO would replace it with the image.
 */
#ifndef ZX_OUT_FILE_H
#define ZX_OUT_FILE_H

/* 0 when path does not exist or is a regular file; otherwise -1 after
 * printing "PROG: PATH: not a regular file ..." to stderr (PROG: the
 * program's name, e.g. "zalpha"). */
int out_file_check(const char *prog, const char *path);

#endif
