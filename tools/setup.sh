#!/bin/sh
# Installs the Debian 12 packages zalpha's builds and tests need, when they
# are missing: apt-get as root, otherwise print the command and stop.
#   host:   compiler, OpenEXR, cmocka, libpng, libgpiod
#   cross:  aarch64 / armhf Linux compilers with libgpiod and cmocka for
#           those architectures (Debian multiarch), the freestanding
#           arm-none-eabi and riscv64-unknown-elf compilers, qemu-user
#   board:  qemu-system-arm, kmod (depmod), cpio for the emulated board
set -eu
foreign="arm64 armhf"
pkgs="build-essential pkg-config libopenexr-dev libcmocka-dev libpng-dev libgpiod-dev
gcc-aarch64-linux-gnu gcc-arm-linux-gnueabihf gcc-arm-none-eabi gcc-riscv64-unknown-elf
libnewlib-arm-none-eabi qemu-user
libgpiod-dev:arm64 libcmocka-dev:arm64 libgpiod-dev:armhf libcmocka-dev:armhf
qemu-system-arm kmod cpio"
missing=""
for p in $pkgs; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
        missing="$missing $p"
done
archs=""
for a in $foreign; do
    dpkg --print-foreign-architectures | grep -qx "$a" || archs="$archs $a"
done
[ -z "$missing" ] && [ -z "$archs" ] && exit 0
cmd="apt-get install -y --no-install-recommends$missing"
if [ "$(id -u)" = 0 ]; then
    for a in $archs; do
        echo "setup: adding Debian architecture $a"
        dpkg --add-architecture "$a"
    done
    echo "setup: installing$missing"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >/dev/null
    $cmd
else
    for a in $archs; do
        echo "setup: run:  sudo dpkg --add-architecture $a" >&2
    done
    echo "setup: missing Debian packages:$missing" >&2
    echo "setup: run:  sudo apt-get update && sudo $cmd" >&2
    exit 1
fi
