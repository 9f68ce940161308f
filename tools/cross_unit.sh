#!/bin/sh
# cross_unit.sh - run test programs built for another architecture under
# qemu-user (called explicitly: no binfmt is assumed), from the repository
# root (the tests find scenes/ there), JOBS at a time in the given order
# (default 1).  Each test's output is printed in one piece when it ends,
# after a line `== TRIPLET: QEMU TEST (SECONDS s)`.  After the first failure
# no further test is started; the script fails.
#
# Usage: tools/cross_unit.sh [-j JOBS] TRIPLET "QEMU COMMAND" TEST...
#   e.g. tools/cross_unit.sh aarch64-linux-gnu "qemu-aarch64 -L /usr/aarch64-linux-gnu" \
#            build/aarch64-linux-gnu/tests/test_fixed
set -eu
usage() {
    echo "usage: $0 [-j JOBS] TRIPLET \"QEMU COMMAND\" TEST..." >&2
    exit 2
}
jobs=1
while getopts j: opt; do
    case $opt in
    j) jobs=$OPTARG ;;
    *) usage ;;
    esac
done
shift $((OPTIND - 1))
[ $# -ge 3 ] || usage
triplet=$1
qemu=$2
shift 2
now_ms() { echo $(($(date +%s%N) / 1000000)); }
secs() { echo "$(($1 / 1000)).$(printf %03d $(($1 % 1000)))"; }

tmp=$(mktemp -d "${TMPDIR:-/tmp}/cross_unit.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
for t in "$@"; do printf '%s\n' "$t"; done >"$tmp/list"

total0=$(now_ms)
rc=0
# A test's output is kept in a file and printed whole, so that two tests
# running at once do not mix their lines.  Exit status 255 stops xargs from
# starting more.
ZA_TRIPLET=$triplet ZA_QEMU=$qemu ZA_TMP=$tmp xargs -P "$jobs" -I{} sh -c '
    t=$1
    n=$(basename "$t")
    t0=$(date +%s%N)
    set -f # the qemu command is split into words, never globbed
    if $ZA_QEMU "$t" >"$ZA_TMP/$n.out" 2>&1; then ok=1; else ok=0; fi
    ms=$((($(date +%s%N) - t0) / 1000000))
    {
        echo "== $ZA_TRIPLET: $ZA_QEMU $t ($((ms / 1000)).$(printf %03d $((ms % 1000))) s)"
        cat "$ZA_TMP/$n.out"
    } >"$ZA_TMP/$n.log"
    cat "$ZA_TMP/$n.log"
    if [ $ok = 1 ]; then
        echo "$ms" >"$ZA_TMP/$n.ms"
    else
        echo "cross_unit: $t failed under $ZA_QEMU" >&2
        exit 255
    fi' sh {} <"$tmp/list" || rc=1
ms=$(($(now_ms) - total0))

times=""
passed=0
for t in "$@"; do
    n=$(basename "$t")
    if [ -f "$tmp/$n.ms" ]; then
        times="$times $n $(secs "$(cat "$tmp/$n.ms")")s"
        passed=$((passed + 1))
    elif [ -f "$tmp/$n.log" ]; then
        times="$times $n FAILED"
    else
        times="$times $n not-run"
    fi
done
if [ $rc != 0 ] || [ $passed != $# ]; then
    echo "cross_unit: $triplet: FAILED: $passed of $# tests passed under qemu ($jobs at a time):$times" >&2
    exit 1
fi
echo "cross_unit: $triplet: $# tests passed under qemu in $(secs $ms) s ($jobs at a time):$times"
