# zalpha - build, test, render, measure.
#   make            core library, host program, tests
#   make host-run   render every scenes/*.scn into out/NAME.exr (and out/NAME.png)
#   make test       unit tests, end-to-end EXR checks, no-FPU check, ASan+UBSan run
#   make bench      timing and instruction figures (see README)
#   make size       static footprint of the core's buffers

CC      ?= gcc
ifeq ($(origin CC),default)
CC      := gcc
endif
OPT     ?= -O2
WARN    := -Wall -Wextra -Werror -pedantic
CORE_CFLAGS := -std=c99 $(OPT) $(WARN) -Iinclude $(EXTRA_CFLAGS)
HOST_CFLAGS := -std=c99 $(OPT) $(WARN) -D_POSIX_C_SOURCE=200809L -Iinclude $(EXTRA_CFLAGS)
# OpenEXRCore's headers use an anonymous union: its users are built as C11.
C11_CFLAGS  := -std=c11 $(OPT) $(WARN) -D_POSIX_C_SOURCE=200809L -Iinclude $(EXTRA_CFLAGS)
LDLIBS_EXR  := -lOpenEXRCore-3_1
LDLIBS_PNG  := -lpng
LDLIBS_TEST := -lcmocka

B ?= build

CORE_SRC  := $(wildcard src/*.c)
CORE_OBJ  := $(CORE_SRC:src/%.c=$(B)/core/%.o)
CORE_LIB  := $(B)/libzalpha.a

# Shared by the host and the board programs (stdio, Linux).
COMMON_SRC := $(wildcard targets/common/*.c)
COMMON_OBJ := $(COMMON_SRC:targets/common/%.c=$(B)/common/%.o)

HOST_SRC  := $(wildcard targets/host/*.c)
HOST_OBJ  := $(HOST_SRC:targets/host/%.c=$(B)/host/%.o)
# Files built as C11 because they include <openexr.h>.
C11_HOST  := $(B)/host/exr_writer.o $(B)/host/exr_reader.o
# Host objects without main(), shared with the tests.
HOST_LIBOBJ := $(filter-out $(B)/host/main.o,$(HOST_OBJ)) $(COMMON_OBJ)

# The board program: framebuffer, GPIO buttons (libgpiod v1), keys.
FB_SRC    := $(wildcard targets/fbdev/*.c)
FB_OBJ    := $(FB_SRC:targets/fbdev/%.c=$(B)/fbdev/%.o)
FB_LIBOBJ := $(filter-out $(B)/fbdev/main.o,$(FB_OBJ)) $(COMMON_OBJ)
LDLIBS_GPIO := -lgpiod

TEST_SRC  := $(wildcard tests/test_*.c)
TEST_BIN  := $(TEST_SRC:tests/%.c=$(B)/tests/%)
TEST_SUPPORT := $(filter-out tests/test_%,$(wildcard tests/*.c))
TEST_SUPPORT_OBJ := $(TEST_SUPPORT:tests/%.c=$(B)/tests/%.o)

ZALPHA    := $(B)/zalpha
ZALPHA_FB := $(B)/zalpha-fb
SCENES    := $(wildcard scenes/*.scn)
OUTS      := $(SCENES:scenes/%.scn=out/%.exr)
include mk/cross.mk
include mk/board.mk

.PHONY: all setup host-run test unit e2e nofpu san bench size clean
.DELETE_ON_ERROR:
.SECONDARY:

all: $(CORE_LIB) $(ZALPHA) $(ZALPHA_FB) $(TEST_BIN)

setup:
	@tools/setup.sh

$(B)/core/%.o: src/%.c $(wildcard include/*.h src/*.h)
	@mkdir -p $(@D)
	$(CC) $(CORE_CFLAGS) -c $< -o $@

$(CORE_LIB): $(CORE_OBJ)
	@rm -f $@
	$(AR) rcs $@ $^

$(C11_HOST): $(B)/host/%.o: targets/host/%.c $(wildcard include/*.h targets/host/*.h)
	@mkdir -p $(@D)
	$(CC) $(C11_CFLAGS) -Itargets/common -c $< -o $@

$(B)/host/%.o: targets/host/%.c $(wildcard include/*.h targets/host/*.h targets/common/*.h)
	@mkdir -p $(@D)
	$(CC) $(HOST_CFLAGS) -Itargets/common -c $< -o $@

$(B)/common/%.o: targets/common/%.c $(wildcard include/*.h targets/common/*.h)
	@mkdir -p $(@D)
	$(CC) $(HOST_CFLAGS) -c $< -o $@

$(ZALPHA): $(HOST_OBJ) $(COMMON_OBJ) $(CORE_LIB)
	$(CC) $(OPT) $(EXTRA_CFLAGS) $^ -o $@ $(LDLIBS_EXR) $(LDLIBS_PNG) -lm

$(B)/fbdev/%.o: targets/fbdev/%.c $(wildcard include/*.h targets/fbdev/*.h targets/common/*.h)
	@mkdir -p $(@D)
	$(CC) $(HOST_CFLAGS) -Itargets/common -c $< -o $@

$(ZALPHA_FB): $(FB_OBJ) $(COMMON_OBJ) $(CORE_LIB)
	$(CC) $(OPT) $(EXTRA_CFLAGS) $^ -o $@ $(LDLIBS_GPIO)

$(B)/tests/%.o: tests/%.c $(wildcard include/*.h src/*.h tests/*.h targets/host/*.h)
	@mkdir -p $(@D)
	$(CC) $(C11_CFLAGS) -Isrc -Itargets/host -Itargets/fbdev -Itargets/common -c $< -o $@

# Tests of the board program link its objects instead of the host's.
$(B)/tests/test_fb_%: $(B)/tests/test_fb_%.o $(TEST_SUPPORT_OBJ) $(FB_LIBOBJ) $(CORE_LIB)
	$(CC) $(OPT) $(EXTRA_CFLAGS) $^ -o $@ $(LDLIBS_TEST) $(LDLIBS_GPIO) $(LDLIBS_PNG) -lm

$(B)/tests/test_%: $(B)/tests/test_%.o $(TEST_SUPPORT_OBJ) $(HOST_LIBOBJ) $(CORE_LIB)
	$(CC) $(OPT) $(EXTRA_CFLAGS) $^ -o $@ $(LDLIBS_TEST) $(LDLIBS_EXR) $(LDLIBS_PNG) -lm

host-run: setup $(ZALPHA)
	@mkdir -p out
	@for s in $(SCENES); do n=$$(basename $$s .scn); \
	  echo "render $$s -> out/$$n.exr"; \
	  $(ZALPHA) render $$s -o out/$$n.exr --preview out/$$n.png || exit 1; done

# The tests find the binary and the scenes through these variables.
unit: $(TEST_BIN) $(ZALPHA) $(ZALPHA_FB)
	@for t in $(TEST_BIN); do echo "== $$t"; ZALPHA_BIN=$(ZALPHA) ZALPHA_FB_BIN=$(ZALPHA_FB) $$t || exit 1; done

# The core must compile without the FPU (no float, no double) and without
# libc's heap or stdio.
nofpu:
	@tools/check_core.sh

san:
	$(MAKE) --no-print-directory B=build/san OPT="-O1 -g" \
	  EXTRA_CFLAGS="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" unit

test: setup
	$(MAKE) --no-print-directory all
	$(MAKE) --no-print-directory nofpu
	$(MAKE) --no-print-directory unit
	$(MAKE) --no-print-directory cross-test
	$(MAKE) --no-print-directory freestanding
	$(MAKE) --no-print-directory board-test
	$(MAKE) --no-print-directory san
	@echo "make test: all passed"

# BASELINE: the commit make bench compares with (built in build/bench-baseline/).
BASELINE ?= db85401
bench: setup $(ZALPHA)
	@BASELINE=$(BASELINE) tools/bench.sh $(ZALPHA)

size: $(CORE_LIB)
	@tools/size.sh $(CORE_LIB)

clean:
	rm -rf build out
