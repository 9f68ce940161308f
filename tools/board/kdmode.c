/* kdmode.c - the guest's console check: prints the KD mode of a virtual
 * console ("text" or "graphics") and exits 0 for text, 1 for graphics, 2 on
 * error.  Busybox has no KDGETMODE; /init runs this after zalpha-fb exits.
 *
 *   kdmode [TTY]        (TTY defaults to /dev/tty0)
 *
 * Built static for the board (mk/board.mk).
 */
#include <fcntl.h>
#include <linux/kd.h>
#include <stdio.h>
#include <sys/ioctl.h>
#include <unistd.h>

int main(int argc, char **argv)
{
    const char *tty = argc > 1 ? argv[1] : "/dev/tty0";
    int fd = open(tty, O_RDONLY | O_NOCTTY), mode = -1;
    if (fd < 0 || ioctl(fd, KDGETMODE, &mode) != 0) {
        perror(tty);
        return 2;
    }
    close(fd);
    printf("%s\n", mode == KD_TEXT ? "text" : mode == KD_GRAPHICS ? "graphics" : "unknown");
    return mode == KD_TEXT ? 0 : 1;
}
