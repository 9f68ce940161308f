#!/bin/sh
# cross_raw.sh - the same scene and options must give the same image bytes
# on every architecture.  Each image is rendered by zalpha-raw (targets/raw:
# the resolved scanlines' integers, little-endian) natively and by each
# cross build under its qemu-user command (called explicitly: no binfmt),
# JOBS images at a time; every cross image is compared with the host's
# (cmp).  A difference prints the scene and options, the first differing
# byte offset and what sits there (row, channel, pixel), and the script
# fails.  Per image and per architecture the times are printed.
#
# Usage: tools/cross_raw.sh [-j JOBS] -o DIR HOST_RAW [TRIPLET "QEMU" CROSS_RAW]... -- IMAGE...
#   IMAGE is SCENE (zalpha-raw's default options) or SCENE,OPTION[,OPTION...]
#   with zalpha-raw's options in their one-word form, e.g.
#   scenes/soft_panel.scn,--shadow=reference=4 (so no comma in SCENE).
#   DIR/host/NAME.raw stay (NAME: the scene's base name, then the options
#   without their dashes, e.g. soft_panel,shadow=reference=4); DIR/TRIPLET/
#   NAME.raw are removed when they are all equal to the host's and kept for
#   inspection otherwise.
set -eu
usage() {
    echo "usage: $0 [-j JOBS] -o DIR HOST_RAW [TRIPLET \"QEMU COMMAND\" CROSS_RAW]... -- SCENE[,OPTION...]..." >&2
    exit 2
}
jobs=2
outdir=
while getopts j:o: opt; do
    case $opt in
    j) jobs=$OPTARG ;;
    o) outdir=$OPTARG ;;
    *) usage ;;
    esac
done
shift $((OPTIND - 1))
[ -n "$outdir" ] && [ $# -ge 2 ] || usage
host=$1
shift
n=0
while [ $# -gt 0 ] && [ "$1" != -- ]; do
    [ $# -ge 3 ] || usage
    n=$((n + 1))
    eval "label_$n=\$1 qemu_$n=\$2 bin_$n=\$3"
    shift 3
done
[ "${1-}" = -- ] || usage
shift
[ $# -gt 0 ] || usage

now_ms() { echo $(($(date +%s%N) / 1000000)); }
secs() { echo "$(($1 / 1000)).$(printf %03d $(($1 % 1000)))"; }

# An IMAGE's parts: scene=the scene file, opts=its options, space-separated.
split_image() {
    scene=${1%%,*}
    case $1 in
    *,*) opts=$(printf '%s' "${1#*,}" | tr , ' ') ;;
    *) opts= ;;
    esac
}

mkdir -p "$outdir"
# One line per image: NAME IMAGE.
list=$outdir/images.list
: >"$list"
n_scenes=0
n_variants=0
for im in "$@"; do
    split_image "$im"
    [ -f "$scene" ] || { echo "cross_raw: no such scene: $scene${opts:+ (in $im)}" >&2; exit 1; }
    nm=$(basename "$scene" .scn | tr ' ' _)
    if [ -n "$opts" ]; then
        nm="$nm,$(printf '%s' "${im#*,}" | sed 's/^--//; s/,--/,/g' | tr ' /' '__')"
        n_variants=$((n_variants + 1))
    else
        n_scenes=$((n_scenes + 1))
    fi
    if cut -d' ' -f1 "$list" | grep -qxF -- "$nm"; then
        echo "cross_raw: two images named $nm (the same scene and options twice?)" >&2
        exit 1
    fi
    printf '%s %s\n' "$nm" "$im" >>"$list"
done
what="$(wc -l <"$list") images ($n_scenes scenes, $n_variants option variants)"

# render LABEL "QEMU" BIN [ORDER]: every image (of the file ORDER, else in
# the given order) into $outdir/LABEL/, JOBS at a time; sets wall (ms) and
# returns 1 if a render failed.
render() {
    dir=$outdir/$1
    rm -rf "$dir"
    mkdir -p "$dir"
    echo "cross_raw: rendering $what: $1 ($([ -n "$2" ] && echo "$2 ")$3, $jobs at a time)"
    t0=$(now_ms)
    rc=0
    ZA_QEMU=$2 ZA_BIN=$3 ZA_DIR=$dir xargs -P "$jobs" -I{} sh -c '
        n=${1%% *}
        im=${1#* }
        s=${im%%,*}
        case $im in
        *,*) opts=$(printf "%s" "${im#*,}" | tr , " ") ;;
        *) opts= ;;
        esac
        t0=$(date +%s%N)
        set -f
        if $ZA_QEMU "$ZA_BIN" $opts -- "$s" "$ZA_DIR/$n.raw" 2>"$ZA_DIR/$n.err"; then
            echo $((($(date +%s%N) - t0) / 1000000)) >"$ZA_DIR/$n.ms"
        else
            echo "cross_raw: $ZA_QEMU $ZA_BIN $opts $s failed:" >&2
            cat "$ZA_DIR/$n.err" >&2
            exit 1
        fi' sh {} <"${4:-$list}" || rc=1
    wall=$(($(now_ms) - t0))
    return $rc
}

# where OFFSET (0-based) lies in SCENE's raw image (OPTS: its options, for
# --size=WxH): row, channel, pixel
locate() {
    size=$(printf '%s\n' $3 | sed -n 's/^--size=\([0-9]*\)x\([0-9]*\)$/\1 \2/p')
    awk -v off="$2" -v size="$size" '
    $1 == "size" { w = $2; h = $3 }
    $1 == "light" { l++ }
    END {
        if (w == "") { w = 512; h = 512 }
        if (size != "") { split(size, wh, " "); w = wh[1]; h = wh[2] }
        row = w * (12 + 2 * l)
        y = int(off / row); r = off % row
        if (r < 8 * w) { split("r g b a", ch, " "); c = ch[int(r / (2 * w)) + 1]; x = int((r % (2 * w)) / 2) }
        else if (r < 12 * w) { c = "z"; x = int((r - 8 * w) / 4) }
        else { k = int((r - 12 * w) / (2 * w)); c = "vis[" k "]"; x = int(((r - 12 * w) % (2 * w)) / 2) }
        printf "row y=%d, channel %s, pixel x=%d (%dx%d, %d lights)", y, c, x, w, h, l
    }' "$1"
}

fail=0
render host "" "$host" || fail=1
wall_host=$wall
# The cross runs take the images longest first (by the host's times), so
# that no long one starts last.
order=$outdir/images.order
while IFS= read -r line; do
    ms=$(cat "$outdir/host/${line%% *}.ms" 2>/dev/null || echo 0)
    printf '%s %s\n' "$ms" "$line"
done <"$list" | sort -k1,1nr | cut -d' ' -f2- >"$order"
i=1
while [ $i -le $n ]; do
    eval "label=\$label_$i qemu=\$qemu_$i bin=\$bin_$i"
    render "$label" "$qemu" "$bin" "$order" || fail=1
    eval "wall_$i=\$wall"
    i=$((i + 1))
done

# compare
same=0
while IFS= read -r line; do
    nm=${line%% *}
    split_image "${line#* }"
    s=$scene${opts:+ $opts}
    i=1
    while [ $i -le $n ]; do
        eval "label=\$label_$i"
        a=$outdir/host/$nm.raw
        b=$outdir/$label/$nm.raw
        if [ -f "$a" ] && [ -f "$b" ]; then
            if msg=$(cmp -- "$a" "$b" 2>&1); then
                same=$((same + 1))
            else
                fail=1
                off=$(echo "$msg" | sed -n 's/.* differ: \(byte\|char\) \([0-9]*\).*/\2/p')
                if [ -n "$off" ]; then
                    off=$((off - 1))
                    echo "cross_raw: $s: $label differs from host at byte offset $off: $(locate "$scene" "$off" "$opts")" >&2
                else
                    # one file is a prefix of the other: they differ where it ends
                    off=$(echo "$msg" | sed -n 's/.*EOF on .* after byte \([0-9]*\).*/\1/p')
                    echo "cross_raw: $s: $label differs from host at byte offset ${off:-?}:" \
                        "$(wc -c <"$a") bytes on host, $(wc -c <"$b") on $label ($msg)" >&2
                fi
            fi
        fi
        i=$((i + 1))
    done
done <"$list"

# times
cw=22 # the first column: the scene's base name and the options
while IFS= read -r line; do
    split_image "${line#* }"
    l=$(printf '%s' "$(basename "$scene")${opts:+ $opts}" | wc -c)
    [ "$l" -le $cw ] || cw=$l
done <"$list"
printf '\ncross_raw: seconds per image (%d at a time)\n' "$jobs"
printf "  %-${cw}s %10s" "scene and options" host
i=1
while [ $i -le $n ]; do eval "printf ' %20s' \"\$label_$i\""; i=$((i + 1)); done
echo
while IFS= read -r line; do
    nm=${line%% *}
    split_image "${line#* }"
    printf "  %-${cw}s" "$(basename "$scene")${opts:+ $opts}"
    for label in host $(i=1; while [ $i -le $n ]; do eval "echo \$label_$i"; i=$((i + 1)); done); do
        w=10
        [ "$label" = host ] || w=20
        if [ -f "$outdir/$label/$nm.ms" ]; then
            printf " %${w}s" "$(secs "$(cat "$outdir/$label/$nm.ms")")"
        else
            printf " %${w}s" failed
        fi
    done
    echo
done <"$list"
printf "  %-${cw}s %10s" "wall clock, all" "$(secs "$wall_host")"
i=1
while [ $i -le $n ]; do eval "printf ' %20s' \"\$(secs \$wall_$i)\""; i=$((i + 1)); done
echo
i=1
while [ $i -le $n ]; do
    eval "printf '  %s: %s x the host\n' \"\$label_$i\" \"\$(awk -v a=\$wall_$i -v b=$wall_host 'BEGIN { printf \"%.1f\", a / b }')\""
    i=$((i + 1))
done

if [ $fail != 0 ]; then
    echo "cross_raw: FAILED: images differ between architectures or a render failed" >&2
    exit 1
fi
i=1
while [ $i -le $n ]; do
    eval "rm -f \"\$outdir/\$label_$i\"/*.raw"
    i=$((i + 1))
done
echo "cross_raw: $what x $n architectures: every image byte-identical to the host's ($same comparisons)"
