#!/bin/sh
# cross_unit.sh - run test programs built for another architecture under
# qemu-user (called explicitly: no binfmt is assumed), from the repository
# root (the tests find scenes/ there), stopping at the first failure.
#
# Usage: tools/cross_unit.sh TRIPLET "QEMU COMMAND" TEST...
#   e.g. tools/cross_unit.sh aarch64-linux-gnu "qemu-aarch64 -L /usr/aarch64-linux-gnu" \
#            build/aarch64-linux-gnu/tests/test_fixed
set -eu
if [ $# -lt 3 ]; then
    echo "usage: $0 TRIPLET \"QEMU COMMAND\" TEST..." >&2
    exit 2
fi
triplet=$1
qemu=$2
shift 2
set -f # the qemu command is split into words, never globbed
now_ms() { echo $(($(date +%s%N) / 1000000)); }

total0=$(now_ms)
times=""
for t in "$@"; do
    echo "== $triplet: $qemu $t"
    t0=$(now_ms)
    if ! $qemu "$t"; then
        echo "cross_unit: $t failed under $qemu" >&2
        exit 1
    fi
    ms=$(($(now_ms) - t0))
    times="$times $(basename "$t") $((ms / 1000)).$(printf %03d $((ms % 1000)))s"
done
ms=$(($(now_ms) - total0))
echo "cross_unit: $triplet: $# tests passed under qemu in $((ms / 1000)).$(printf %03d $((ms % 1000))) s:$times"
