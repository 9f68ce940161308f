#!/bin/sh
# oracle_check.sh - every shipped scene and every oracle test scene rendered
# by zalpha and by zalpha-oracle, compared by `zalpha compare`, checked
# against tests/oracle_limits.txt (make oracle-check).
#
#   ZALPHA=build/zalpha ORACLE=build/zalpha-oracle tools/oracle_check.sh [--write-limits] [SCENE...]
#
# The oracle's images are cached in .cache/oracle/ under a hash of the
# scene file, the oracle's sources (not its tests) and its options (ORACLE_OPTS), so a
# rerun costs only zalpha's renders.  Writes docs/truth.md (the table) and
# docs/truth/NAME.png (vis error maps of each scene's first light: truth |
# zalpha | error x 4, red where zalpha is too bright).  Fails when a figure
# exceeds its limit, or a scene has no limits.  --write-limits rewrites the
# limits file from this run's figures plus a margin (RMSE and means x 1.15 +
# small constants, counts x 1.15 + 20; acne 0 and off_pct <= 0.05 stay 0 and
# 0.05, issue 12's targets): a regression guard, not a target.
set -eu
ZALPHA=${ZALPHA:-build/zalpha}
ORACLE=${ORACLE:-build/zalpha-oracle}
ORACLE_OPTS=${ORACLE_OPTS:-}
LIMITS=tests/oracle_limits.txt
CACHE=.cache/oracle
WORK=${B:-build}/oracle-check
write=0
if [ "${1:-}" = --write-limits ]; then write=1; shift; fi
if [ $# -eq 0 ]; then set -- scenes/*.scn tests/oracle_scenes/*.scn; fi
mkdir -p "$CACHE" "$WORK" docs/truth
src_hash=$(cat $(ls tools/oracle/*.c | grep -v /test_) tools/oracle/*.h targets/host/exr_writer.c | sha256sum | cut -c1-16)
results=$WORK/results.txt
: >"$results"
failed=0
now() { date +%s.%N; }

for scn in "$@"; do
    name=$(basename "$scn" .scn)
    key=$( (cat "$scn"; echo "$src_hash $ORACLE_OPTS") | sha256sum | cut -c1-16)
    truth=$CACHE/$name-$key.exr
    t0=$(now)
    if [ ! -f "$truth" ]; then
        # shellcheck disable=SC2086
        "$ORACLE" "$scn" -o "$truth" --quiet $ORACLE_OPTS
        echo "$(now) $t0" | awk '{printf "%.1f\n", $1 - $2}' >"$truth.s"
    fi
    ot=$(cat "$truth.s" 2>/dev/null || echo "?")
    t1=$(now)
    "$ZALPHA" render "$scn" -o "$WORK/$name.exr" --quiet
    zt=$(echo "$(now) $t1" | awk '{printf "%.1f", $1 - $2}')
    first=$(sed -n 's/^light \([A-Za-z0-9_]*\) .*/\1/p' "$scn" | head -n 1)
    limits=$(awk -v s="$name" '$1 == s { printf " --max %s=%s", $2, $3 }' "$LIMITS" 2>/dev/null || true)
    if [ -z "$limits" ] && [ $write = 0 ]; then
        echo "oracle-check: $name: no limits in $LIMITS" >&2
        failed=1
    fi
    set +e
    # shellcheck disable=SC2086
    out=$("$ZALPHA" compare "$truth" "$WORK/$name.exr" --map "docs/truth/$name.png" --map-light "$first" \
          $([ $write = 1 ] || echo "$limits"))
    rc=$?
    set -e
    echo "$out" | grep '^limit' >&2 || true
    if [ $rc -ne 0 ]; then
        echo "oracle-check: $name: FAILED (zalpha compare exit $rc)" >&2
        failed=1
    fi
    echo "$out" | sed -n "s/^/$name zalpha_s=$zt oracle_s=$ot /p" | grep -v ' limit ' >>"$results"
done

# The table: one row per light, the image's figures on its first row.
awk '
/ light=/ { n = split($0, f, " "); row = ""; for (i = 1; i <= n; i++) { split(f[i], kv, "="); v[kv[1]] = kv[2] }
            rows[++nr] = $1; light[nr] = v["light"]; fr[nr] = v["facing_rmse"]; pr[nr] = v["penumbra_rmse"];
            pn[nr] = v["penumbra_n"]; off[nr] = v["off"]; op[nr] = v["off_pct"]; acne[nr] = v["acne"];
            zs[nr] = v["zalpha_s"]; os[nr] = v["oracle_s"] }
/ image / { n = split($0, f, " "); for (i = 1; i <= n; i++) { split(f[i], kv, "="); img[$1, kv[1]] = kv[2] } }
END {
    print "| scene | light | RMSE facing | RMSE penumbra (pixels) | off by > 0.25 (% of facing) | acne | mean abs dA | Z p99 | mean abs dRGB | zalpha s | oracle s |"
    print "|---|---|---|---|---|---|---|---|---|---|---|"
    for (i = 1; i <= nr; i++) {
        s = rows[i]; first = (i == 1 || rows[i - 1] != s)
        printf "| %s | %s | %s | %s (%s) | %s (%s %%) | %s | %s | %s | %s | %s | %s |\n", first ? s : "", light[i], fr[i],
               pr[i], pn[i], off[i], op[i], acne[i], first ? img[s, "dA_mean"] : "", first ? img[s, "z_p99"] : "",
               first ? img[s, "dRGB_mean"] : "", first ? zs[i] : "", first ? os[i] : ""
    }
}' "$results" >"$WORK/table.md"

{
    echo "# How true is it: zalpha against zalpha-oracle"
    echo
    echo "Written by \`make oracle-check\` (tools/oracle_check.sh); see README \"How true is it\"."
    echo "Facing = truth A = 1 and N.L > 0.25; penumbra = truth A = 1 and truth vis in (0.02, 0.98);"
    echo "off = truth A = 1, N.L > 0, |vis error| > 0.25 (and in % of facing pixels); acne = truth A = 1, N.L > 0.1,"
    echo "truth vis >= 0.98, zalpha vis < 0.5; Z p99 in scene units where both A = 1."
    echo "Oracle: ${ORACLE_OPTS:-default options (16 eye rays, 256 light samples a pixel)}; its time is that of the run that filled .cache/oracle."
    echo
    cat "$WORK/table.md"
} >docs/truth.md
cat "$WORK/table.md"

if [ $write = 1 ]; then
    awk '
    / light=/ { n = split($0, f, " "); for (i = 1; i <= n; i++) { split(f[i], kv, "="); v[kv[1]] = kv[2] }
                printf "%s %s.facing_rmse %.4f\n", $1, v["light"], v["facing_rmse"] * 1.15 + 0.002
                printf "%s %s.penumbra_rmse %.4f\n", $1, v["light"], v["penumbra_rmse"] * 1.15 + 0.004
                printf "%s %s.off %d\n", $1, v["light"], v["off"] * 1.15 + 20
                if (v["off_pct"] <= 0.05) printf "%s %s.off_pct 0.05\n", $1, v["light"]
                printf "%s %s.acne %d\n", $1, v["light"], v["acne"] == 0 ? 0 : v["acne"] * 1.15 + 20 }
    / image / { n = split($0, f, " "); for (i = 1; i <= n; i++) { split(f[i], kv, "="); v[kv[1]] = kv[2] }
                printf "%s dA_mean %.6f\n", $1, v["dA_mean"] * 1.15 + 0.0001
                printf "%s z_p99 %.5f\n", $1, v["z_p99"] * 1.15 + 0.001
                printf "%s dRGB_mean %.6f\n", $1, v["dRGB_mean"] * 1.15 + 0.0005 }' "$results" >"$LIMITS.tmp"
    { echo "# tests/oracle_limits.txt - regression guards for make oracle-check: SCENE KEY MAX"
      echo "# (zalpha compare --max KEY=MAX), written by tools/oracle_check.sh --write-limits from"
      echo "# the figures measured then, plus a margin; not targets, but for off_pct 0.05 and acne 0"
      echo "# (issue 12's targets, kept where met)."
      cat "$LIMITS.tmp"; } >"$LIMITS"
    rm -f "$LIMITS.tmp"
    echo "oracle-check: wrote $LIMITS"
fi
if [ $failed -ne 0 ]; then
    echo "oracle-check: FAILED" >&2
    exit 1
fi
echo "oracle-check: all within limits"
