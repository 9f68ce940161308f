#!/usr/bin/env python3
"""raw_diff.py - how far two zalpha-raw images of one scene are apart.

    tools/raw_diff.py A.raw B.raw WIDTH HEIGHT LIGHTS

Prints per channel the largest difference in the core's own codes (r g b:
Q3.13, a and vis.N: Q1.15, z: Q16.16) and how many pixels differ, and the
largest difference of the 8-bit sRGB codes a preview shows (colour divided
by coverage, as zalpha's PNG composites over black: the premultiplied value
encoded).  Exit status 0 either way; 2 on a size mismatch."""
import struct
import sys


def channels(path, w, h, lights):
    data = open(path, "rb").read()
    need = w * h * (12 + 2 * lights)
    if len(data) != need:
        sys.exit("raw_diff: %s: %d bytes, want %d" % (path, len(data), need))
    names = ["r", "g", "b", "a", "z"] + ["vis.%d" % i for i in range(lights)]
    out = {n: [] for n in names}
    off = 0
    for _ in range(h):
        for n in names:
            fmt, size = ("<%di" % w, 4) if n == "z" else ("<%dH" % w, 2)
            out[n].extend(struct.unpack_from(fmt, data, off))
            off += size * w
    return names, out


def srgb8(q3_13):
    v = min(q3_13 / 8192.0, 1.0)
    s = v * 12.92 if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055
    return int(s * 255 + 0.5)


def main():
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    w, h, lights = (int(x) for x in sys.argv[3:6])
    names, a = channels(sys.argv[1], w, h, lights)
    _, b = channels(sys.argv[2], w, h, lights)
    parts = []
    for n in names:
        d = [abs(x - y) for x, y in zip(a[n], b[n])]
        parts.append("%s max %d (%d px)" % (n, max(d), sum(1 for x in d if x)))
    s8 = max(abs(srgb8(a[n][i]) - srgb8(b[n][i])) for n in "rgb" for i in range(w * h))
    print("; ".join(parts) + "; sRGB8 max %d" % s8)


main()
