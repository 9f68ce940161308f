#!/bin/sh
# The core's promises, checked: every src/*.c compiles with
# -mgeneral-regs-only (no floating point can be generated), and the core's
# objects reference no heap, stdio or libm symbol.
set -eu
CC=${CC:-gcc}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
for f in src/*.c; do
    o="$tmp/$(basename "$f" .c).o"
    if ! $CC -std=c99 -O2 -Wall -Wextra -Werror -pedantic -mgeneral-regs-only -Iinclude -c "$f" -o "$o"; then
        echo "check_core: $f does not build with -mgeneral-regs-only" >&2
        fail=1
    fi
done
[ $fail = 0 ] || exit 1
bad=$(nm -u "$tmp"/*.o | grep -E ' U (malloc|calloc|realloc|free|printf|fprintf|puts|fopen|fwrite|sqrt|sin|cos|tan|pow|floor)$' || true)
if [ -n "$bad" ]; then
    echo "check_core: the core calls libc's heap, stdio or libm:" >&2
    echo "$bad" >&2
    exit 1
fi
und=$(nm -u "$tmp"/*.o | awk '{print $2}' | sort -u | grep -v -E '^(memset|memcpy|memmove|memcmp|_GLOBAL_OFFSET_TABLE_|__(u?(div|mod)di3|aeabi_[a-z0-9]+|ashldi3|ashrdi3|lshrdi3|muldi3|stack_chk_fail))$' || true)
ext=$(echo "$und" | while read -r s; do [ -z "$s" ] && continue; nm "$tmp"/*.o | grep -q " [TDBRC] $s\$" || echo "$s"; done)
if [ -n "$ext" ]; then
    echo "check_core: the core needs symbols from outside itself:" >&2
    echo "$ext" >&2
    exit 1
fi
echo "check_core: core builds with -mgeneral-regs-only and needs only mem* from libc (and compiler helpers)"
