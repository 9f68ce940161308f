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
# Then soft shadows: for each scene of BENCH_SOFT_SCENES (default: every
# scenes/*.scn with a sphere, rect or segment light, found by grep), also at
# 512x512, the frame time (total_ms) with --shadow soft and --shadow fossum
# (median of RUNS runs each) and with --shadow reference=64 and
# reference=256 (ONE run each: they are slow and their figure only sets a
# scale), and the ratios reference / soft.  A mode that fails prints FAILED
# and the rest goes on.  Last, the core's static bytes per light: the RAM
# symbols (nm types b B s S C d D g G) named light_* in LIB, from nm -S, one
# row each, their sum divided by ZA_MAX_LIGHTS.
#
# Environment: RUNS (default 5), SCENE (default scenes/testbed.scn),
# BENCH_SOFT_SCENES (space-separated scene files), LIB (default
# libzalpha.a next to BIN), ZA_MAX_LIGHTS (default 4, as the core's
# default build), NM (default nm).
# Exit status: 1 when the main scene's render or valgrind fails (the soft
# shadow figures are still printed after a valgrind failure), else 0.
set -eu

bin=${1:-build/zalpha}
runs=${RUNS:-5}
scene=${SCENE:-scenes/testbed.scn}

[ -x "$bin" ] || { echo "bench: no executable $bin (make $bin)" >&2; exit 1; }
[ -r "$scene" ] || { echo "bench: cannot read $scene" >&2; exit 1; }
case $runs in '' | *[!0-9]* | 0) echo "bench: RUNS must be a positive integer" >&2; exit 1 ;; esac

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
status=0

# at512 SCENE OUT: the scene at 512 x 512: drop its size statement, state
# ours first.
at512() {
    {
        echo "size 512 512"
        sed -E '/^[[:space:]]*size([[:space:]#]|$)/d' "$1"
    } >"$2"
}
at512 "$scene" "$tmp/bench.scn"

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

# median KEY [FILE]: the median over the runs of KEY=VALUE in the stats
# lines (of FILE, default the main scene's).
median() {
    tr ' ' '\n' <"${2:-$tmp/stats}" | sed -n "s/^$1=//p" | sort -g |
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
        status=1
    fi
else
    echo "  instructions   (valgrind not installed)"
fi

# ------------------------------------------------------------ soft shadows

# run_mode SCN MODE N FILE: N renders of SCN with --shadow MODE, their stats
# lines into FILE; each must succeed and report shadow=MODE.  On failure,
# prints why on stderr and returns 1.
run_mode() {
    : >"$4"
    k=0
    while [ "$k" -lt "$3" ]; do
        if ! "$bin" render "$1" -o "$tmp/soft.exr" --quiet --stats --shadow "$2" \
            2>"$tmp/soft.err"; then
            echo "bench: $2: render failed:" >&2
            grep -v "^stats:" "$tmp/soft.err" | head -n 3 >&2
            return 1
        fi
        line=$(grep '^stats:' "$tmp/soft.err" | tail -n 1) || true
        case " $line " in
        *" shadow=$2 "*) echo "$line" >>"$4" ;;
        '  ') echo "bench: $2: no stats line" >&2; return 1 ;;
        *) echo "bench: $2: the stats line does not say shadow=$2: $line" >&2; return 1 ;;
        esac
        k=$((k + 1))
    done
}

# ratio A B: A / B to one decimal, or - when either is not a number.
ratio() {
    awk -v a="$1" -v b="$2" 'BEGIN {
        if (a !~ /^[0-9.]+$/ || b !~ /^[0-9.]+$/ || b + 0 == 0) print "-"
        else printf "%.1f\n", a / b }'
}

area_re='^[[:space:]]*light[[:space:]]+[A-Za-z0-9_]+[[:space:]]+(sphere|rect|segment)([[:space:]#]|$)'
soft_scenes=${BENCH_SOFT_SCENES:-$(grep -l -E "$area_re" scenes/*.scn 2>/dev/null || true)}

echo
echo "bench: soft shadows at 512x512, frame time (total_ms); soft and fossum: median of"
echo "       $runs runs; reference=64 and reference=256: one run each"
if [ -z "$soft_scenes" ]; then
    echo "  (no scene with a sphere, rect or segment light)"
fi
for scn in $soft_scenes; do
    echo "  $scn"
    if [ ! -r "$scn" ]; then
        echo "    FAILED (cannot read $scn)"
        continue
    fi
    at512 "$scn" "$tmp/soft.scn"
    soft_ms=-
    hard_paint=-
    n_area=$(grep -cE '^[[:space:]]*light[[:space:]]+[A-Za-z0-9_]+[[:space:]]+(sphere|rect|segment)' "$scn" || true)
    for mode in hard soft fossum reference=64 reference=256; do
        case $mode in reference=*) n=1 ;; *) n=$runs ;; esac
        if run_mode "$tmp/soft.scn" "$mode" "$n" "$tmp/mode.stats"; then
            ms=$(median total_ms "$tmp/mode.stats")
            case $mode in
            hard)
                hard_paint=$(median paint_ms "$tmp/mode.stats")
                printf '    %-14s %10s ms   (lights %s ms, paint %s ms)\n' "$mode" "$ms" \
                    "$(median lights_ms "$tmp/mode.stats")" "$hard_paint"
                ;;
            soft | fossum)
                [ "$mode" = soft ] && soft_ms=$ms
                paint=$(median paint_ms "$tmp/mode.stats")
                printf '    %-14s %10s ms   (lights %s ms, paint %s ms)\n' "$mode" "$ms" \
                    "$(median lights_ms "$tmp/mode.stats")" "$paint"
                # the soft-shadow work sits inside the paint (fossum: its
                # per-texel pass too): paint minus the hard-shadow paint
                printf '    %-14s %10s ms per area light (paint - hard paint, %s area lights); %s layer texels examined per receiver (%s receivers)\n' \
                    "" "$(awk -v a="$paint" -v b="$hard_paint" -v n="$n_area" \
                        'BEGIN { if (b == "-" || n == 0) print "-"; else printf "%.1f", (a - b) / n }')" \
                    "$n_area" "$(median soft_texels_per_receiver "$tmp/mode.stats")" \
                    "$(median soft_receivers "$tmp/mode.stats")"
                ;;
            *)
                printf '    %-14s %10s ms   (1 run; %s x soft)\n' "$mode" "$ms" \
                    "$(ratio "$ms" "$soft_ms")"
                ;;
            esac
        else
            printf '    %-14s %10s\n' "$mode" FAILED
        fi
    done
done

# --------------------------------------------------- static bytes per light

lib=${LIB:-$(dirname "$bin")/libzalpha.a}
max_lights=${ZA_MAX_LIGHTS:-4}
nm_tool=${NM:-nm}
echo
echo "bench: core static bytes per light (light_* RAM symbols in $lib, / ZA_MAX_LIGHTS = $max_lights)"
if [ ! -f "$lib" ]; then
    echo "  FAILED (no archive $lib)"
elif ! command -v "$nm_tool" >/dev/null 2>&1; then
    echo "  FAILED ($nm_tool not found)"
elif ! "$nm_tool" -S "$lib" >"$tmp/nm" 2>"$tmp/nm.err"; then
    echo "  FAILED ($nm_tool -S $lib: $(head -n 1 "$tmp/nm.err"))"
else
    # nm prints "OBJECT.o:" before each member's rows "ADDR SIZE TYPE NAME";
    # sizes are hex (plain awk: mawk has no strtonum).
    awk -v lights="$max_lights" '
    function hex(s,    i, n, c) {
        n = 0
        s = tolower(s)
        for (i = 1; i <= length(s); i++) {
            c = index("0123456789abcdef", substr(s, i, 1))
            if (c == 0) return -1
            n = n * 16 + c - 1
        }
        return n
    }
    function human(n) {
        if (n >= 1048576) return sprintf("%.2f MiB", n / 1048576)
        if (n >= 1024) return sprintf("%.1f KiB", n / 1024)
        return n " B"
    }
    /^[^ ]+:$/ { obj = substr($0, 1, length($0) - 1); next }
    NF >= 4 && $3 ~ /^[bBsSCdDgG]$/ && $4 ~ /^_?light_/ {
        n = hex($2)
        if (n < 0) next
        printf "  %12d %11s  %-4s %-20s %s\n", n, human(n), $3, obj, $4
        total += n; count++
    }
    END {
        total += 0
        if (count == 0) { print "  (no light_* symbol)"; exit }
        per = total / lights
        printf "  %12d %11s  total of %d symbols\n", total, human(total), count
        printf "  %12d %11s  per light (total / %d)\n", per, human(per), lights
    }' "$tmp/nm" >"$tmp/perlight"
    printf '  %12s %11s  %-4s %-20s %s\n' bytes "" type object symbol
    cat "$tmp/perlight"
    echo "  (symbols named light_* only; other per-light data is in make size)"
fi
exit "$status"
