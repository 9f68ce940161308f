# zalpha - build, test, render, measure.
#   make            core library, host program, tests
#   make host-run   render every scenes/*.scn into out/NAME.exr (and out/NAME.png)
#   make check      the host unit tests alone, in parallel (the edit loop)
#   make test       unit tests, end-to-end EXR checks, no-FPU check, ASan+UBSan run
#   make bench      timing and instruction figures (see README)
#   make size       static footprint of the core's buffers
#   make install    PREFIX=/usr/local DESTDIR= (mk/install.mk); make uninstall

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
LDLIBS_EXR  := -lOpenEXRCore-3_1 -lisal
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
include mk/install.mk
include mk/mutants.mk
include mk/oracle.mk
include mk/fuzz.mk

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

# The host unit tests, JOBS at a time (default: one per core), the slowest
# first; each test's output goes to $(B)/tests/NAME.log and is printed when
# it fails.  The tests find the binaries and the scenes through ZALPHA_BIN,
# ZALPHA_FB_BIN and the working directory.
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
UNIT_SLOW := test_soft test_e2e test_bias
UNIT_RUN  := $(addprefix run-,$(filter $(TEST_BIN:$(B)/tests/%=%),$(UNIT_SLOW)) \
                              $(filter-out $(UNIT_SLOW),$(TEST_BIN:$(B)/tests/%=%)))
.PHONY: check $(UNIT_RUN)
unit: $(TEST_BIN) $(ZALPHA) $(ZALPHA_FB)
	@$(MAKE) --no-print-directory -j$(JOBS) $(UNIT_RUN)
	@echo "unit: $(words $(UNIT_RUN)) test programs passed ($(B))"
check: unit

$(UNIT_RUN): run-%: $(B)/tests/%
	@t0=$$(date +%s); if $(UNIT_ENV) ZALPHA_BIN=$(ZALPHA) ZALPHA_FB_BIN=$(ZALPHA_FB) $< >$(B)/tests/$*.log 2>&1; \
	then echo "== $< ok ($$(($$(date +%s) - t0)) s)"; \
	else echo "== $< FAILED ($$(($$(date +%s) - t0)) s):"; cat $(B)/tests/$*.log; exit 1; fi

# The core must compile without the FPU (no float, no double) and without
# libc's heap or stdio.
nofpu:
	@tools/check_core.sh

# Under the sanitizers the tests leave out their costliest comparisons with
# brute force or whole shipped frames, whose code their other tests run too
# (ZA_TEST_SKIP, tests/select.h): test_soft's accuracy scenes and lower
# layer (reference=256), test_budget's shipped scenes at 512x512.
SAN_SKIP := test_soft:test_accuracy_*,test_soft:test_lower_layer,test_budget:test_shipped_unaffected
SAN_MAKE = $(MAKE) --no-print-directory B=build/san OPT="-O2 -g" UNIT_ENV="ZA_TEST_SKIP='$(SAN_SKIP)'" \
  EXTRA_CFLAGS="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
san:
	$(SAN_MAKE) -j$(JOBS) all
	$(SAN_MAKE) unit

# make test: what several checks share is built first; then the checks run
# JOBS at a time, the longest first (each also runs its own jobs), the
# output of each kept together (--output-sync) and printed when it ends.
TEST_CHECKS := san cross-test oracle-check unit board-test install-test freestanding
test: setup
	$(MAKE) --no-print-directory -j$(JOBS) all $(BOARD_TOOLS) cross-build
	$(MAKE) --no-print-directory nofpu
	@t0=$$(date +%s); $(MAKE) --no-print-directory -j$(JOBS) --output-sync=recurse $(TEST_CHECKS) && \
	echo "make test: all passed ($(TEST_CHECKS): $$(($$(date +%s) - t0)) s)"

# BASELINE: the commit make bench compares with (built in build/bench-baseline/).
BASELINE ?= db85401
bench: setup $(ZALPHA)
	@BASELINE=$(BASELINE) tools/bench.sh $(ZALPHA)

size: $(CORE_LIB)
	@tools/size.sh $(CORE_LIB)

clean:
	rm -rf build out
