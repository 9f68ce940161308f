#!/bin/sh
# board_bench.sh - the emulated board's paint time, this tree against a
# baseline commit (make board-bench).
#
# For each scene of BOARD_BENCH_SCENES (default testbed and soft_panel) and
# each side (BASELINE, default db85401, then this tree) it runs
# tools/board/board_test.sh with that side's static aarch64 zalpha-fb and
# that side's host renders as the reference screens, so each run is also
# checked pixel for pixel, and reads the paint time off the board's own
# "zalpha-fb: paint done ... ms=N" line (the board's clock, inside QEMU's
# TCG emulation of a Cortex-A53: absolute figures depend on the host, so
# compare the two sides of one run).
#
# The baseline is the one tools/bench.sh exports (build/bench-baseline/SHA),
# where its static zalpha-fb is built with its own Makefile.
# Exit status: 1 when a build or a board run fails.
set -eu

baseline=${BASELINE:-db85401}
scenes=${BOARD_BENCH_SCENES:-scenes/testbed.scn scenes/soft_panel.scn}
cross=aarch64-linux-gnu

die() { echo "board-bench: $*" >&2; exit 1; }
sha=$(git rev-parse --verify --quiet "$baseline^{commit}") || die "BASELINE=$baseline is not a commit"
base_dir=build/bench-baseline/$sha
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM

# build DIR: DIR's host zalpha and static aarch64 zalpha-fb (DIR's own Makefile).
build() {
    nice make -C "$1" -j2 build/zalpha >"$tmp/build.log" 2>&1 &&
        nice make -C "$1" -j2 target CROSS_COMPILE=$cross- >>"$tmp/build.log" 2>&1 ||
        { tail -n 20 "$tmp/build.log" >&2; die "$1 does not build (log above)"; }
}

if [ ! -x "$base_dir/build/zalpha" ]; then
    rm -rf "$base_dir.part"
    mkdir -p "$base_dir.part"
    git archive "$sha" | tar -x -C "$base_dir.part"
    rm -rf "$base_dir"
    mv "$base_dir.part" "$base_dir"
fi
build "$base_dir"
build .

echo "| scene | $baseline paint ms | this tree paint ms | old / new |"
echo "|---|---|---|---|"
for scene in $scenes; do
    [ -f "$scene" ] || die "no scene $scene"
    for side in old new; do
        if [ $side = old ]; then dir=$base_dir; else dir=.; fi
        "$dir/build/zalpha" render "$scene" -o "$tmp/ref.exr" --preview "$tmp/ref-$side.png" --quiet ||
            die "$dir: render $scene failed"
        "$dir/build/zalpha" wire "$scene" --screen 1280 800 -o "$tmp/wire.exr" \
            --preview "$tmp/wire-$side.png" >/dev/null 2>&1 || die "$dir: wire $scene failed"
        BOARD_ZALPHA_FB=$(cd "$dir" && pwd)/build/$cross/zalpha-fb BOARD_SCENE=$scene \
            BOARD_REF=$tmp/ref-$side.png BOARD_WIRE_REF=$tmp/wire-$side.png \
            tools/board/board_test.sh >"$tmp/board-$side.log" 2>&1 ||
            { tail -n 30 "$tmp/board-$side.log" >&2; die "the board run ($side, $scene) failed"; }
        ms=$(tr -d '\r' <build/board/run/serial.log | sed -n 's/.*zalpha-fb: paint done .* ms=\([0-9]*\).*/\1/p' | tail -n 1)
        [ -n "$ms" ] || die "no paint time on the board's console ($side, $scene)"
        eval "ms_$side=$ms"
    done
    echo "| $(basename "$scene" .scn) | $ms_old | $ms_new | $(awk -v a="$ms_old" -v b="$ms_new" 'BEGIN { printf "%.2f×", a / b }') |"
done
