# mk/cross.mk - cross builds of the core and the board program, included by
# the Makefile after its variables.
#
#   make target CROSS_COMPILE=aarch64-linux-gnu-     (or arm-linux-gnueabihf-)
#       into $(B)/TRIPLET/: zalpha-fb (static), zalpha-raw, the core tests
#       (tests/CORE_TESTS), libzalpha.a
#   make cross-test     both Linux triplets: the core tests under qemu-user,
#                       then every scenes/*.scn rendered by zalpha-raw on each,
#                       and RAW_VARIANTS (other options), must give the host's
#                       bytes exactly
#   make freestanding   the core with no C library: arm-none-eabi (Cortex-M7)
#                       and riscv64-unknown-elf, linked with
#                       targets/freestanding/start.c into zalpha-bare.elf; the
#                       -linux.elf twins run under qemu-user and must checksum
#                       tiny.scn as the host does
#   make size           (extended) .text/.data/.bss of the core per architecture
#
# qemu is always called explicitly (no binfmt): QEMU_<triplet>.

# Rules below must not take the default goal from `all`.
za_saved_goal := $(.DEFAULT_GOAL)

# The core tests: cmocka tests that need nothing but libzalpha.a, cmocka and
# libm (no OpenEXR, libpng or host program).  Adding one is one word here;
# the slowest first (they run CROSS_JOBS at a time).  test_analytic is not
# one: its references are Newton solves in double, 200 s under qemu-arm,
# and what it renders is covered by the image identity below.
CORE_TESTS := test_subdivide test_fixed test_scene test_coverage test_pixel test_testbed
# Per triplet, the core tests that cannot be built there, and why (none at
# present: test_subdivide's exact references are its own 128-bit integers,
# not __int128, so it runs on 32-bit targets too), e.g.
#   CORE_TESTS_SKIP_arm-linux-gnueabihf := test_x

# The image identity check also renders these option variants
# (SCENE,OPTION...: zalpha-raw's options, one word each), on the cheaper
# scenes: armhf under qemu is some 25x slower than the host.  Every
# --shadow mode other than the default soft, --six-buffers and --bias const,
# over the three kinds of area light (rect, sphere, segment).
RAW_VARIANTS := scenes/soft_panel.scn,--shadow=fossum \
                scenes/soft_panel.scn,--shadow=reference=4 \
                scenes/testbed_soft.scn,--six-buffers \
                scenes/testbed.scn,--bias=const \
                scenes/soft_tube.scn,--shadow=hard

# Under qemu a 512x512 frame costs up to minutes (armhf ~20x the host), so
# every scene and variant is compared at CROSS_FRAME x CROSS_FRAME (the same
# view, zalpha-raw --size; the light buffers keep their full size) and
# CROSS_FULL at the scene's own 512x512; the core tests' large renders are
# CROSS_FRAME square too (ZA_TEST_FRAME, tests/test_subdivide.c).
comma := ,
CROSS_FRAME := 128
CROSS_FULL  := scenes/testbed_soft.scn
CROSS_IMAGES := $(addsuffix $(comma)--size=$(CROSS_FRAME)x$(CROSS_FRAME),$(SCENES) $(RAW_VARIANTS)) \
                $(CROSS_FULL)

CROSS_LINUX := aarch64-linux-gnu arm-linux-gnueabihf
CROSS_BARE  := arm-none-eabi riscv64-unknown-elf

# The triplet of CROSS_COMPILE (make target), e.g. aarch64-linux-gnu.
CROSS_TRIPLET := $(patsubst %-,%,$(CROSS_COMPILE))

QEMU_aarch64-linux-gnu   ?= qemu-aarch64 -L /usr/aarch64-linux-gnu
QEMU_arm-linux-gnueabihf ?= qemu-arm -L /usr/arm-linux-gnueabihf
QEMU_arm-none-eabi       ?= qemu-arm
QEMU_riscv64-unknown-elf ?= qemu-riscv64
BARE_FLAGS_arm-none-eabi       := -mcpu=cortex-m7 -mthumb -mfloat-abi=soft
BARE_FLAGS_riscv64-unknown-elf := -march=rv64imac -mabi=lp64 -mcmodel=medany
BARE_LDS_arm-none-eabi         := targets/freestanding/cortex-m7.ld
BARE_LDS_riscv64-unknown-elf   := targets/freestanding/riscv64.ld
# Names in `make size`.
SIZE_NAME_host                := host
SIZE_NAME_aarch64-linux-gnu   := aarch64
SIZE_NAME_arm-linux-gnueabihf := armhf
SIZE_NAME_arm-none-eabi       := cortex-m7
SIZE_NAME_riscv64-unknown-elf := riscv64

# No C library: gcc's own stddef.h / stdint.h, and a string.h that declares
# the mem* functions start.c defines.
BARE_CFLAGS := -ffreestanding -isystem targets/freestanding/include
CORE_HDR    := $(wildcard include/*.h src/*.h)
BARE_SCENE  := targets/freestanding/tiny.scn

RAW_HOST  := $(B)/zalpha-raw
CROSS_JOBS ?= $(JOBS)

.PHONY: target cross-test cross-build freestanding

# ------------------------------------------------------- Linux triplets
# $(1): triplet.  Compiler $(1)-gcc, output $(B)/$(1)/.
define za_linux_rules
$(B)/$(1)/core/%.o: src/%.c $(CORE_HDR)
	@mkdir -p $$(@D)
	$(1)-gcc $$(CORE_CFLAGS) -c $$< -o $$@

$(B)/$(1)/libzalpha.a: $(CORE_SRC:src/%.c=$(B)/$(1)/core/%.o)
	@rm -f $$@
	$(1)-ar rcs $$@ $$^

$(B)/$(1)/common/%.o: targets/common/%.c $(CORE_HDR) $(wildcard targets/common/*.h)
	@mkdir -p $$(@D)
	$(1)-gcc $$(HOST_CFLAGS) -c $$< -o $$@

$(B)/$(1)/fbdev/%.o: targets/fbdev/%.c $(CORE_HDR) $(wildcard targets/fbdev/*.h targets/common/*.h)
	@mkdir -p $$(@D)
	$(1)-gcc $$(HOST_CFLAGS) -Itargets/common -c $$< -o $$@

# One static file to copy to a board.
$(B)/$(1)/zalpha-fb: $(FB_SRC:targets/fbdev/%.c=$(B)/$(1)/fbdev/%.o) \
                     $(COMMON_SRC:targets/common/%.c=$(B)/$(1)/common/%.o) $(B)/$(1)/libzalpha.a
	$(1)-gcc $$(OPT) $$(EXTRA_CFLAGS) -static $$^ -o $$@ $$(LDLIBS_GPIO)

$(B)/$(1)/raw/%.o: targets/raw/%.c $(CORE_HDR) $(wildcard targets/common/*.h)
	@mkdir -p $$(@D)
	$(1)-gcc $$(HOST_CFLAGS) -Itargets/common -c $$< -o $$@

$(B)/$(1)/zalpha-raw: $(B)/$(1)/raw/zalpha_raw.o $(COMMON_SRC:targets/common/%.c=$(B)/$(1)/common/%.o) \
                      $(B)/$(1)/libzalpha.a
	$(1)-gcc $$(OPT) $$(EXTRA_CFLAGS) $$^ -o $$@

$(B)/$(1)/tests/%.o: tests/%.c $(CORE_HDR) $(wildcard tests/*.h)
	@mkdir -p $$(@D)
	$(1)-gcc $$(C11_CFLAGS) -Isrc -Itargets/host -Itargets/fbdev -Itargets/common -c $$< -o $$@

# tests/*.c helpers, as an archive: a core test pulls in only what it uses.
$(B)/$(1)/tests/libsupport.a: $(TEST_SUPPORT:tests/%.c=$(B)/$(1)/tests/%.o)
	@mkdir -p $$(@D)
	@rm -f $$@
	$(1)-ar rcs $$@ $$^

$(B)/$(1)/tests/test_%: $(B)/$(1)/tests/test_%.o $(B)/$(1)/tests/libsupport.a $(B)/$(1)/libzalpha.a
	$(1)-gcc $$(OPT) $$(EXTRA_CFLAGS) $$^ -o $$@ $$(LDLIBS_TEST) -lm

za-target-$(1): $(B)/$(1)/zalpha-fb $(B)/$(1)/zalpha-raw $$(CORE_TESTS_$(1):%=$(B)/$(1)/tests/%)
.PHONY: za-target-$(1)
endef

# ------------------------------------------------- freestanding triplets
define za_bare_rules
$(B)/$(1)/core/%.o: src/%.c $(CORE_HDR)
	@mkdir -p $$(@D)
	$(1)-gcc $$(CORE_CFLAGS) $(BARE_CFLAGS) $(BARE_FLAGS_$(1)) -c $$< -o $$@

$(B)/$(1)/libzalpha.a: $(CORE_SRC:src/%.c=$(B)/$(1)/core/%.o)
	@rm -f $$@
	$(1)-ar rcs $$@ $$^

$(B)/$(1)/start.o: targets/freestanding/start.c $(B)/freestanding/tiny_scene.inc $(CORE_HDR) \
                   $(wildcard targets/freestanding/include/*.h)
	@mkdir -p $$(@D)
	$(1)-gcc $$(CORE_CFLAGS) $(BARE_CFLAGS) $(BARE_FLAGS_$(1)) -fno-tree-loop-distribute-patterns \
	  -I$(B)/freestanding -c $$< -o $$@

$(B)/$(1)/exit_linux.o: targets/freestanding/exit_linux.c
	@mkdir -p $$(@D)
	$(1)-gcc $$(CORE_CFLAGS) $(BARE_CFLAGS) $(BARE_FLAGS_$(1)) -c $$< -o $$@

# No crt files, no libc: start.o, the core, libgcc's helpers.
$(B)/$(1)/zalpha-bare.elf: $(B)/$(1)/start.o $(B)/$(1)/libzalpha.a $(BARE_LDS_$(1))
	$(1)-gcc $(BARE_FLAGS_$(1)) -nostdlib -T $(BARE_LDS_$(1)) -Wl,-Map=$$@.map \
	  $(B)/$(1)/start.o $(B)/$(1)/libzalpha.a -lgcc -o $$@

$(B)/$(1)/zalpha-bare-linux.elf: $(B)/$(1)/start.o $(B)/$(1)/exit_linux.o $(B)/$(1)/libzalpha.a \
                                 $(BARE_LDS_$(1))
	$(1)-gcc $(BARE_FLAGS_$(1)) -nostdlib -T $(BARE_LDS_$(1)) \
	  $(B)/$(1)/start.o $(B)/$(1)/exit_linux.o $(B)/$(1)/libzalpha.a -lgcc -o $$@
endef

$(foreach t,$(CROSS_LINUX) $(CROSS_TRIPLET),\
  $(eval CORE_TESTS_$(t) = $$(filter-out $$(CORE_TESTS_SKIP_$(t)),$$(CORE_TESTS))))
$(foreach t,$(sort $(CROSS_LINUX) $(filter-out $(CROSS_BARE),$(CROSS_TRIPLET))),\
  $(eval $(call za_linux_rules,$(t))))
$(foreach t,$(CROSS_BARE),$(eval $(call za_bare_rules,$(t))))

# tiny.scn as a C string literal, one line of the file per line.
$(B)/freestanding/tiny_scene.inc: $(BARE_SCENE)
	@mkdir -p $(@D)
	sed -e 's/\\/\\\\/g' -e 's/"/\\"/g' -e 's/.*/"&\\n"/' $< >$@

$(B)/raw/%.o: targets/raw/%.c $(CORE_HDR) $(wildcard targets/common/*.h)
	@mkdir -p $(@D)
	$(CC) $(HOST_CFLAGS) -Itargets/common -c $< -o $@

$(RAW_HOST): $(B)/raw/zalpha_raw.o $(COMMON_OBJ) $(CORE_LIB)
	$(CC) $(OPT) $(EXTRA_CFLAGS) $^ -o $@

$(B)/freestanding/tiny.raw: $(RAW_HOST) $(BARE_SCENE)
	$(RAW_HOST) $(BARE_SCENE) $@

# ----------------------------------------------------------- the goals
target:
ifeq ($(CROSS_TRIPLET),)
	@echo "make target: say which compiler, e.g. make target CROSS_COMPILE=aarch64-linux-gnu-" >&2
	@exit 2
else ifneq ($(filter $(CROSS_TRIPLET),$(CROSS_BARE)),)
	@echo "make target: $(CROSS_TRIPLET) has no C library: make freestanding" >&2
	@exit 2
else
	@tools/setup.sh
	$(MAKE) --no-print-directory za-target-$(CROSS_TRIPLET)
endif

cross-build: $(foreach t,$(CROSS_LINUX),za-target-$(t)) $(RAW_HOST)

cross-test:
	@tools/setup.sh
	$(MAKE) --no-print-directory -j$(CROSS_JOBS) cross-build
	@$(foreach t,$(CROSS_LINUX),$(if $(CORE_TESTS_SKIP_$(t)),echo "cross-test: $(t): \
	  not built there: $(CORE_TESTS_SKIP_$(t)) (see mk/cross.mk)" &&) ZA_TEST_FRAME=$(CROSS_FRAME) \
	  tools/cross_unit.sh -j $(CROSS_JOBS) $(t) "$(QEMU_$(t))" $(CORE_TESTS_$(t):%=$(B)/$(t)/tests/%) &&) true
	@tools/cross_raw.sh -j $(CROSS_JOBS) -o $(B)/raw-check $(RAW_HOST) \
	  $(foreach t,$(CROSS_LINUX),$(t) "$(QEMU_$(t))" $(B)/$(t)/zalpha-raw) -- $(CROSS_IMAGES)

freestanding:
	@tools/setup.sh
	$(MAKE) --no-print-directory $(foreach t,$(CROSS_BARE),$(B)/$(t)/zalpha-bare.elf \
	  $(B)/$(t)/zalpha-bare-linux.elf) $(B)/freestanding/tiny.raw
	@tools/cross_bare.sh $(B)/freestanding/tiny.raw \
	  $(foreach t,$(CROSS_BARE),$(t) "$(QEMU_$(t))" $(B)/$(t)/zalpha-bare-linux.elf)

# make size: after the host's detailed listing (tools/size.sh), one table of
# the core's sections on every architecture, and the linked bare ELFs.
size: $(foreach t,$(CROSS_LINUX) $(CROSS_BARE),$(B)/$(t)/libzalpha.a) \
      $(foreach t,$(CROSS_BARE),$(B)/$(t)/zalpha-bare.elf)
size: export ZA_SIZE_SUMMARY := $(SIZE_NAME_host)::$(CORE_LIB) \
  $(foreach t,$(CROSS_LINUX),$(SIZE_NAME_$(t)):$(t)-:$(B)/$(t)/libzalpha.a) \
  $(foreach t,$(CROSS_BARE),$(SIZE_NAME_$(t)):$(t)-:$(B)/$(t)/libzalpha.a:$(B)/$(t)/zalpha-bare.elf)

.DEFAULT_GOAL := $(za_saved_goal)
