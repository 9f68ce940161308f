#!/bin/sh
# setup.sh - installs the Debian 12 packages zalpha's builds and tests need,
# then proves them: a probe is compiled and linked with every toolchain.
#
#   tools/setup.sh            install what is missing (apt-get as root,
#                             otherwise print the command and stop), probe
#   tools/setup.sh --probe    probe again even when nothing changed
#
#   host:   compiler, OpenEXR (+ Imath's half.h), ISA-L (igzip: the EXR
#           writer's ZIP), cmocka, libpng, libgpiod, Embree 3 (the ray-traced
#           oracle)
#   cross:  aarch64 / armhf Linux compilers, their C library headers (the
#           compilers only *recommend* them, and --no-install-recommends
#           skips recommendations), libgpiod and cmocka for those
#           architectures (Debian multiarch), the freestanding arm-none-eabi
#           and riscv64-unknown-elf compilers, qemu-user
#   board:  qemu-system-arm, kmod (depmod), cpio for the emulated board
#   fuzz:   clang-15 and libFuzzer (make fuzz)
#   docs:   groff and mandoc (the man pages are checked by make install-test)
#
# Probes run after an install and whenever dpkg's database is newer than
# the stamp they leave ($STAMP, default build/.setup-probed); a failing
# probe names the package that provides what it lacks and stops.
set -eu
foreign="arm64 armhf"
host_pkgs="build-essential pkg-config libopenexr-dev libimath-dev libisal-dev libcmocka-dev
libpng-dev libgpiod-dev libembree-dev"
cross_pkgs="gcc-aarch64-linux-gnu libc6-dev-arm64-cross gcc-arm-linux-gnueabihf
libc6-dev-armhf-cross gcc-arm-none-eabi gcc-riscv64-unknown-elf libnewlib-arm-none-eabi
qemu-user libgpiod-dev:arm64 libcmocka-dev:arm64 libgpiod-dev:armhf libcmocka-dev:armhf"
board_pkgs="qemu-system-arm kmod cpio"
docs_pkgs="groff-base mandoc"
fuzz_pkgs="clang-15 libfuzzer-15-dev"
pkgs="$host_pkgs $cross_pkgs $board_pkgs $fuzz_pkgs $docs_pkgs"
stamp=${STAMP:-build/.setup-probed}
force=
[ "${1-}" = --probe ] && force=1

missing=""
for p in $pkgs; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
        missing="$missing $p"
done
archs=""
for a in $foreign; do
    dpkg --print-foreign-architectures | grep -qx "$a" || archs="$archs $a"
done
if [ -n "$missing" ] || [ -n "$archs" ]; then
    cmd="apt-get install -y --no-install-recommends$missing"
    if [ "$(id -u)" != 0 ]; then
        for a in $archs; do
            echo "setup: run:  sudo dpkg --add-architecture $a" >&2
        done
        echo "setup: missing Debian packages:$missing" >&2
        echo "setup: run:  sudo apt-get update && sudo $cmd" >&2
        exit 1
    fi
    for a in $archs; do
        echo "setup: adding Debian architecture $a"
        dpkg --add-architecture "$a"
    done
    echo "setup: installing$missing"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >/dev/null || { echo "setup: apt-get update failed" >&2; exit 1; }
    $cmd
    force=1
fi

# Nothing installed since the last good probe: done.
if [ -z "$force" ] && [ -f "$stamp" ] && [ ! /var/lib/dpkg/status -nt "$stamp" ]; then
    exit 0
fi

dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat >"$dir/linux.c" <<'EOF'
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <gpiod.h>
#include <cmocka.h>
int main(void)
{
    printf("%s\n", gpiod_version_string());
    return 0;
}
EOF
cat >"$dir/host.c" <<'EOF'
#include <openexr.h>
#include <png.h>
#include <half.h>
#include <embree3/rtcore.h>
#include <isa-l/igzip_lib.h>
int main(void)
{
    struct isal_zstream z;
    int major, minor, patch;
    const char *extra;
    RTCDevice d = rtcNewDevice(NULL);
    isal_deflate_stateless_init(&z);
    exr_get_library_version(&major, &minor, &patch, &extra);
    int ok = d != NULL && imath_half_to_float(imath_float_to_half(1.5f)) == 1.5f &&
             png_access_version_number() > 0 && major == 3;
    rtcReleaseDevice(d);
    return !ok;
}
EOF
cat >"$dir/bare.c" <<'EOF'
#include <stddef.h>
#include <stdint.h>
int32_t probe(const int32_t *p, size_t n) { return n ? p[0] : 0; }
EOF
cat >"$dir/fuzz.c" <<'EOF'
#include <stddef.h>
#include <stdint.h>
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { (void)data; (void)size; return 0; }
EOF

# probe WHAT PACKAGES COMMAND...: run COMMAND; on failure name PACKAGES.
probe() {
    what=$1 need=$2
    shift 2
    if ! "$@" >"$dir/log" 2>&1; then
        sed 's/^/setup:   /' "$dir/log" | head -n 8 >&2
        echo "setup: probe failed: $what; install: apt-get install --no-install-recommends $need" >&2
        exit 1
    fi
}
c11="-std=c11 -D_POSIX_C_SOURCE=200809L"
probe "host C (stdio, gpiod, cmocka)" "build-essential libgpiod-dev libcmocka-dev" \
    gcc $c11 "$dir/linux.c" -o "$dir/linux-host" -lgpiod -lcmocka
probe "host C runs" "build-essential libgpiod-dev libcmocka-dev" "$dir/linux-host"
probe "host OpenEXR, ISA-L, libpng, Imath half, Embree 3" \
    "libopenexr-dev libisal-dev libimath-dev libpng-dev libembree-dev" \
    gcc $c11 $(pkg-config --cflags OpenEXR Imath) "$dir/host.c" -o "$dir/host" \
    -lOpenEXRCore-3_1 -lisal $(pkg-config --libs Imath) -lpng -lembree3
probe "host OpenEXR, libpng, Imath half, Embree 3 run" "libembree-dev" "$dir/host"
for t in aarch64-linux-gnu:arm64:aarch64 arm-linux-gnueabihf:armhf:arm; do
    triplet=${t%%:*} rest=${t#*:}
    arch=${rest%%:*} qemu=qemu-${rest#*:}
    hdr=libc6-dev-$arch-cross
    # As the builds link: zalpha-fb static with libgpiod, the tests with cmocka.
    probe "$triplet C (stdio, gpiod, cmocka)" \
        "gcc-$triplet $hdr libgpiod-dev:$arch libcmocka-dev:$arch" \
        "$triplet-gcc" $c11 "$dir/linux.c" -o "$dir/linux-$arch" -lgpiod -lcmocka
    probe "$triplet static C (stdio, gpiod)" "$hdr libgpiod-dev:$arch" \
        "$triplet-gcc" $c11 -static "$dir/linux.c" -o "$dir/linux-$arch-static" -lgpiod
    probe "$triplet programs under $qemu" qemu-user "$qemu" -L "/usr/$triplet" "$dir/linux-$arch"
    probe "$triplet programs under $qemu" qemu-user "$qemu" "$dir/linux-$arch-static"
done
probe "arm-none-eabi freestanding object" "gcc-arm-none-eabi" \
    arm-none-eabi-gcc -std=c99 -ffreestanding -mcpu=cortex-m7 -mthumb -c "$dir/bare.c" -o "$dir/arm.o"
probe "riscv64-unknown-elf freestanding object" "gcc-riscv64-unknown-elf" \
    riscv64-unknown-elf-gcc -std=c99 -ffreestanding -march=rv64imac -mabi=lp64 -c "$dir/bare.c" \
    -o "$dir/rv.o"
probe "qemu-system-aarch64 (the emulated board)" qemu-system-arm qemu-system-aarch64 --version
probe "clang-15 libFuzzer with ASan + UBSan" "clang-15 libfuzzer-15-dev" \
    clang-15 -fsanitize=fuzzer,address,undefined "$dir/fuzz.c" -o "$dir/fuzz"
mkdir -p "$(dirname "$stamp")"
: >"$stamp"
echo "setup: every toolchain probed (host, aarch64, armhf, arm-none-eabi, riscv64, qemu, clang-15 libFuzzer)"
