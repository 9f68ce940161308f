#!/bin/sh
# fuzz_run.sh DIR - run every harness of tests/fuzz/seeds.txt (built as
# DIR/fuzz_NAME by make fuzz) for FUZZ_S seconds each, one after the other.
#
# Each grows its corpus in DIR/corpus/NAME from the manifest's seed
# directories, with its dictionary, leak detection on and a time-out of
# FUZZ_TIMEOUT seconds (default 10) per input; a failing input is saved in
# DIR/artifacts/NAME/ and the whole log stays in DIR/log/NAME.log.  Prints
# the executions (libFuzzer's stat::number_of_executed_units) and the result
# per harness; exits 1 if any harness crashed, leaked or timed out.
set -u
dir=$1
secs=${FUZZ_S:-10}
tmo=${FUZZ_TIMEOUT:-10}
manifest=tests/fuzz/seeds.txt
failed=0
# clang-15's runtimes look for llvm-symbolizer beside clang, where Debian
# has none: name one, so that reports give file:line
if [ -z "${ASAN_SYMBOLIZER_PATH:-}" ]; then
    ASAN_SYMBOLIZER_PATH=$(command -v llvm-symbolizer-15 || command -v llvm-symbolizer || true)
    export ASAN_SYMBOLIZER_PATH
fi

printf '%-8s %12s %10s  %s\n' harness executions exec/s result
while read -r name dict seeds; do
    case $name in '' | \#*) continue ;; esac
    corpus=$dir/corpus/$name
    art=$dir/artifacts/$name
    log=$dir/log/$name.log
    rm -rf "$art" # a failure of an earlier run is in its log
    mkdir -p "$corpus" "$art" "$dir/log"
    dirs=
    for d in $seeds; do [ -d "$d" ] && dirs="$dirs $d"; done
    set --
    [ "$dict" != - ] && set -- "-dict=$dict"
    # shellcheck disable=SC2086  # $dirs: the list of seed directories
    nice -n 10 "$dir/fuzz_$name" -max_total_time="$secs" -timeout="$tmo" -detect_leaks=1 \
        -print_final_stats=1 -artifact_prefix="$art/" "$@" "$corpus" $dirs >"$log" 2>&1 </dev/null
    rc=$?
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
    # slow-unit-*: the slowest input so far, a note, not a failure
    found=$(find "$art" -type f ! -name 'slow-unit-*' | head -n 1)
    if [ $rc -ne 0 ] || [ -n "$found" ] || [ -z "$execs" ]; then
        result="FAILED (exit $rc${found:+, $found}; see $log)"
        failed=1
    else
        result=ok
    fi
    printf '%-8s %12s %10s  %s\n' "$name" "${execs:-?}" "${rate:-?}" "$result"
    if [ $failed -ne 0 ] && [ "$result" != ok ]; then
        grep -E '^(==[0-9]+==ERROR|SUMMARY|.*runtime error|.*property broken|ALARM)' "$log" | head -n 5
    fi
done <"$manifest"
[ $failed -eq 0 ] && echo "fuzz: every harness ran ${secs} s, no failure" && exit 0
echo "fuzz: failures above (inputs in $dir/artifacts/; add each to tests/fuzz/regress/NAME/)"
exit 1
