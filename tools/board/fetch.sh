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
# Locking: CACHE/.lock (flock), whoever runs us (board tests with different
# B share the cache).  A finished cache is checked under a shared lock; the
# fetch itself, from the re-check to CACHE/ready, holds the exclusive lock,
# so one fetch at a time and nobody reads a half-made cache.  A reader that
# must keep the files (board_test.sh, until QEMU has read the kernel) takes
# the shared lock itself after we return.  FETCH_LOCK_WAIT=S bounds the
# wait (default 900 s).
#
# On success CACHE/board.env holds (sourceable):
#   KVER=...  KERNEL=CACHE/kernel/boot/vmlinuz-KVER  MODROOT=CACHE/kernel
#   BUSYBOX=CACHE/busybox/bin/busybox
set -eu
cache=${1:-.cache/board}
mkdir -p "$cache"
cache=$(cd "$cache" && pwd)
die() { echo "fetch: $*" >&2; exit 1; }
wait_s=${FETCH_LOCK_WAIT:-900}
command -v flock >/dev/null 2>&1 || die "'flock' not found (util-linux)"

# 0 when the cache is finished and whole.
cached() {
    [ -f "$cache/ready" ] && [ -f "$cache/board.env" ] || return 1
    . "$cache/board.env"
    [ -f "$KERNEL" ] && [ -x "$BUSYBOX" ] && [ -f "$MODROOT/lib/modules/$KVER/modules.dep" ]
}

exec 9>"$cache/.lock"
flock -s -w "$wait_s" 9 || die "$cache/.lock: another fetch has held it for $wait_s s"
if cached; then
    echo "fetch: using cached kernel $KVER and busybox ($cache)"
    exit 0
fi
# Fetch: the exclusive lock (a conversion: another fetch may get in first,
# so look again once we have it).
flock -x -w "$wait_s" 9 || die "$cache/.lock: held by others for $wait_s s"
if cached; then
    echo "fetch: using cached kernel $KVER and busybox ($cache), fetched meanwhile by another run"
    exit 0
fi

for t in apt-get apt-cache dpkg-deb depmod; do
    command -v "$t" >/dev/null 2>&1 || die "'$t' not found (run tools/setup.sh)"
done
dpkg --print-foreign-architectures | grep -qx arm64 ||
    die "Debian architecture arm64 is not enabled (run tools/setup.sh as root)"

# The kernel the archive serves now: the metapackage's dependency.
kernel_pkg() {
    apt-cache depends linux-image-arm64:arm64 2>/dev/null |
        sed -n 's/^ *Depends: \(linux-image-[0-9][^ :]*-arm64\)\(:arm64\)\{0,1\}$/\1/p' | head -n 1
}
# download PKG...: 0 when apt-get download got them all into debs.tmp.
download() {
    rm -rf "$cache/debs.tmp"
    mkdir -p "$cache/debs.tmp"
    for p in "$@"; do
        # apt-get download warns about the _apt sandbox when run as root.
        (cd "$cache/debs.tmp" && apt-get download -q "$p") >"$cache/apt.log" 2>&1 || return 1
    done
}

kpkg=$(kernel_pkg)
if [ -z "$kpkg" ] || ! { echo "fetch: downloading $kpkg-unsigned:arm64 and busybox-static:arm64"; \
                         download "$kpkg-unsigned:arm64" busybox-static:arm64; }; then
    # An old package list names files the archive no longer has: refresh it
    # once when we may.
    if [ "$(id -u)" = 0 ]; then
        echo "fetch: refreshing the package lists (apt-get update)"
        apt-get update -q >"$cache/apt-update.log" 2>&1 || {
            sed 's/^/fetch:   /' "$cache/apt-update.log" >&2
            die "apt-get update failed: the Debian archive is unreachable"
        }
        kpkg=$(kernel_pkg)
        [ -n "$kpkg" ] || die "apt-cache does not know linux-image-arm64:arm64 even after apt-get update"
        echo "fetch: downloading $kpkg-unsigned:arm64 and busybox-static:arm64"
        download "$kpkg-unsigned:arm64" busybox-static:arm64 || {
            sed 's/^/fetch:   /' "$cache/apt.log" >&2
            die "could not download $kpkg-unsigned:arm64 / busybox-static:arm64 from the Debian archive (is it reachable?)"
        }
    else
        [ -z "$kpkg" ] || sed 's/^/fetch:   /' "$cache/apt.log" >&2
        die "could not get the arm64 kernel from the Debian archive: unreachable, or an old package list (run 'sudo apt-get update')"
    fi
fi
kver=${kpkg#linux-image-}
upkg=$kpkg-unsigned
rm -rf "$cache/debs" "$cache/kernel" "$cache/busybox" "$cache/ready" "$cache/board.env"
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
