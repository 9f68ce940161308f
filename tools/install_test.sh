#!/bin/sh
# install_test.sh - make install, checked in temporary DESTDIRs (make
# install-test; MAKE, B and CC come from the Makefile).
#
#   1. make install PREFIX=/usr/local DESTDIR=TMP: every file in its place
#      with its mode (the programs 755, the rest 644), and no other file;
#   2. the installed zalpha --version, zalpha-fb --version, zalpha.pc's
#      Version and the headers' ZA_VERSION are all include/za_version.h's;
#   3. each installed header compiles on its own (C99, -pedantic -Werror)
#      with pkg-config's Cflags;
#   4. tests/install/render_ppm.c built with `pkg-config --cflags --libs
#      zalpha` (PKG_CONFIG_LIBDIR and PKG_CONFIG_SYSROOT_DIR into TMP)
#      renders scenes/testbed.scn to a valid P6 PPM that is, byte for byte,
#      the PPM of the same program linked with the tree's libzalpha.a, and
#      pixel for pixel `zalpha render --preview`'s PNG (screen_check equal);
#   5. make uninstall leaves no file in TMP;
#   6. 1, 4 (pkg-config, build, same PPM) and 5 again with every directory
#      variable set apart, LIBDIR outside PREFIX;
#   7. the man pages format without a warning (groff -man -ww; mandoc
#      -Tlint -W style too when installed).
set -eu
MAKE=${MAKE:-make}
B=${B:-build}
CC=${CC:-gcc}
SCENE=scenes/testbed.scn
CFLAGS="-std=c99 -O2 -Wall -Wextra -Werror -pedantic"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
fail() {
    echo "install_test: $*" >&2
    exit 1
}

version=$(sed -n 's/^#define ZA_VERSION "\([^"]*\)"$/\1/p' include/za_version.h)
[ -n "$version" ] || fail "include/za_version.h: no ZA_VERSION"

# make install / uninstall into DESTDIR $1 with the variables after it.
run_make() {
    target=$1 dest=$2
    shift 2
    $MAKE -s --no-print-directory B="$B" DESTDIR="$dest" "$@" "$target" >"$tmp/make.log" 2>&1 ||
        { cat "$tmp/make.log" >&2; fail "make $target DESTDIR=$dest $* failed"; }
}

# The files DESTDIR $1 must hold, "MODE PATH" sorted; $2.. = the bin, lib,
# include, man and pkgconfig directories.
expected() {
    bin=$2 lib=$3 inc=$4 man=$5 pcdir=$6
    {
        echo "755 $bin/zalpha"
        echo "755 $bin/zalpha-fb"
        echo "644 $lib/libzalpha.a"
        echo "644 $pcdir/zalpha.pc"
        for h in include/*.h; do echo "644 $inc/zalpha/${h#include/}"; done
        echo "644 $man/man1/zalpha.1"
        echo "644 $man/man1/zalpha-fb.1"
        echo "644 $man/man5/zalpha-scene.5"
    } | sort
}

check_files() {
    dest=$1
    shift
    expected "$dest" "$@" >"$tmp/want"
    (cd "$dest" && find . ! -type d -printf '%m /%P\n' | sort) >"$tmp/got"
    diff -u "$tmp/want" "$tmp/got" >&2 || fail "$dest: installed files differ (- wanted, + found)"
    echo "install_test: $(wc -l <"$tmp/got") files in place with their modes, no others"
}

check_empty() {
    left=$(find "$1" ! -type d)
    [ -z "$left" ] || fail "make uninstall left: $left"
    echo "install_test: make uninstall removed every file"
}

# pkg-config OPTION... for zalpha in DESTDIR $1, its .pc in $2 there; one
# space between words.
pc() {
    root=$1 pcdir=$2
    shift 2
    out=$(PKG_CONFIG_LIBDIR="$root$pcdir" PKG_CONFIG_PATH= PKG_CONFIG_SYSROOT_DIR="$root" \
        pkg-config "$@" zalpha) || fail "pkg-config $* zalpha failed"
    # shellcheck disable=SC2086
    echo $out
}

# A valid binary PPM of the scene's size: header, then exactly 3 W H bytes,
# not all black.
check_ppm() {
    [ "$(head -n 1 "$1")" = P6 ] && [ "$(sed -n 2p "$1")" = "512 512" ] &&
        [ "$(sed -n 3p "$1")" = 255 ] || fail "$1: not a 512x512 P6 PPM with maxval 255"
    hdr=$(head -n 3 "$1" | wc -c)
    [ "$(wc -c <"$1")" -eq $((hdr + 3 * 512 * 512)) ] || fail "$1: not 3 x 512 x 512 bytes of pixels"
    [ "$(tail -c +$((hdr + 1)) "$1" | tr -d '\000' | wc -c)" -gt 0 ] || fail "$1: all black"
}

# ---------------------------------------------------------- 1. install
d=$tmp/root
mkdir "$d"
run_make install "$d" PREFIX=/usr/local
check_files "$d" /usr/local/bin /usr/local/lib /usr/local/include /usr/local/share/man \
    /usr/local/lib/pkgconfig

# ------------------------------------------------------------ 2. version
for p in zalpha zalpha-fb; do
    got=$("$d/usr/local/bin/$p" --version)
    [ "$got" = "$p $version" ] || fail "$p --version says '$got', not '$p $version'"
done
got=$(pc "$d" /usr/local/lib/pkgconfig --modversion)
[ "$got" = "$version" ] || fail "zalpha.pc: Version $got, not $version"
echo "install_test: zalpha, zalpha-fb --version and zalpha.pc: $version"

# ------------------------------------------------------------ 3. headers
cflags=$(pc "$d" /usr/local/lib/pkgconfig --cflags)
libs=$(pc "$d" /usr/local/lib/pkgconfig --libs)
[ "$cflags" = "-I$d/usr/local/include/zalpha" ] || fail "pkg-config --cflags: $cflags"
[ "$libs" = "-L$d/usr/local/lib -lzalpha" ] || fail "pkg-config --libs: $libs"
for h in "$d"/usr/local/include/zalpha/*.h; do
    printf '#include "%s"\ntypedef int za_probe; /* not an empty unit */\n' "${h##*/}" >"$tmp/one.c"
    # shellcheck disable=SC2086
    $CC $CFLAGS $cflags -c "$tmp/one.c" -o "$tmp/one.o" || fail "${h##*/} does not compile alone"
done
echo "install_test: pkg-config: $cflags | $libs; every header compiles alone"

# ------------------------------------------------ 4. a program against it
# shellcheck disable=SC2086
$CC $CFLAGS $cflags tests/install/render_ppm.c $libs -o "$tmp/render_installed"
# shellcheck disable=SC2086
$CC $CFLAGS -Iinclude tests/install/render_ppm.c "$B/libzalpha.a" -o "$tmp/render_tree"
[ "$("$tmp/render_installed" --version)" = "zalpha $version" ] || fail "the installed za_version.h"
"$tmp/render_installed" "$SCENE" "$tmp/installed.ppm"
"$tmp/render_tree" "$SCENE" "$tmp/tree.ppm"
check_ppm "$tmp/installed.ppm"
cmp "$tmp/installed.ppm" "$tmp/tree.ppm" || fail "the installed library renders other bytes than the tree's"
"$B/zalpha" render "$SCENE" -o "$tmp/ref.exr" --preview "$tmp/ref.png" --quiet
"$B/board/screen_check" equal "$tmp/installed.ppm" "$tmp/ref.png" >/dev/null ||
    fail "render_ppm's image is not zalpha render --preview's"
echo "install_test: render_ppm built with pkg-config: $SCENE = the tree's PPM byte for byte" \
    "= zalpha --preview pixel for pixel"

# ---------------------------------------------------------- 5. uninstall
run_make uninstall "$d" PREFIX=/usr/local
check_empty "$d"

# ------------------------------------------------- 6. other directories
d=$tmp/root2
mkdir "$d"
set -- PREFIX=/opt/zalpha BINDIR=/opt/zalpha/sbin LIBDIR=/usr/lib/zalpha INCLUDEDIR=/opt/inc \
    MANDIR=/opt/zalpha/man PKGCONFIGDIR=/usr/share/pkgconfig
run_make install "$d" "$@"
check_files "$d" /opt/zalpha/sbin /usr/lib/zalpha /opt/inc /opt/zalpha/man /usr/share/pkgconfig
cflags=$(pc "$d" /usr/share/pkgconfig --cflags)
libs=$(pc "$d" /usr/share/pkgconfig --libs)
[ "$cflags $libs" = "-I$d/opt/inc/zalpha -L$d/usr/lib/zalpha -lzalpha" ] ||
    fail "pkg-config with other directories: $cflags $libs"
# shellcheck disable=SC2086
$CC $CFLAGS $cflags tests/install/render_ppm.c $libs -o "$tmp/render_other"
"$tmp/render_other" "$SCENE" "$tmp/other.ppm"
cmp "$tmp/other.ppm" "$tmp/tree.ppm" || fail "other directories: another image"
run_make uninstall "$d" "$@"
check_empty "$d"
echo "install_test: BINDIR LIBDIR INCLUDEDIR MANDIR PKGCONFIGDIR apart from PREFIX: the same"

# ---------------------------------------------------------- 7. man pages
command -v groff >/dev/null || fail "groff is missing: apt-get install groff-base"
lint=groff
command -v mandoc >/dev/null && lint="groff, mandoc" || echo "install_test: no mandoc: groff only"
for m in man/*.[15]; do
    out=$(groff -t -man -Tutf8 -ww -z "$m" 2>&1)
    [ -z "$out" ] || fail "groff: $m: $out"
    if command -v mandoc >/dev/null; then
        mandoc -Tlint -W style "$m" || fail "mandoc -Tlint: $m"
    fi
done
echo "install_test: man pages format with no warning ($lint)"
echo "install_test: passed"
