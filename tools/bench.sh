#!/bin/sh
# bench.sh - timing and instruction figures for one zalpha frame.
#
#   tools/bench.sh [BIN]        (make bench: BIN = build/zalpha)
#
# Renders scenes/testbed.scn at 512x512 (its `size` line replaced) RUNS
# times (default 5) with `zalpha render --stats` and prints the median of
# each phase.  What is measured (CLOCK_MONOTONIC, inside the program):
#   light buffers  za_render's start .. its last light-buffer progress report
#   paint          that report .. za_render's return (eye passes)
#   write          za_resolve + EXR encoding + rename (they are interleaved:
#                  the core resolves scanlines straight into the writer)
#   frame          scene file read .. last output renamed
# and the leaf pieces the core reports.  When valgrind is installed, the
# instruction count of one frame under callgrind: the whole process, and
# za_render alone (lights + paint, inclusive of what it calls).
#
# Environment: RUNS (default 5), SCENE (default scenes/testbed.scn).
set -eu

bin=${1:-build/zalpha}
runs=${RUNS:-5}
scene=${SCENE:-scenes/testbed.scn}

[ -x "$bin" ] || { echo "bench: no executable $bin (make $bin)" >&2; exit 1; }
[ -r "$scene" ] || { echo "bench: cannot read $scene" >&2; exit 1; }
case $runs in '' | *[!0-9]* | 0) echo "bench: RUNS must be a positive integer" >&2; exit 1 ;; esac

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM

# The scene at 512 x 512: drop its size statement, state ours first.
{
    echo "size 512 512"
    sed -E '/^[[:space:]]*size([[:space:]#]|$)/d' "$scene"
} >"$tmp/bench.scn"

i=0
while [ "$i" -lt "$runs" ]; do
    if ! "$bin" render "$tmp/bench.scn" -o "$tmp/bench.exr" --quiet --stats 2>"$tmp/err"; then
        cat "$tmp/err" >&2
        echo "bench: render failed" >&2
        exit 1
    fi
    grep '^stats:' "$tmp/err" >>"$tmp/stats" || { echo "bench: no stats line" >&2; exit 1; }
    i=$((i + 1))
done

# median KEY: the median over the runs of KEY=VALUE in the stats lines.
median() {
    tr ' ' '\n' <"$tmp/stats" | sed -n "s/^$1=//p" | sort -g |
        awk '{ v[NR] = $1 } END {
            if (NR == 0) { print "?"; exit }
            if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}
# last KEY: KEY from the last run (counts are the same every run).
last() { tail -n 1 "$tmp/stats" | tr ' ' '\n' | sed -n "s/^$1=//p"; }

echo "bench: $scene at 512x512, median of $runs runs ($bin)"
printf '  light buffers  %10s ms\n' "$(median lights_ms)"
printf '  paint          %10s ms\n' "$(median paint_ms)"
printf '  write          %10s ms   (resolve + EXR encode + rename)\n' "$(median write_ms)"
printf '  frame          %10s ms   (parse %s ms)\n' "$(median total_ms)" "$(median parse_ms)"
printf '  leaf pieces    %10s light, %s eye   (dropped %s, max depth %s)\n' \
    "$(last leaves_light)" "$(last leaves_eye)" "$(last dropped)" "$(last max_depth)"

if command -v valgrind >/dev/null 2>&1; then
    # callgrind's out file ends with "summary: N" (older versions: "totals: N").
    count() { awk '/^(summary|totals):/ { print $2; exit }' "$1"; }
    if valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.all" \
        "$bin" render "$tmp/bench.scn" -o "$tmp/cg.exr" --quiet >/dev/null 2>"$tmp/vg.log" &&
        valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.render" --toggle-collect=za_render \
            "$bin" render "$tmp/bench.scn" -o "$tmp/cg.exr" --quiet >/dev/null 2>>"$tmp/vg.log"; then
        printf '  instructions   %10s   one frame, whole process (callgrind)\n' "$(count "$tmp/cg.all")"
        printf '  instructions   %10s   za_render only (lights + paint)\n' "$(count "$tmp/cg.render")"
    else
        echo "bench: valgrind failed:" >&2
        tail -n 5 "$tmp/vg.log" >&2
        exit 1
    fi
else
    echo "  instructions   (valgrind not installed)"
fi
