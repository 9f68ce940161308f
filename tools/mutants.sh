#!/bin/sh
# tools/mutants.sh - do the tests catch the bugs that matter?  Each mutant
# of tools/mutants/list.sh (a sed script on one source file) is applied to
# a scratch copy of the tree (the files git tracks or would track, as they
# are in the working tree; the working tree itself is never written), the
# tests listed for it are built and run there, and it is `caught` when one
# of them fails (or runs past MUTANT_TIMEOUT seconds), `MISSED` when all
# pass.  First every listed test must pass on the unmutated copy.
#
#   tools/mutants.sh [-k] [NAME...]     (make mutants)
#     -k     keep the scratch copy (its path is printed)
#     NAME   only these mutants
#   MUTANTS_LIST=FILE another list; MUTANT_TIMEOUT=S per test run (300)
# Exit status: 0 when every mutant is caught, 1 when one is missed, 2 when
# the set-up fails (a mutant that changes nothing, a build that breaks, a
# test failing without any mutant).
set -eu

root=$(cd "$(dirname "$0")/.." && pwd)
keep=0
if [ "${1:-}" = -k ]; then
    keep=1
    shift
fi
timeout_s=${MUTANT_TIMEOUT:-300}
make=${MAKE:-make}

die() {
    echo "mutants: $*" >&2
    exit 2
}

# --- the list: NAME FILE SED TESTS DESC, one record each
names=
n=0
mutant() {
    [ $# -eq 5 ] || die "$list: mutant $1: want NAME FILE SED TESTS DESCRIPTION"
    n=$((n + 1))
    eval "m_name_$n=\$1 m_file_$n=\$2 m_sed_$n=\$3 m_tests_$n=\$4 m_desc_$n=\$5"
    names="$names $1"
}
list=${MUTANTS_LIST:-$root/tools/mutants/list.sh}
case $list in /*) ;; *) list=./$list ;; esac # `.` would search PATH
. "$list"

selected() { # is mutant $1 to run?
    [ -z "$want" ] && return 0
    for w in $want; do [ "$w" = "$1" ] && return 0; done
    return 1
}
want="$*"
for w in $want; do
    case " $names " in *" $w "*) ;; *) die "no mutant named $w (see tools/mutants/list.sh)" ;; esac
done

# --- the scratch copy
scratch=$(mktemp -d "${TMPDIR:-/tmp}/zalpha-mutants.XXXXXX")
cleanup() {
    if [ "$keep" = 1 ]; then echo "mutants: scratch copy kept in $scratch"; else rm -rf "$scratch"; fi
}
trap cleanup EXIT
trap 'exit 2' INT TERM
(cd "$root" && git ls-files -co --exclude-standard | while IFS= read -r f; do
    [ -f "$f" ] && printf '%s\n' "$f"
done) >"$scratch/.files"
tar -C "$root" -cf - -T "$scratch/.files" | tar -C "$scratch/" -xf -
tree="$scratch"
log="$scratch/.log"

filter_var() { # the cmocka name-filter variable of a test binary
    case $1 in
    test_analytic) echo ZA_ANALYTIC_ONLY ;;
    test_soft) echo ZA_SOFT_ONLY ;;
    *) return 1 ;;
    esac
}

binaries() { # the binaries of a TESTS list
    for t in $1; do printf ' build/tests/%s' "${t%%:*}"; done
}

build() { # $1: TESTS; a mutant may leave a variable or a function unused
    # shellcheck disable=SC2046
    nice "$make" -C "$tree" --no-print-directory -s B=build EXTRA_CFLAGS=-Wno-error $(binaries "$1") >"$log" 2>&1
}

# run one BINARY[:PATTERN]; 0 when it passes
run_test() {
    bin=${1%%:*}
    pat=
    case $1 in *:*) pat=${1#*:} ;; esac
    if [ -n "$pat" ]; then
        var=$(filter_var "$bin") || die "$bin has no name filter (tools/mutants.sh: filter_var)"
        (cd "$tree" && env "$var=$pat" timeout "$timeout_s" nice "build/tests/$bin") >"$log" 2>&1
    else
        (cd "$tree" && timeout "$timeout_s" nice "build/tests/$bin") >"$log" 2>&1
    fi
}

# --- every mutant applies, and the unmutated tests pass
all_tests=
i=0
while [ $i -lt $n ]; do
    i=$((i + 1))
    eval "name=\$m_name_$i file=\$m_file_$i sed_s=\$m_sed_$i tests=\$m_tests_$i"
    selected "$name" || continue
    [ -f "$tree/$file" ] || die "$name: no file $file"
    sed -e "$sed_s" "$tree/$file" >"$scratch/.mutated" || die "$name: sed failed"
    cmp -s "$tree/$file" "$scratch/.mutated" && die "$name: the sed script changes nothing in $file"
    all_tests="$all_tests $tests"
done
all_tests=$(printf '%s\n' $all_tests | sort -u | tr '\n' ' ')
echo "mutants: unmutated copy: building and running $all_tests"
build "$all_tests" || { cat "$log" >&2; die "the unmutated copy does not build"; }
for t in $all_tests; do
    run_test "$t" || { tail -n 30 "$log" >&2; die "$t fails without any mutant"; }
done

# --- the mutants
missed=0
caught=0
i=0
while [ $i -lt $n ]; do
    i=$((i + 1))
    eval "name=\$m_name_$i file=\$m_file_$i sed_s=\$m_sed_$i tests=\$m_tests_$i desc=\$m_desc_$i"
    selected "$name" || continue
    cp -p "$tree/$file" "$scratch/.orig"
    sed -e "$sed_s" "$scratch/.orig" >"$tree/$file"
    start=$(date +%s)
    if ! build "$tests"; then
        cat "$log" >&2
        cp "$scratch/.orig" "$tree/$file"
        die "$name: the mutated copy does not build"
    fi
    by=
    for t in $tests; do
        if ! run_test "$t"; then
            by=$t
            break
        fi
    done
    # the original back, with a new time so that make rebuilds from it
    cp "$scratch/.orig" "$tree/$file"
    touch "$tree/$file"
    secs=$(($(date +%s) - start))
    if [ -n "$by" ]; then
        caught=$((caught + 1))
        printf 'caught  %-24s by %-34s %3ds  %s\n' "$name" "$by" "$secs" "$desc"
        # the assertion that failed (cmocka's ERROR line), or the time-out
        why=$(grep -m1 -F '[  ERROR   ] ---' "$log" | sed 's/.*--- //') || true
        printf '        %s\n' "${why:-exit status not 0 (timeout after ${timeout_s}s, or a crash)}"
    else
        missed=$((missed + 1))
        printf 'MISSED  %-24s by none of %-26s %3ds  %s\n' "$name" "$tests" "$secs" "$desc"
    fi
done
echo "mutants: $caught caught, $missed missed"
[ "$missed" -eq 0 ]
