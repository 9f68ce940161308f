#!/bin/sh
# Installs the Debian 12 packages zalpha's host build and tests need, when
# they are missing: apt-get as root, otherwise print the command and stop.
set -eu
pkgs="build-essential pkg-config libopenexr-dev libcmocka-dev libpng-dev"
missing=""
for p in $pkgs; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
        missing="$missing $p"
done
[ -z "$missing" ] && exit 0
cmd="apt-get install -y --no-install-recommends$missing"
if [ "$(id -u)" = 0 ]; then
    echo "setup: installing$missing"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >/dev/null
    $cmd
else
    echo "setup: missing Debian packages:$missing" >&2
    echo "setup: run:  sudo $cmd" >&2
    exit 1
fi
