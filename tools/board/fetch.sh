#!/bin/sh
# fetch.sh - the emulated board's Debian parts, downloaded once.
#
#   tools/board/fetch.sh [CACHE]        (CACHE defaults to .cache/board)
#
# Downloads Debian's arm64 kernel (the version the linux-image-arm64
# metapackage depends on now) and busybox-static:arm64 with apt-get download,
# unpacks them with dpkg-deb -x and runs depmod on the kernel's modules.
# Idempotent: a finished cache (CACHE/ready) is used as it is, without
# asking the archive; delete CACHE to fetch the current kernel again.
#
# On success CACHE/board.env holds (sourceable):
#   KVER=...  KERNEL=CACHE/kernel/boot/vmlinuz-KVER  MODROOT=CACHE/kernel
#   BUSYBOX=CACHE/busybox/bin/busybox
set -eu
cache=${1:-.cache/board}
mkdir -p "$cache"
cache=$(cd "$cache" && pwd)
die() { echo "fetch: $*" >&2; exit 1; }

if [ -f "$cache/ready" ] && [ -f "$cache/board.env" ]; then
    . "$cache/board.env"
    [ -f "$KERNEL" ] && [ -x "$BUSYBOX" ] && [ -f "$MODROOT/lib/modules/$KVER/modules.dep" ] && {
        echo "fetch: using cached kernel $KVER and busybox ($cache)"
        exit 0
    }
fi

for t in apt-get apt-cache dpkg-deb depmod; do
    command -v "$t" >/dev/null 2>&1 || die "'$t' not found (run tools/setup.sh)"
done
dpkg --print-foreign-architectures | grep -qx arm64 ||
    die "Debian architecture arm64 is not enabled (run tools/setup.sh as root)"

# The kernel the archive serves now: the metapackage's dependency.
kpkg=$(apt-cache depends linux-image-arm64:arm64 2>/dev/null |
       sed -n 's/^ *Depends: \(linux-image-[0-9][^ :]*-arm64\)\(:arm64\)\{0,1\}$/\1/p' | head -n 1)
[ -n "$kpkg" ] ||
    die "apt-cache does not know linux-image-arm64:arm64 (run 'apt-get update' first)"
kver=${kpkg#linux-image-}
upkg=$kpkg-unsigned

rm -rf "$cache/debs.tmp" "$cache/kernel" "$cache/busybox" "$cache/ready" "$cache/board.env"
mkdir -p "$cache/debs.tmp"
echo "fetch: downloading $upkg:arm64 and busybox-static:arm64"
for p in "$upkg:arm64" "busybox-static:arm64"; do
    # apt-get download warns about the _apt sandbox when run as root.
    if ! (cd "$cache/debs.tmp" && apt-get download -q "$p") >"$cache/apt.log" 2>&1; then
        sed 's/^/fetch:   /' "$cache/apt.log" >&2
        die "could not download $p from the Debian archive (network down, or a stale package list: run 'apt-get update')"
    fi
done
rm -rf "$cache/debs"
mv "$cache/debs.tmp" "$cache/debs"

kdeb=$(ls "$cache"/debs/"$upkg"_*_arm64.deb)
bdeb=$(ls "$cache"/debs/busybox-static_*_arm64.deb)
echo "fetch: unpacking $(basename "$kdeb") and $(basename "$bdeb")"
dpkg-deb -x "$kdeb" "$cache/kernel"
dpkg-deb -x "$bdeb" "$cache/busybox"
[ -f "$cache/kernel/boot/vmlinuz-$kver" ] || die "no boot/vmlinuz-$kver in $kdeb"
[ -x "$cache/busybox/bin/busybox" ] || die "no bin/busybox in $bdeb"
depmod -b "$cache/kernel" "$kver"

cat >"$cache/board.env" <<ENV
KVER=$kver
KERNEL=$cache/kernel/boot/vmlinuz-$kver
MODROOT=$cache/kernel
BUSYBOX=$cache/busybox/bin/busybox
ENV
touch "$cache/ready"
echo "fetch: kernel $kver ready in $cache"
