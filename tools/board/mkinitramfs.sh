#!/bin/sh
# mkinitramfs.sh - the emulated board's initramfs (gzip'd newc cpio).
#
#   tools/board/mkinitramfs.sh -o OUT.cpio.gz -p ZALPHA_FB -s SCENE.scn -c BOARD.conf
#                              [-k KDMODE] [-C CACHE]
#
#   -p  the static aarch64 zalpha-fb          -> /bin/zalpha-fb
#   -s  the scene                             -> /scene.scn
#   -c  the board's GPIO config               -> /etc/zalpha/qemu-virt.conf
#   -k  the static aarch64 console check tool -> /bin/kdmode (optional)
#   -C  fetch.sh's cache (default .cache/board): kernel modules, busybox
#   /init is tools/board/init.sh (beside this script).
#
# The image holds busybox (its applets are linked at boot by /init), the
# virtio-gpu modules with their dependencies and a modules.dep made for
# them by depmod, and the files above; everything owned by root.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out= prog= scene= conf= kdmode= cache=.cache/board
die() { echo "mkinitramfs: $*" >&2; exit 1; }
while getopts o:p:s:c:k:C: opt; do
    case $opt in
    o) out=$OPTARG ;; p) prog=$OPTARG ;; s) scene=$OPTARG ;; c) conf=$OPTARG ;;
    k) kdmode=$OPTARG ;; C) cache=$OPTARG ;;
    *) die "usage: mkinitramfs.sh -o OUT -p ZALPHA_FB -s SCENE -c CONF [-k KDMODE] [-C CACHE]" ;;
    esac
done
[ -n "$out" ] && [ -n "$prog" ] && [ -n "$scene" ] && [ -n "$conf" ] ||
    die "usage: mkinitramfs.sh -o OUT -p ZALPHA_FB -s SCENE -c CONF [-k KDMODE] [-C CACHE]"
for f in "$prog" "$scene" "$conf" ${kdmode:+"$kdmode"}; do
    [ -f "$f" ] || die "$f: no such file"
done
[ -f "$cache/board.env" ] || die "$cache/board.env missing: run tools/board/fetch.sh first"
. "$cache/board.env"

# Modules for the framebuffer, loaded in this order by /init.
mods="virtio_mmio virtio_gpu"

stage=$(mktemp -d "${TMPDIR:-/tmp}/zalpha-initramfs.XXXXXX")
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage/bin" "$stage/sbin" "$stage/etc/zalpha" "$stage/proc" "$stage/sys" \
         "$stage/dev" "$stage/tmp" "$stage/lib/modules/$KVER"
cp "$BUSYBOX" "$stage/bin/busybox"
ln -s busybox "$stage/bin/sh"
cp "$prog" "$stage/bin/zalpha-fb"
[ -z "$kdmode" ] || cp "$kdmode" "$stage/bin/kdmode"
chmod 755 "$stage/bin"/*
cp "$scene" "$stage/scene.scn"
cp "$conf" "$stage/etc/zalpha/qemu-virt.conf"
cp "$here/init.sh" "$stage/init"
chmod 755 "$stage/init"
echo "$mods" >"$stage/etc/zalpha/modules"

# The modules and everything they depend on, from the kernel's modules.dep.
src=$MODROOT/lib/modules/$KVER
need=$(awk -v want="$mods" '
    function key(p) { sub(/.*\//, "", p); sub(/\.ko.*$/, "", p); gsub(/-/, "_", p); return p }
    BEGIN { n = split(want, w, " "); for (i = 1; i <= n; i++) wanted[w[i]] = 1 }
    { f = $1; sub(/:$/, "", f)
      if (key(f) in wanted) { print f; for (i = 2; i <= NF; i++) print $i; found[key(f)] = 1 } }
    END { for (m in wanted) if (!(m in found)) { print "missing module " m > "/dev/stderr"; exit 1 } }
' "$src/modules.dep" | sort -u) || die "modules not found in $src/modules.dep"
for m in $need; do
    mkdir -p "$stage/lib/modules/$KVER/$(dirname "$m")"
    cp "$src/$m" "$stage/lib/modules/$KVER/$m"
done
cp "$src/modules.builtin" "$src/modules.order" "$stage/lib/modules/$KVER/"
[ ! -f "$src/modules.builtin.modinfo" ] || cp "$src/modules.builtin.modinfo" "$stage/lib/modules/$KVER/"
depmod -b "$stage" "$KVER"

mkdir -p "$(dirname "$out")"
(cd "$stage" && find . | LC_ALL=C sort | cpio -o -H newc -R 0:0 --quiet) | gzip -6 >"$out.tmp"
mv "$out.tmp" "$out"
echo "mkinitramfs: $out ($(wc -c <"$out") bytes; kernel $KVER; modules:$(echo "$need" | sed 's|.*/||; s|\.ko.*||' | tr '\n' ' ' | sed 's/^/ /; s/ $//'))"
