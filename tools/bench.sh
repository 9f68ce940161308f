#!/bin/sh
# bench.sh - this tree against a baseline commit, in one run on one machine.
#
#   tools/bench.sh [BIN]        (make bench: BIN = build/zalpha)
#
# 1. The baseline: commit BASELINE (default db85401) is exported with
#    `git archive` into build/bench-baseline/SHA/ and built there with its
#    own Makefile (`make build/zalpha`); a finished build is reused.
# 2. Frame times: every scene of BENCH_SCENES (default scenes/*.scn) is
#    rendered BENCH_RUNS times (default 5) by each binary, old and new runs
#    alternating, pinned to one core (`taskset -c 0`), with --stats.  The
#    frame time is the program's own total_ms (scene read .. image renamed);
#    the table shows the median of each side, old / new (the speed-up), and
#    what the renders count: eye leaves, covered pixels (new only: pixels
#    with coverage > 0), soft-shadow receivers and layer texels examined
#    per receiver (0 for scenes with point lights only).
# 3. Instructions: CALLGRIND_SCENE (default scenes/testbed.scn) under
#    `valgrind --tool=callgrind`, old and new: the whole process, za_render
#    alone (lights + paint, inclusive), and each side's heaviest functions
#    (self cost, callgrind_annotate).
#
# Environment: BASELINE (commit, default db85401), BENCH_RUNS (default 5),
# BENCH_SCENES (scene files, blank-separated), CALLGRIND_SCENE (empty: no
# callgrind), BENCH_TOP (functions listed per side, default 12),
# BENCH_CPU (the core to pin to, default 0).
# Exit status: 1 when a build, a render or valgrind fails, else 0.
set -eu

bin=${1:-build/zalpha}
baseline=${BASELINE:-db85401}
runs=${BENCH_RUNS:-5}
scenes=${BENCH_SCENES:-$(ls scenes/*.scn)}
cg_scene=${CALLGRIND_SCENE-scenes/testbed.scn}
top=${BENCH_TOP:-12}
cpu=${BENCH_CPU:-0}

die() { echo "bench: $*" >&2; exit 1; }
[ -x "$bin" ] || die "no executable $bin (make $bin)"
case $runs in '' | *[!0-9]* | 0) die "BENCH_RUNS must be a positive integer" ;; esac
command -v taskset >/dev/null 2>&1 || die "taskset not found (util-linux)"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM

# ----------------------------------------------------------- the baseline
sha=$(git rev-parse --verify --quiet "$baseline^{commit}") || die "BASELINE=$baseline is not a commit"
base_dir=build/bench-baseline/$sha
old=$base_dir/build/zalpha
if [ ! -x "$old" ]; then
    echo "bench: building $baseline ($sha) in $base_dir"
    rm -rf "$base_dir.part"
    mkdir -p "$base_dir.part"
    git archive "$sha" | tar -x -C "$base_dir.part"
    if ! nice make -C "$base_dir.part" -j2 build/zalpha >"$tmp/build.log" 2>&1; then
        tail -n 20 "$tmp/build.log" >&2
        die "the baseline does not build (log above)"
    fi
    rm -rf "$base_dir"
    mv "$base_dir.part" "$base_dir"
fi

# ------------------------------------------------------------ frame times

# field KEY FILE: KEY=VALUE from the stats line in FILE, or "-".
field() {
    v=$(grep '^stats:' "$2" | tail -n 1 | tr ' ' '\n' | sed -n "s/^$1=//p")
    echo "${v:--}"
}

# median: the median of the numbers on stdin, one a line.
median() {
    sort -g | awk '{ v[NR] = $1 } END {
        if (NR == 0) { print "-"; exit }
        if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}

# one SIDE BIN SCENE: one pinned render; its stats line kept in SIDE.err,
# its total_ms appended to SIDE.ms.
one() {
    if ! taskset -c "$cpu" "$2" render "$3" -o "$tmp/$1.exr" --quiet --stats 2>"$tmp/$1.err"; then
        grep -v '^stats:' "$tmp/$1.err" | head -n 5 >&2
        die "$1: $2 render $3 failed"
    fi
    field total_ms "$tmp/$1.err" >>"$tmp/$1.ms"
}

model=$(lscpu 2>/dev/null | sed -n 's/^Model name:[[:space:]]*//p' | head -n 1)
echo "bench: $bin against $baseline ($old)"
echo "machine: ${model:-unknown CPU}, $(nproc) CPUs, $(uname -m); pinned to CPU $cpu;" \
    "frame = median of $runs runs (ms)"
printf '%-18s %9s %9s %8s %17s %9s %17s %13s\n' scene old new old/new \
    "eye leaves o>n" "covered" "receivers o>n" "texels/rcv o>n"
for scn in $scenes; do
    [ -r "$scn" ] || die "cannot read $scn"
    rm -f "$tmp/old.ms" "$tmp/new.ms"
    i=0
    while [ "$i" -lt "$runs" ]; do
        one old "$old" "$scn"
        one new "$bin" "$scn"
        i=$((i + 1))
    done
    mo=$(median <"$tmp/old.ms")
    mn=$(median <"$tmp/new.ms")
    printf '%-18s %9.1f %9.1f %7.2fx %8s>%-8s %9s %8s>%-8s %6s>%-6s\n' \
        "$(basename "$scn" .scn)" "$mo" "$mn" "$(awk -v a="$mo" -v b="$mn" 'BEGIN { print a / b }')" \
        "$(field leaves_eye "$tmp/old.err")" "$(field leaves_eye "$tmp/new.err")" \
        "$(field covered_px "$tmp/new.err")" \
        "$(field soft_receivers "$tmp/old.err")" "$(field soft_receivers "$tmp/new.err")" \
        "$(field soft_texels_per_receiver "$tmp/old.err")" "$(field soft_texels_per_receiver "$tmp/new.err")"
done

# ----------------------------------------------------------- instructions
[ -n "$cg_scene" ] || exit 0
command -v valgrind >/dev/null 2>&1 || die "valgrind not installed: no instruction counts"

# callgrind SIDE BIN [OPTION]: SCENE under callgrind into SIDE.cg.
callgrind() {
    if ! valgrind --tool=callgrind --callgrind-out-file="$tmp/$1.cg" ${3:+"$3"} \
        "$2" render "$cg_scene" -o "$tmp/cg.exr" --quiet >/dev/null 2>"$tmp/vg.log"; then
        tail -n 5 "$tmp/vg.log" >&2
        die "valgrind failed on $2"
    fi
}
# callgrind's out file ends with "summary: N" (older versions: "totals: N").
count() { awk '/^(summary|totals):/ { print $2; exit }' "$1"; }
millions() { awk -v n="$1" 'BEGIN { printf "%.1f M", n / 1e6 }'; }

for side in old new; do
    b=$old
    [ "$side" = new ] && b=$bin
    callgrind "$side" "$b"
    callgrind "$side.render" "$b" --toggle-collect=za_render
done
echo
echo "instructions, one frame of $cg_scene (callgrind):"
printf '  %-28s %12s %12s %8s\n' "" old new old/new
for part in "whole process:" "za_render (lights + paint):.render"; do
    label=${part%%:*}
    suffix=${part#*:}
    o=$(count "$tmp/old$suffix.cg")
    n=$(count "$tmp/new$suffix.cg")
    printf '  %-28s %12s %12s %7.2fx\n' "$label" "$(millions "$o")" "$(millions "$n")" \
        "$(awk -v a="$o" -v b="$n" 'BEGIN { print a / b }')"
done
for side in old new; do
    echo "  $side, heaviest functions (self, whole process):"
    callgrind_annotate "$tmp/$side.cg" 2>/dev/null |
        awk -v top="$top" '/file:function/ { go = 1; next } go && /^-+$/ { go = 2; next }
            go == 2 && NF >= 3 && n < top {
                ir = $1; gsub(",", "", ir)
                line = $0; sub(/^[^)]*\) +/, "", line)   # drop the count and (percent)
                split(line, w, " "); name = w[1]; sub(/^[^:]*:/, "", name)
                if (name ~ /^0x/) { lib = w[2]; gsub(/[][]/, "", lib); sub(/.*\//, "", lib); name = name " in " lib }
                printf "    %8.1f M  %s\n", ir / 1e6, name; n++ }'
done
