#!/bin/sh
# cross_bare.sh - run the freestanding builds' *-linux.elf twins under
# qemu-user (start.c with exit_linux.c: no C library, raw system calls) and
# check that they checksum the built-in scene (targets/freestanding/tiny.scn)
# exactly as the host does: POSIX cksum of the host zalpha-raw image.
#
# Usage: tools/cross_bare.sh HOST_TINY_RAW [TRIPLET "QEMU" ELF]...
set -eu
if [ $# -lt 1 ]; then
    echo "usage: $0 HOST_TINY_RAW [TRIPLET \"QEMU COMMAND\" ELF]..." >&2
    exit 2
fi
want=$(cksum <"$1" | awk '{ print $1, $2 }')
shift
echo "cross_bare: host zalpha-raw, tiny.scn: cksum $want"
fail=0
set -f
while [ $# -ge 3 ]; do
    triplet=$1 qemu=$2 elf=$3
    shift 3
    t0=$(date +%s%N)
    if ! out=$($qemu "$elf"); then
        echo "cross_bare: $qemu $elf failed: $out" >&2
        fail=1
        continue
    fi
    ms=$((($(date +%s%N) - t0) / 1000000))
    got=$(echo "$out" | sed -n 1p)
    extra=$(echo "$out" | sed -n 2p)
    if [ "$got" = "$want" ]; then
        echo "cross_bare: $triplet: $elf under $qemu: cksum $got ($extra bytes, $ms ms): same as the host"
    else
        echo "cross_bare: $triplet: $elf: cksum $got, host $want ($extra)" >&2
        fail=1
    fi
done
[ $# -eq 0 ] || { echo "cross_bare: arguments come in threes" >&2; exit 2; }
exit $fail
