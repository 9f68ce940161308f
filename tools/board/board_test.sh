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
#   1. "zalpha-fb: mode wire" -> the wire frame: red and blue (anaglyph) line
#      pixels in the centred 512x512 window, the bars at x >= 960, black
#      elsewhere
#   2. press -> "zalpha-fb: paint done" -> the window equals, pixel for
#      pixel, the host's `zalpha render --preview` PNG of the same scene;
#      another press -> "mode wire" again, the same checks as in 1
#   3. the paint done line's progress=N has N >= 2
#   4. "stop" to /init -> zalpha-fb exits on SIGTERM: "zalpha-fb: exit 0",
#      "console restored", rc 0, /dev/tty0 in KD_TEXT, the painted image gone
#      from the screen and a line /init wrote to /dev/tty0 drawn by fbcon;
#      QEMU powers off by itself within a bound
# Every wait is bounded; QEMU (and the log reader) are killed by PID on
# every way out.  The run's files stay in build/board/run/ (serial.log,
# screendumps as .ppm and .png, qemu.log, the reference PNG).
#
# Environment:
#   BOARD_ZALPHA_FB=PATH   use this static aarch64 binary, do not build it
#   BOARD_SCENE=PATH       scene (default scenes/testbed.scn)
#   BOARD_CONF=PATH        board config (targets/fbdev/boards/qemu-virt.conf)
#   BOARD_REF=PATH         reference PNG of the window instead of the host's
#                          render of the scene (for stand-in programs)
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
tools=$B/board
run=$B/board/run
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
# One board at a time in this tree (build/board/run is shared).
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
    </dev/null >"$run/qemu.log" 2>&1 &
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
mon_cmd() { tools_out=$("$tools/qmon" "$mon" 30 "$@") || fail "monitor command '$*' failed"; }
guest() { printf '%s\n' "$1" >&7; }
# shot NAME: a screendump once the screen is still (two equal dumps in a
# row; the fbdev emulation flushes mmap'd writes to the GPU a little later),
# as run/NAME.ppm and run/NAME.png.
shot() {
    local i
    sleep 0.3
    mon_cmd screendump "$root/$run/$1.ppm"
    for i in 1 2 3 4 5 6 7 8 9 10; do
        sleep 0.3
        mon_cmd screendump "$root/$run/$1.next.ppm"
        cmp -s "$run/$1.ppm" "$run/$1.next.ppm" && break
        mv "$run/$1.next.ppm" "$run/$1.ppm"
    done
    rm -f "$run/$1.next.ppm"
    "$tools/screen_check" png "$run/$1.ppm" "$run/$1.png" || fail "cannot convert $run/$1.ppm"
}
check() { "$tools/screen_check" "$@" || fail "screen_check $* failed (the dump is ${2%.ppm}.png)"; }

wait_line "board: fb0 ready" 1 60
t_boot=$(since "$t_boot0")
say "boot: $(line_of 'board: fb0 ready') -- ${t_boot}s on the host"

# ------------------------------------------------------------ wire frame
t=$(now)
wait_line "zalpha-fb: mode wire" 1 60
shot wire
[ -n "$demo" ] || check wire "$run/wire.ppm"
t_wire=$(since "$t")
if [ -n "$demo" ]; then say "wire frame: on screen in ${t_wire}s"; else say "wire frame: on screen and checked in ${t_wire}s"; fi

# ------------------------------------------------------------------ paint
t=$(now)
mon_cmd system_powerdown
wait_line "zalpha-fb: mode paint" 1 30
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
    [ "$progress" -ge 2 ] || fail "the progress bar was drawn $progress times (want >= 2): '$done_line'"
    say "paint: $done_line -- ${t_paint}s; the window equals $ref; progress $progress >= 2"

    # Back to the wire frame.
    t=$(now)
    mon_cmd system_powerdown
    wait_line "zalpha-fb: mode wire" 2 30
    shot wire2
    check wire "$run/wire2.ppm"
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
    grep -q -F "board: console mode text" "$log" ||
        fail "/dev/tty0 is not back in text mode: '$(line_of 'board: console mode')'"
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
say "exit: $exit_line, $(line_of 'board: console mode'); powered off -- ${t_exit}s"

say "phases: build+fetch ${t_build}s, boot ${t_boot}s, wire frame ${t_wire}s, paint ${t_paint}s, exit ${t_exit}s"
if [ -n "$demo" ]; then
    say "done: $demo"
else
    say "passed"
fi
