# mk/board.mk - the emulated arm64 board that runs zalpha-fb, included by
# the Makefile after its variables.
#
#   make board-test    zalpha-fb under qemu-system-aarch64 (Debian's arm64
#                      kernel, busybox, virtio-gpu framebuffer, PL061 GPIO):
#                      missing GPIO line / chip refused, the wire-frame screen
#                      and a paint equal to the host's PNGs pixel for pixel,
#                      progress (and the bar mid-paint), console mode kept,
#                      clean exit (tools/board/board_test.sh; B relative or
#                      absolute)
#   make board-demo    boots, paints scenes/testbed.scn, leaves the screen in
#                      out/board-demo.png
#   make board-bench   the board's paint time, this tree against BASELINE
#                      (default db85401), testbed and soft_panel
#                      (tools/board_bench.sh)
#   make board-fetch   only downloads the kernel and busybox into .cache/board
#
# The host-side tools (screen_check, qmon) and the guest's console check
# (kdmode, static aarch64) are built into $(B)/board/.

za_board_saved_goal := $(.DEFAULT_GOAL)

BOARD_DIR   := $(B)/board
BOARD_CROSS := aarch64-linux-gnu-
BOARD_TOOLS := $(BOARD_DIR)/screen_check $(BOARD_DIR)/qmon $(BOARD_DIR)/kdmode

.PHONY: board-test board-demo board-fetch board-bench

$(BOARD_DIR)/screen_check: tools/board/screen_check.c
	@mkdir -p $(@D)
	$(CC) $(HOST_CFLAGS) $< -o $@ $(LDLIBS_PNG)

$(BOARD_DIR)/qmon: tools/board/qmon.c
	@mkdir -p $(@D)
	$(CC) $(HOST_CFLAGS) $< -o $@

$(BOARD_DIR)/kdmode: tools/board/kdmode.c
	@mkdir -p $(@D)
	$(BOARD_CROSS)gcc $(HOST_CFLAGS) -static $< -o $@

board-test: setup $(BOARD_TOOLS)
	@MAKE="$(MAKE)" B="$(B)" tools/board/board_test.sh

board-demo: setup $(BOARD_TOOLS)
	@MAKE="$(MAKE)" B="$(B)" tools/board/board_test.sh --demo out/board-demo.png

board-bench: setup $(BOARD_TOOLS)
	@tools/board_bench.sh

board-fetch:
	@tools/board/fetch.sh

.DEFAULT_GOAL := $(za_board_saved_goal)
