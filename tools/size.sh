#!/bin/sh
# size.sh - the core's static footprint, from its archive: per object the
# .text/.data/.bss sizes (size), then every static data symbol in the
# archive (nm -S --size-sort), largest first, in bytes and KiB/MiB, and the
# totals.  Nothing here knows the core's buffers by name: a new static array
# in any src/*.c shows up by itself.
#
# Usage: tools/size.sh ARCHIVE [TOOL_PREFIX]
#   TOOL_PREFIX is put before "size" and "nm" (e.g. arm-none-eabi- or
#   riscv64-linux-gnu-); without it, $CROSS_COMPILE is used, and without
#   that the host's tools.  $SIZE and $NM, when set, name the tools outright.
#        tools/size.sh --summary NAME:TOOL_PREFIX:ARCHIVE[:ELF]...
#   one table: per architecture the .text/.data/.bss summed over the
#   archive's objects (the core alone), and, when given, the totals of a
#   linked ELF (the core with its support code and libgcc).  An empty
#   TOOL_PREFIX is the host's tools.  The ARCHIVE form prints this table
#   too, after its listing, when $ZA_SIZE_SUMMARY holds such entries
#   (separated by blanks; `make size` sets it, mk/cross.mk).
#
# nm's symbol types: b B (.bss), s S (small .bss, e.g. RISC-V .sbss) and C
# (common) are zero-initialised RAM; d D and g G (small data) are
# initialised RAM; r R are read-only tables (flash on a microcontroller).
set -eu

# Berkeley sizes "text data bss" of FILE (summed over an archive's members).
sum_sections() {
    "$1" "$2" | awk 'NR > 1 && $1 ~ /^[0-9]+$/ { t += $1; d += $2; b += $3 }
        END { printf "%d %d %d\n", t, d, b }'
}

summary() {
    echo "== the core per architecture: bytes summed over libzalpha.a's objects"
    echo "   (.text includes .rodata; ELF: the linked bare-metal program, core +"
    echo "   targets/freestanding/start.c + libgcc, .bss with its 64 KiB stack)"
    printf '%-10s %9s %7s %10s %10s    %s\n' arch .text .data .bss total "linked ELF: .text .data .bss = total"
    for entry in "$@"; do
        name=${entry%%:*}
        rest=${entry#*:}
        pfx=${rest%%:*}
        rest=${rest#*:}
        case $rest in
        *:*) arc=${rest%%:*} elf=${rest#*:} ;;
        *) arc=$rest elf= ;;
        esac
        tool=${pfx}size
        if ! command -v "$tool" >/dev/null 2>&1; then
            echo "size.sh: $tool not found (tool prefix: '$pfx')" >&2
            exit 1
        fi
        [ -f "$arc" ] || { echo "size.sh: no such archive: $arc" >&2; exit 1; }
        set -- $(sum_sections "$tool" "$arc")
        line=$(printf '%-10s %9d %7d %10d %10d' "$name" "$1" "$2" "$3" $(($1 + $2 + $3)))
        if [ -n "$elf" ]; then
            [ -f "$elf" ] || { echo "size.sh: no such ELF: $elf" >&2; exit 1; }
            set -- $("$tool" "$elf" | awk 'NR == 2 { print $1, $2, $3 }')
            line="$line    $(printf '%6d %4d %8d = %d' "$1" "$2" "$3" $(($1 + $2 + $3)))"
        fi
        echo "$line"
    done
}

if [ "${1-}" = --summary ]; then
    shift
    [ $# -gt 0 ] || { echo "usage: $0 --summary NAME:TOOL_PREFIX:ARCHIVE[:ELF]..." >&2; exit 2; }
    summary "$@"
    exit 0
fi

if [ $# -lt 1 ] || [ $# -gt 2 ]; then
    echo "usage: $0 ARCHIVE [TOOL_PREFIX]" >&2
    exit 2
fi
ar=$1
prefix=${2-${CROSS_COMPILE-}}
SIZE=${SIZE:-${prefix}size}
NM=${NM:-${prefix}nm}

if [ ! -f "$ar" ]; then
    echo "size.sh: no such archive: $ar" >&2
    exit 1
fi
for tool in "$SIZE" "$NM"; do
    if ! command -v "$tool" >/dev/null 2>&1; then
        echo "size.sh: $tool not found (tool prefix: '${prefix}')" >&2
        exit 1
    fi
done

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$SIZE" "$ar" >"$tmp/size"
"$NM" -S --size-sort "$ar" >"$tmp/nm"

# One row per sized symbol: bytes (decimal), type, object, name.  nm prints
# "OBJECT.o:" before each member's symbols and "ADDR SIZE TYPE NAME" rows;
# sizes are hex.  (Plain awk: mawk has no strtonum.)
awk '
function hex(s,    i, n, c) {
    n = 0
    s = tolower(s)
    for (i = 1; i <= length(s); i++) {
        c = index("0123456789abcdef", substr(s, i, 1))
        if (c == 0) return -1
        n = n * 16 + c - 1
    }
    return n
}
/^[^ ]+:$/ { obj = substr($0, 1, length($0) - 1); next }
NF >= 4 && $3 ~ /^[bBsSCdDgGrR]$/ {
    n = hex($2)
    if (n >= 0) printf "%d %s %s %s\n", n, $3, obj, $4
}' "$tmp/nm" | sort -k1,1nr -k3,3 -k4,4 >"$tmp/syms"

echo "== sections per object ($SIZE $ar)"
cat "$tmp/size"
# Berkeley format: text data bss dec hex filename; the header row is skipped.
awk 'NR > 1 && $1 ~ /^[0-9]+$/ { t += $1; d += $2; b += $3 }
END { printf "%7d %7d %9d   (total .text .data .bss)\n", t, d, b }' "$tmp/size"

table() {
    # $1: title, $2: awk regex of nm types
    echo
    echo "== $1"
    awk -v pat="$2" '
    function human(n) {
        if (n >= 1048576) return sprintf("%.2f MiB", n / 1048576)
        if (n >= 1024) return sprintf("%.1f KiB", n / 1024)
        return n " B"
    }
    BEGIN { printf "%12s %11s  %-4s %-20s %s\n", "bytes", "", "type", "object", "symbol" }
    $2 ~ pat {
        printf "%12d %11s  %-4s %-20s %s\n", $1, human($1), $2, $3, $4
        total += $1; count++
    }
    END {
        total += 0; count += 0
        if (count == 0) print "  (none)"
        printf "%12d %11s  total of %d symbols\n", total, human(total), count
    }' "$tmp/syms"
}

table "zero-initialised RAM: .bss (nm types b B s S C)" '^[bBsSC]$'
table "initialised RAM: .data (nm types d D g G)" '^[dDgG]$'
table "read-only tables: .rodata (nm types r R)" '^[rR]$'

echo
echo "(section sizes also hold alignment padding and unnamed data such as jump tables)"
awk 'NR > 1 && $1 ~ /^[0-9]+$/ { b += $3 }
END {
    if (b >= 1048576) h = sprintf("%.2f MiB", b / 1048576)
    else if (b >= 1024) h = sprintf("%.1f KiB", b / 1024)
    else h = b " B"
    printf "total .bss: %d bytes (%s)\n", b, h
}' "$tmp/size"

if [ -n "${ZA_SIZE_SUMMARY-}" ]; then
    echo
    # shellcheck disable=SC2086 # entries are separated by blanks
    summary $ZA_SIZE_SUMMARY
fi
