#!/bin/bash
# board_test.sh - zalpha-fb on an emulated arm64 board (make board-test).
#
#   tools/board/board_test.sh              the test
#   tools/board/board_test.sh --demo OUT   boot, paint scenes/testbed.scn, leave
#                                          the screen as OUT (PNG), no checks
#
# Builds the static aarch64 zalpha-fb (make target CROSS_COMPILE=aarch64-
# linux-gnu-) and the host zalpha, fetches Debian's arm64 kernel and busybox
# (tools/board/fetch.sh), makes an initramfs (tools/board/mkinitramfs.sh,
# /init = tools/board/init.sh) and boots qemu-system-aarch64's "virt" board
# with a virtio-gpu framebuffer (1280x800 XRGB8888).  The serial console goes
# through two FIFOs (the log is read from one, the host writes commands to
# the guest's /init into the other); the monitor is on a unix socket, driven
# by tools/board/qmon (screendump, system_powerdown = the GPIO paint button).
# The test then checks, with tools/board/screen_check:
#   0. before the real run /init runs zalpha-fb with a GPIO line the PL061
#      does not have (--gpio paint=8) and with a missing chip (--gpio
#      chip=gpiochip5): each exits 1 with "no such line" / "no such GPIO
#      chip", and the console's KD mode stays as it was
#   1. "zalpha-fb: mode wire" -> the whole screen equals, pixel for pixel,
#      the host's `zalpha wire SCENE --screen W H --preview` PNG (the same
#      core code draws zalpha-fb's wire screen, and zalpha-fb clears the
#      rest of the screen); else the count, the first differing pixel and
#      the rows, with the presence check (screen_check wire) as a diagnostic
#   2. press -> "zalpha-fb: paint done" -> the window equals, pixel for
#      pixel, the host's `zalpha render --preview` PNG of the same scene;
#      another press -> "mode wire" again, the same check as in 1
#   3. the paint done line's progress=N has N >= 8; and from "mode paint" to
#      "paint done" the screen is dumped every 0.2 s: a dump taken before
#      the image arrived must show the progress bar (screen_check bar: done
#      224,224,224 from the left, the rest 56,56,56); whether one was caught
#      is reported, a paint too quick to catch does not fail
#   4. "stop" to /init -> zalpha-fb exits on SIGTERM: "zalpha-fb: exit 0",
#      "console restored", rc 0, /dev/tty0's KD mode after the run equal to
#      the mode before it (and text), the painted image gone from the screen
#      and a line /init wrote to /dev/tty0 drawn by fbcon; QEMU powers off by
#      itself within a bound
# Every wait is bounded; QEMU (and the log reader) are killed by PID on
# every way out.  The run's files stay in $B/board/run/ (serial.log,
# screendumps as .ppm and .png, qemu.log, the reference PNGs).
#
# Environment:
#   BOARD_ZALPHA_FB=PATH   use this static aarch64 binary, do not build it
#   BOARD_SCENE=PATH       scene (default scenes/testbed.scn)
#   BOARD_CONF=PATH        board config (targets/fbdev/boards/qemu-virt.conf)
#   BOARD_REF=PATH         reference PNG of the window instead of the host's
#                          render of the scene (for stand-in programs)
#   BOARD_WIRE_REF=PATH    reference PNG of the whole wire-frame screen
#                          instead of the host's `zalpha wire`
#   BOARD_PAINT_TIMEOUT=S  bound on the paint (default 600)
#   MAKE                   make to call (set by make)
set -u
cd "$(dirname "$0")/../.."
root=$(pwd)

demo=
if [ "${1:-}" = --demo ]; then
    [ -n "${2:-}" ] || { echo "usage: board_test.sh [--demo OUT.png]" >&2; exit 2; }
    demo=$2
fi
MAKE=${MAKE:-make}
B=${B:-build}
# B as given (relative to the tree, or absolute) for make; our own paths
# absolute, whatever B is.
case $B in
/*) babs=$B ;;
*) babs=$root/$B ;;
esac
tools=$babs/board
run=$babs/board/run
screen_w=1280 screen_h=800
scene=${BOARD_SCENE:-scenes/testbed.scn}
conf=${BOARD_CONF:-targets/fbdev/boards/qemu-virt.conf}
paint_timeout=${BOARD_PAINT_TIMEOUT:-600}
cross=aarch64-linux-gnu
who=board-test
[ -z "$demo" ] || who=board-demo

say() { echo "$who: $*"; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

qpid= rpid= tmp= booted=
cleanup() {
    if [ -n "$qpid" ] && kill -0 "$qpid" 2>/dev/null; then
        kill "$qpid" 2>/dev/null
        for _ in 1 2 3 4 5 6 7 8 9 10; do kill -0 "$qpid" 2>/dev/null || break; sleep 0.2; done
        kill -9 "$qpid" 2>/dev/null
    fi
    if [ -n "$rpid" ] && kill -0 "$rpid" 2>/dev/null; then kill "$rpid" 2>/dev/null; fi
    [ -z "$tmp" ] || rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

fail() {
    echo "$who: FAIL: $*" >&2
    if [ -n "$booted" ] && [ -f "$run/serial.log" ]; then
        echo "$who: last lines of $run/serial.log:" >&2
        tr -d '\r' <"$run/serial.log" | tail -n 25 | sed 's/^/    /' >&2
    fi
    [ ! -s "$run/qemu.log" ] || { echo "$who: $run/qemu.log:" >&2; sed 's/^/    /' "$run/qemu.log" >&2; }
    exit 1
}

# ------------------------------------------------------------------ build
t=$(now)
mkdir -p "$tools"
# One board at a time per B ($B/board/run is shared).  The download cache
# .cache/board is shared by every B: fetch.sh locks it, and we hold its lock
# shared from the fetch until QEMU has read the kernel (see below).
exec 8>"$tools/.lock"
flock -w 900 8 || fail "another board test has held $tools/.lock for 900 s"
for tool in qemu-system-aarch64 cpio gzip depmod; do
    command -v $tool >/dev/null 2>&1 || fail "'$tool' not found (run tools/setup.sh)"
done
if [ -n "${BOARD_ZALPHA_FB:-}" ]; then
    prog=$BOARD_ZALPHA_FB
    say "using $prog (BOARD_ZALPHA_FB)"
else
    prog=$B/$cross/zalpha-fb
    $MAKE --no-print-directory B="$B" target CROSS_COMPILE=$cross- >"$tools/make-target.log" 2>&1 ||
        { tail -n 30 "$tools/make-target.log" >&2; fail "make target CROSS_COMPILE=$cross- failed ($tools/make-target.log)"; }
fi
$MAKE --no-print-directory B="$B" "$B/zalpha" >"$tools/make-host.log" 2>&1 ||
    { tail -n 30 "$tools/make-host.log" >&2; fail "make $B/zalpha failed"; }
[ -x "$prog" ] || fail "$prog was not built"
file "$prog" 2>/dev/null | grep -q 'statically linked' || [ ! -x /usr/bin/file ] ||
    fail "$prog is not a static binary"
for f in "$scene" "$conf" "$tools/screen_check" "$tools/qmon" "$tools/kdmode"; do
    [ -f "$f" ] || fail "$f missing"
done
tools/board/fetch.sh || fail "tools/board/fetch.sh failed"
# Keep the cache as it is until the guest is up (a fetch elsewhere only
# rewrites an unfinished cache, and waits for this shared lock).
exec 6<.cache/board/.lock
flock -s -w 900 6 || fail "a fetch has held .cache/board/.lock for 900 s"
[ -f .cache/board/ready ] || fail ".cache/board is unfinished (removed by someone meanwhile?)"
. .cache/board/board.env

rm -rf "$run"
mkdir -p "$run"
tools/board/mkinitramfs.sh -o "$run/initrd.gz" -p "$prog" -s "$scene" -c "$conf" \
    -k "$tools/kdmode" || fail "mkinitramfs failed"
if [ -n "${BOARD_REF:-}" ]; then
    ref=$BOARD_REF
else
    ref=$run/ref.png
    "$B/zalpha" render "$scene" -o "$run/ref.exr" --preview "$ref" --quiet ||
        fail "$B/zalpha render $scene failed"
fi
if [ -n "${BOARD_WIRE_REF:-}" ]; then
    wire_ref=$BOARD_WIRE_REF
else
    wire_ref=$run/wire-ref.png
    "$B/zalpha" wire "$scene" --screen $screen_w $screen_h -o "$run/wire-ref.exr" \
        --preview "$wire_ref" >"$run/wire-ref.log" 2>&1 ||
        { cat "$run/wire-ref.log" >&2; fail "$B/zalpha wire $scene --screen $screen_w $screen_h failed"; }
fi
t_build=$(since "$t")
say "built and fetched in ${t_build}s (zalpha-fb $prog, kernel $KVER)"

# ------------------------------------------------------------------ boot
tmp=$(mktemp -d "${TMPDIR:-/tmp}/zalpha-board.XXXXXX")
mkfifo "$tmp/serial.in" "$tmp/serial.out"
mon=$tmp/mon.sock
log=$run/serial.log
: >"$log"
cat "$tmp/serial.out" >"$log" &
rpid=$!
t_boot0=$(now)
qemu-system-aarch64 -M virt -cpu cortex-a53 -m 512 -display none -no-reboot -nic none \
    -kernel "$KERNEL" -initrd "$run/initrd.gz" \
    -append "console=ttyAMA0 panic=-1 loglevel=4 logo.nologo vt.global_cursor_default=0 zboard_timeout=$((paint_timeout + 300))" \
    -global virtio-mmio.force-legacy=false -device virtio-gpu-device \
    -chardev pipe,id=ser0,path="$tmp/serial" -serial chardev:ser0 \
    -monitor unix:"$mon",server=on,wait=off \
    </dev/null >"$run/qemu.log" 2>&1 6<&- &
qpid=$!
booted=1
# The host's end of the guest's console input; opened read-write so that
# writing never blocks, whatever QEMU does.
exec 7<>"$tmp/serial.in"

# wait_line TEXT COUNT TIMEOUT_S: TEXT on the console at least COUNT times.
wait_line() {
    local end n
    end=$(awk -v a="$(now)" -v t="$3" 'BEGIN { printf "%.1f", a + t }')
    while :; do
        n=$(grep -c -F -- "$1" "$log")
        [ "$n" -ge "$2" ] && return 0
        grep -q -E 'Kernel panic|board: no /dev/fb0' "$log" && fail "the guest failed while waiting for '$1'"
        kill -0 "$qpid" 2>/dev/null || fail "QEMU ended while waiting for '$1'"
        awk -v e="$end" -v n="$(now)" 'BEGIN { exit !(n > e) }' &&
            fail "no '$1' (#$2) on the console within $3 s"
        sleep 0.1
    done
}
# The last line containing TEXT, without the CR.
line_of() { grep -F -- "$1" "$log" | tail -n 1 | tr -d '\r'; }
# mon_cmd COMMAND...: a monitor command whose normal reply is empty
# (screendump, system_powerdown); any reply is its error, shown.
mon_cmd() {
    local out
    out=$("$tools/qmon" -e "$mon" 30 "$@" 2>&1) || fail "monitor command '$*' failed: $out"
}
guest() { printf '%s\n' "$1" >&7; }
# shot NAME: a screendump once the screen is still (two equal dumps in a
# row; the fbdev emulation flushes mmap'd writes to the GPU a little later),
# as run/NAME.ppm and run/NAME.png.
shot() {
    local i
    sleep 0.3
    mon_cmd screendump "$run/$1.ppm"
    for i in 1 2 3 4 5 6 7 8 9 10; do
        sleep 0.3
        mon_cmd screendump "$run/$1.next.ppm"
        cmp -s "$run/$1.ppm" "$run/$1.next.ppm" && break
        mv "$run/$1.next.ppm" "$run/$1.ppm"
    done
    rm -f "$run/$1.next.ppm"
    "$tools/screen_check" png "$run/$1.ppm" "$run/$1.png" || fail "cannot convert $run/$1.ppm"
}
check() { "$tools/screen_check" "$@" || fail "screen_check $* failed (the dump is ${2%.ppm}.png)"; }
# check_wire NAME: the whole screen is the host's wire-frame screen.
check_wire() {
    "$tools/screen_check" equal "$run/$1.ppm" "$wire_ref" && return 0
    "$tools/screen_check" wire "$run/$1.ppm" >&2 # presence of lines and bars, a diagnostic
    fail "the wire-frame screen is not $wire_ref pixel for pixel (the dump is $run/$1.png)"
}

wait_line "board: fb0 ready" 1 60
t_boot=$(since "$t_boot0")
# QEMU has read the kernel and the initrd: the cache may change now.
exec 6<&-
say "boot: $(line_of 'board: fb0 ready') -- ${t_boot}s on the host"
size=$(line_of 'board: fb0 ready' | sed -n 's/.*) \([0-9]*\),\([0-9]*\) bpp.*/\1x\2/p')
[ -n "$demo" ] || [ "$size" = "${screen_w}x$screen_h" ] ||
    fail "the guest's framebuffer is '$size', the wire reference is ${screen_w}x$screen_h"

# ------------------------------------------------------ GPIO errors
t=$(now)
wait_line "board: gpio-error chip" 1 30
t_gpio=$(since "$t")
mode_start=$(line_of "board: console mode start=" | sed 's/.*start=//')
line_err=$(line_of "board: gpio-error line")
chip_err=$(line_of "board: gpio-error chip")
if [ -z "$demo" ]; then
    case $mode_start in text | graphics) ;; *) fail "kdmode on /dev/tty0 failed: '$mode_start'" ;; esac
    for e in "line|no such line|$line_err" "chip|no such GPIO chip|$chip_err"; do
        what=${e%%|*} rest=${e#*|}
        want=${rest%%|*} got=${rest#*|}
        # "board: gpio-error WHAT rc=N mode=M: MESSAGE"
        rc=$(echo "$got" | sed -n 's/^board: gpio-error [a-z]* rc=\([0-9]*\) mode=.*/\1/p')
        mode=$(echo "$got" | sed -n 's/^board: gpio-error [a-z]* rc=[0-9]* mode=\([^:]*\): .*/\1/p')
        [ "$rc" = 1 ] || fail "zalpha-fb with a missing GPIO $what did not exit 1: '$got'"
        case ${got#* mode=*: } in *"$want"*) ;; *) fail "zalpha-fb with a missing GPIO $what: no '$want' in '$got'" ;; esac
        [ "$mode" = "$mode_start" ] ||
            fail "the console's mode changed from $mode_start across the failing run: '$got'"
    done
    say "gpio errors: ${line_err#board: gpio-error }; ${chip_err#board: gpio-error }; console $mode_start throughout -- ${t_gpio}s"
fi

# ------------------------------------------------------------ wire frame
t=$(now)
wait_line "zalpha-fb: mode wire" 1 60
shot wire
[ -n "$demo" ] || check_wire wire
t_wire=$(since "$t")
if [ -n "$demo" ]; then say "wire frame: on screen in ${t_wire}s"; else say "wire frame: on screen and checked in ${t_wire}s"; fi

# ------------------------------------------------------------------ paint
t=$(now)
mon_cmd system_powerdown
wait_line "zalpha-fb: mode paint" 1 30
# Dumps while it paints, every 0.2 s until "paint done" (at most 40 of them,
# 3 MB each; the rest of the wait is wait_line's).
nmid=0
while [ -z "$demo" ] && [ $nmid -lt 40 ] && ! grep -q -F "zalpha-fb: paint done" "$log"; do
    grep -q -E 'Kernel panic' "$log" && fail "the guest failed while painting"
    kill -0 "$qpid" 2>/dev/null || fail "QEMU ended while painting"
    nmid=$((nmid + 1))
    mon_cmd screendump "$run/mid-$nmid.ppm"
    sleep 0.2
done
wait_line "zalpha-fb: paint done" 1 "$paint_timeout"
done_line=$(line_of "zalpha-fb: paint done")
t_paint=$(since "$t")
shot paint
if [ -n "$demo" ]; then
    mkdir -p "$(dirname "$demo")"
    cp "$run/paint.png" "$demo"
    say "paint: $done_line -- ${t_paint}s; the screen is in $demo"
else
    check equal "$run/paint.ppm" "$ref"
    progress=$(echo "$done_line" | sed -n 's/.*progress=\([0-9][0-9]*\).*/\1/p')
    [ -n "$progress" ] || fail "no progress=N in '$done_line'"
    [ "$progress" -ge 8 ] || fail "the progress bar was drawn $progress times (want >= 8): '$done_line'"
    say "paint: $done_line -- ${t_paint}s; the window equals $ref; progress $progress >= 8"

    # The dumps taken while it painted: those before the image was complete
    # hold the progress bar (while the lights and the paint run; zalpha-fb
    # clears it before the image streams in) or a part of the image.
    n_bar=0 n_part=0 n_done=0 n_none=0 fills= kept= kept_part=
    for i in $(seq 1 $nmid); do
        d=$run/mid-$i.ppm
        if "$tools/screen_check" equal "$d" "$ref" >/dev/null 2>&1; then
            n_done=$((n_done + 1))
            rm -f "$d"
            continue
        fi
        out=$("$tools/screen_check" bar "$d" 2>&1)
        case $? in
        0)
            n_bar=$((n_bar + 1))
            # done pixels: one figure, or MIN..MAX when the rows differ (a
            # dump in the middle of a redraw)
            fills="$fills $(echo "$out" | sed -n 's/.*done \([0-9]*\.\.[0-9]*\) of.*/\1/p' |
                            sed 's/^\([0-9]*\)\.\.\1$/\1/')"
            # keep the last one with the bar not full yet (else the first)
            if [ -z "$kept" ] || [ "${fills##*[ .]}" -lt 512 ]; then
                kept=$i
                mv "$d" "$run/mid.ppm"
            else
                rm -f "$d"
            fi
            ;;
        3)
            # no bar: the image streaming in (or the moment before the
            # first bar is drawn)
            if "$tools/screen_check" equal "$d" "$wire_ref" >/dev/null 2>&1; then
                n_none=$((n_none + 1))
            else
                n_part=$((n_part + 1))
                [ -n "$kept_part" ] || { kept_part=$i; mv "$d" "$run/mid-image.ppm"; }
            fi
            rm -f "$d"
            ;;
        *)
            "$tools/screen_check" png "$d" "$run/mid-bad.png" 2>/dev/null
            fail "the progress bar in the dump taken while painting (#$i of $nmid) is wrong ($run/mid-bad.png): $out"
            ;;
        esac
    done
    [ -z "$kept_part" ] || "$tools/screen_check" png "$run/mid-image.ppm" "$run/mid-image.png" ||
        fail "cannot convert $run/mid-image.ppm"
    if [ -n "$kept" ]; then
        "$tools/screen_check" png "$run/mid.ppm" "$run/mid.png" || fail "cannot convert $run/mid.ppm"
        say "mid-paint: $nmid dumps: $n_bar with the progress bar (done pixels:$fills of 512; dump #$kept is $run/mid.png), $n_part with the image arriving, $n_none still the wire frame, $n_done complete"
    else
        say "mid-paint: $nmid dumps, none with the progress bar ($n_part with the image arriving, $n_none still the wire frame, $n_done complete): the paint was too quick to catch"
    fi

    # Back to the wire frame.
    t=$(now)
    mon_cmd system_powerdown
    wait_line "zalpha-fb: mode wire" 2 30
    shot wire2
    check_wire wire2
    say "wire frame again after a press: checked in $(since "$t")s"
fi

# ------------------------------------------------------------------- exit
t=$(now)
guest stop
wait_line "board: zalpha-fb exited" 1 30
wait_line "board: halt" 1 30
exit_line=$(line_of "board: zalpha-fb exited")
if [ -z "$demo" ]; then
    grep -q -F "zalpha-fb: exit 0" "$log" || fail "no 'zalpha-fb: exit 0' after SIGTERM"
    grep -q -F "zalpha-fb: console restored" "$log" || fail "no 'zalpha-fb: console restored' after SIGTERM"
    echo "$exit_line" | grep -q 'rc=0 ' || fail "zalpha-fb did not exit with 0: '$exit_line'"
    mode_before=$(line_of "board: console mode before=" | sed 's/.*before=//')
    mode_after=$(line_of "board: console mode after=" | sed 's/.*after=//')
    [ -n "$mode_before" ] || fail "no 'board: console mode before=' from /init"
    [ "$mode_after" = "$mode_before" ] ||
        fail "/dev/tty0's mode after zalpha-fb is '$mode_after', before it was '$mode_before'"
    [ "$mode_after" = text ] || fail "/dev/tty0 is not in text mode: before and after '$mode_after'"
    shot after
    check differ "$run/after.ppm" "$ref"
    check text "$run/after.ppm"
fi
guest off
end=$(( $(date +%s) + 30 ))
while kill -0 "$qpid" 2>/dev/null && [ "$(date +%s)" -lt "$end" ]; do sleep 0.1; done
kill -0 "$qpid" 2>/dev/null && fail "QEMU did not power off within 30 s"
wait "$qpid"
qrc=$?
qpid=
[ "$qrc" = 0 ] || fail "QEMU exited with $qrc"
t_exit=$(since "$t")
say "exit: $exit_line, console mode before $(line_of 'board: console mode before=' | sed 's/.*before=//'), after $(line_of 'board: console mode after=' | sed 's/.*after=//'); powered off -- ${t_exit}s"

say "phases: build+fetch ${t_build}s, boot ${t_boot}s, gpio errors ${t_gpio}s, wire frame ${t_wire}s, paint ${t_paint}s, exit ${t_exit}s"
if [ -n "$demo" ]; then
    say "done: $demo"
else
    say "passed"
fi
