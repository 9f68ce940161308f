#!/bin/sh
# init.sh - /init of the emulated board (tools/board/mkinitramfs.sh puts it
# there).  Loads the framebuffer's modules, runs zalpha-fb on /dev/fb0 and
# stops it when the host says so on the serial console.
#
# Protocol on the serial console (the host is tools/board/board_test.sh):
#   guest: "board: fb0 ready ..."         /dev/fb0 is there, timings
#   guest: "board: console mode start=M"  KDGETMODE of /dev/tty0 (kdmode):
#                                          text, graphics (or an error)
#                                          (then a line of text goes to
#                                          /dev/tty0: zalpha-fb must clear it)
#   guest: "board: gpio-error line rc=N mode=M: MESSAGE"
#   guest: "board: gpio-error chip rc=N mode=M: MESSAGE"
#                                          zalpha-fb run with a line the
#                                          PL061 does not have (paint=8) and
#                                          with a chip that does not exist
#                                          (chip=gpiochip5): its exit status,
#                                          the console's mode after it, its
#                                          stderr on one line
#   guest: "board: console mode before=M" just before the real run
#   guest: "board: running zalpha-fb pid=N"
#   zalpha-fb's own stderr lines ("zalpha-fb: mode wire", ...)
#   host:  "stop"                          /init sends SIGTERM to zalpha-fb,
#                                          waits (bounded) for it to exit
#   guest: "board: zalpha-fb exited rc=N"  (or "... killed" after 10 s)
#   guest: "board: console mode after=M"   kdmode again; then a line of text
#                                          goes to /dev/tty0
#   guest: "board: halt"                   the host may screendump now
#   host:  "off"                           (or 60 s pass) -> poweroff -f
# (other lines from the host are answered "board: ignored '...'").
# Every wait is bounded; zboard_timeout=S on the kernel command line (an
# environment variable here) bounds the wait for "stop" (default 600 s).
PATH=/bin:/sbin
export PATH
/bin/busybox mkdir -p /proc /sys /dev /tmp
/bin/busybox mount -t devtmpfs devtmpfs /dev
exec </dev/console >/dev/console 2>&1
/bin/busybox --install -s /bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t tmpfs tmpfs /tmp
stty -echo 2>/dev/null

up() { cut -d' ' -f1 /proc/uptime; }
# The host's commands: a reader in the background takes the console's lines
# with a plain blocking read (busybox's read -t drops a line that arrives as
# its time runs out) and leaves the last command in /tmp/board.cmd.
reader() {
    while read -r line; do
        case $line in
        stop | off) echo "$line" >/tmp/board.cmd ;;
        '') ;;
        *) echo "board: ignored '$line'" ;;
        esac
    done
}
# wait_cmd CMD SECONDS: 0 once the host said CMD, 1 after SECONDS.
wait_cmd() {
    n=0
    while [ $n -lt $(($2 * 10)) ]; do
        [ "$(cat /tmp/board.cmd 2>/dev/null)" = "$1" ] && return 0
        usleep 100000
        n=$((n + 1))
    done
    return 1
}
halt() {
    echo "board: halt"
    wait_cmd off 60 || echo "board: no 'off' within 60 s"
    echo "board: poweroff at $(up)s"
    poweroff -f
    sleep 10
}
t_init=$(up)
echo "board: init at ${t_init}s"
reader </dev/console &

for m in $(cat /etc/zalpha/modules); do
    modprobe "$m" || echo "board: modprobe $m failed"
done
t_mod=$(up)
i=0
while [ ! -c /dev/fb0 ] && [ $i -lt 100 ]; do
    usleep 100000
    i=$((i + 1))
done
if [ ! -c /dev/fb0 ]; then
    echo "board: no /dev/fb0 after 10 s"
    halt
fi
echo "board: fb0 ready at $(up)s (init ${t_init}s, modules loaded ${t_mod}s) $(cat /sys/class/graphics/fb0/virtual_size 2>/dev/null) bpp $(cat /sys/class/graphics/fb0/bits_per_pixel 2>/dev/null)"

# The console's KD mode: text, graphics, or the reason there is none.
kd() {
    if [ -x /bin/kdmode ]; then
        kdmode /dev/tty0 2>&1 | tr '\n' ' ' | sed 's/ *$//'
    else
        echo "unknown (no /bin/kdmode)"
    fi
}
# Alive (and not a zombie waiting to be reaped)?
alive() {
    [ -r /proc/$pid/stat ] || return 1
    s=$(cut -d' ' -f3 /proc/$pid/stat 2>/dev/null)
    [ -n "$s" ] && [ "$s" != Z ]
}

# gone_within TENTHS: wait until $pid has ended, at most TENTHS x 0.1 s;
# fails when it still runs.
gone_within() {
    i=0
    while alive && [ $i -lt "$1" ]; do
        usleep 100000
        i=$((i + 1))
    done
    ! alive
}

echo "board: console mode start=$(kd)"
# Something on the screen before zalpha-fb: it must clear it (the host
# compares the whole screen with the wire frame).
echo "zalpha board: starting zalpha-fb" >/dev/tty0

# gpio_error NAME ARG...: zalpha-fb with a GPIO set-up that must fail; it
# should exit 1 at once with a one-line message.  Bounded: killed (SIGTERM,
# then SIGKILL) when it still runs after 10 s.
gpio_error() {
    name=$1
    shift
    zalpha-fb --fb /dev/fb0 --tty /dev/tty0 --gpio-config /etc/zalpha/qemu-virt.conf \
        "$@" /scene.scn </dev/null >/tmp/gpio-error.out 2>&1 &
    pid=$!
    if ! gone_within 100; then
        echo "board: gpio-error $name: zalpha-fb still running after 10 s: killed"
        kill -TERM $pid
        usleep 500000
        alive && kill -KILL $pid
    fi
    wait $pid
    rc=$?
    echo "board: gpio-error $name rc=$rc mode=$(kd): $(tr '\n' ' ' </tmp/gpio-error.out | sed 's/ *$//')"
}
gpio_error line --gpio paint=8
gpio_error chip --gpio chip=gpiochip5

echo "board: console mode before=$(kd)"
zalpha-fb --fb /dev/fb0 --tty /dev/tty0 --gpio-config /etc/zalpha/qemu-virt.conf \
    --save-dir /tmp /scene.scn </dev/null &
pid=$!
echo "board: running zalpha-fb pid=$pid"

limit=$((${zboard_timeout:-600} * 10))
n=0
stopped=
while alive; do
    if [ "$(cat /tmp/board.cmd 2>/dev/null)" = stop ]; then
        stopped=1
        break
    fi
    if [ $n -ge $limit ]; then
        echo "board: no 'stop' within $((limit / 10)) s"
        break
    fi
    usleep 100000
    n=$((n + 1))
done

if alive; then
    echo "board: stopping zalpha-fb (SIGTERM) at $(up)s"
    kill -TERM $pid
    if ! gone_within 100; then
        echo "board: zalpha-fb still running 10 s after SIGTERM: killed"
        kill -KILL $pid
    fi
else
    [ -n "$stopped" ] || echo "board: zalpha-fb ended by itself"
fi
wait $pid
echo "board: zalpha-fb exited rc=$? at $(up)s"

echo "board: console mode after=$(kd)"
# A line on the screen's console, at the top of a cleared console (fbcon
# redraws its old text when the mode goes back to text; the host looks for
# this line in the top rows): fbcon draws it only in text mode.  Then give
# fbcon a moment before the host looks.
printf '\033[H\033[2Jzalpha board: zalpha-fb has exited, this is the text console\n' >/dev/tty0
sleep 1
halt
