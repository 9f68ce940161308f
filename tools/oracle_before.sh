#!/bin/sh
# oracle_before.sh - the baseline's error against the same truth as
# make oracle-check (make oracle-before).
#
#   tools/oracle_before.sh            BASELINE (default db85401)
#
# Renders every scene make oracle-check measures with the baseline's
# zalpha (the one make bench builds in build/bench-baseline/SHA/; built
# here the same way when missing), compares each with the truth
# oracle-check cached in .cache/oracle/ (run make oracle-check first), and
# writes docs/truth_before.md (one row per scene and light: the baseline's
# figures next to this tree's from docs/truth.md) and the baseline's error
# maps as docs/truth/before/NAME.png, in the layout of docs/truth/NAME.png.
set -eu
baseline=${BASELINE:-db85401}
die() { echo "oracle-before: $*" >&2; exit 1; }
sha=$(git rev-parse --verify --quiet "$baseline^{commit}") || die "BASELINE=$baseline is not a commit"
old=build/bench-baseline/$sha/build/zalpha
if [ ! -x "$old" ]; then
    BENCH_SCENES=scenes/testbed.scn BENCH_RUNS=1 CALLGRIND_SCENE= tools/bench.sh build/zalpha >/dev/null ||
        die "could not build $baseline (tools/bench.sh)"
fi
[ -f docs/truth.md ] || die "no docs/truth.md (make oracle-check first)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
mkdir -p docs/truth/before

# now SCENE LIGHT: this tree's facing | penumbra | off | acne from docs/truth.md.
now() {
    awk -F'|' -v s="$1" -v l="$2" '
        { gsub(/ /, "", $2); gsub(/ /, "", $3) }
        $2 != "" { cur = $2 }
        cur == s && $3 == l { printf "%s | %s | %s | %s", $4, $5, $6, $7; exit }' docs/truth.md
}

{
    echo "# The baseline ($baseline) against the same truth"
    echo
    echo "Written by tools/oracle_before.sh (make oracle-before); the columns as in docs/truth.md."
    echo
    echo "| scene | light | $baseline facing | $baseline penumbra | $baseline off (% facing) | $baseline acne | now facing | now penumbra | now off | now acne |"
    echo "|---|---|---|---|---|---|---|---|---|---|"
    for f in scenes/*.scn tests/oracle_scenes/*.scn; do
        name=$(basename "$f" .scn)
        truth=$(ls .cache/oracle/"$name"-*.exr 2>/dev/null | head -n 1)
        [ -n "$truth" ] || die "no cached truth for $name (make oracle-check first)"
        "$old" render "$f" -o "$tmp/$name.exr" --quiet >"$tmp/$name.log" 2>&1 ||
            { cat "$tmp/$name.log" >&2; die "$baseline cannot render $f"; }
        first=$(awk '$1 == "light" { print $2; exit }' "$f")
        build/zalpha compare "$truth" "$tmp/$name.exr" --map "docs/truth/before/$name.png" --map-light "$first" \
            >"$tmp/$name.cmp" || die "zalpha compare failed on $name"
        tr ' ' '\n' <"$tmp/$name.cmp" | awk -v s="$name" '
            /^light=/ { l = substr($0, 7) }
            /^facing_rmse=/ { f[l] = substr($0, 13) }
            /^penumbra_rmse=/ { p[l] = substr($0, 15) }
            /^penumbra_n=/ { pn[l] = substr($0, 12) }
            /^off=/ { o[l] = substr($0, 5) }
            /^off_pct=/ { op[l] = substr($0, 9) }
            /^acne=/ { a[l] = substr($0, 6); order[++n] = l }
            END { for (i = 1; i <= n; i++) { l = order[i]
                printf "%s %s %s %s (%s) %s (%s %%) %s\n", s, l, f[l], p[l], pn[l], o[l], op[l], a[l] } }' |
            while read -r s l fa pe pn of op pc ac; do
                printf '| %s | %s | %s | %s %s | %s %s %s | %s | %s |\n' "$s" "$l" "$fa" "$pe" "$pn" "$of" "$op" "$pc" "$ac" "$(now "$s" "$l")"
            done
    done
} >"$tmp/truth_before.md"
mv "$tmp/truth_before.md" docs/truth_before.md
echo "oracle-before: wrote docs/truth_before.md and docs/truth/before/"
