# mk/fuzz.mk - libFuzzer harnesses (tests/fuzz/), included by the Makefile
# after its variables.
#
#   make fuzz          build the harnesses with clang-15, libFuzzer, ASan and
#                      UBSan into $(B)/fuzz/, then run each for FUZZ_S seconds
#                      (default 10; FUZZ_S=60 make fuzz for the README's
#                      figures): fails on any crash, leak or timeout, prints
#                      the executions per harness (tools/fuzz_run.sh)
#
# The harnesses are ordinary functions (tests/fuzz/fuzz.h); gcc also builds
# them into $(B)/tests/test_fuzz_regress, which make unit runs on their
# seeds and on every input that ever failed (tests/fuzz/seeds.txt).

za_fuzz_saved_goal := $(.DEFAULT_GOAL)

FUZZ_CC     ?= clang-15
FUZZ_S      ?= 10
FUZZ_SAN    := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g
# Coverage without comparison tracing: the dictionaries give the grammars'
# words, and tracing tripled the parser's cost for no more coverage
# (100 000 runs: cov 307 without, 308 with).
FUZZ_COV    := -fsanitize=fuzzer-no-link -fno-sanitize-coverage=trace-cmp
FUZZ_NAMES  := scene render board keys exr
# Light buffers of 32 x 32 instead of 512 x 512 and at most 4^6 leaves a
# patch a pass (not 4^12): a frame in well under a second (issue 9.4 is to
# bound the work for every build).
FUZZ_CORE   := -DZA_LIGHT_MAP_SIZE=32 -DZA_SUBDIV_MAX_DEPTH=6
FUZZ_OBJ    := $(patsubst tests/fuzz/%.c,$(B)/tests/fuzz/%.o, \
                 $(filter-out tests/fuzz/libfuzzer_entry.c,$(wildcard tests/fuzz/*.c)))
# What the harnesses reach beyond the core: input.c names the board's actions.
FUZZ_LINK   := $(FUZZ_OBJ) $(addprefix $(B)/fbdev/,board_config.o input.o gpio_buttons.o key_input.o) \
               $(B)/host/exr_reader.o $(COMMON_OBJ) $(TEST_SUPPORT_OBJ) $(CORE_LIB)
FUZZ_LDLIBS := $(LDLIBS_EXR) $(LDLIBS_GPIO) -lm

.PHONY: fuzz fuzz-build

FUZZ_FLAGS  := $(FUZZ_COV) $(FUZZ_SAN) $(FUZZ_CORE)

# Objects do not depend on flags: other flags than last time rebuild them all
# (the corpus stays).
fuzz: setup
	@mkdir -p $(B)/fuzz; if [ "$$(cat $(B)/fuzz/flags 2>/dev/null)" != "$(FUZZ_CC) $(FUZZ_FLAGS)" ]; then \
	  rm -rf $(B)/fuzz/core $(B)/fuzz/common $(B)/fuzz/host $(B)/fuzz/fbdev $(B)/fuzz/tests \
	    $(B)/fuzz/libfuzzer $(B)/fuzz/libzalpha.a $(B)/fuzz/fuzz_*; \
	  echo "$(FUZZ_CC) $(FUZZ_FLAGS)" >$(B)/fuzz/flags; fi
	$(MAKE) --no-print-directory B=$(B)/fuzz CC=$(FUZZ_CC) OPT=-O1 EXTRA_CFLAGS="$(FUZZ_FLAGS)" fuzz-build
	@FUZZ_S=$(FUZZ_S) tools/fuzz_run.sh $(B)/fuzz

# Run by make fuzz with B=$(B)/fuzz and clang: one libFuzzer binary per harness.
fuzz-build: $(FUZZ_NAMES:%=$(B)/fuzz_%)

$(B)/libfuzzer/%.o: tests/fuzz/libfuzzer_entry.c tests/fuzz/fuzz.h
	@mkdir -p $(@D)
	$(CC) $(C11_CFLAGS) -DFUZZ_FN=fuzz_$* -c $< -o $@

$(B)/fuzz_%: $(B)/libfuzzer/%.o $(FUZZ_LINK)
	$(CC) $(OPT) $(EXTRA_CFLAGS) -fsanitize=fuzzer $^ -o $@ $(FUZZ_LDLIBS)

$(FUZZ_OBJ) $(B)/tests/test_fuzz_regress.o: tests/fuzz/fuzz.h $(wildcard targets/fbdev/*.h targets/common/*.h)

$(B)/tests/test_fuzz_regress: $(B)/tests/test_fuzz_regress.o $(FUZZ_LINK)
	$(CC) $(OPT) $(EXTRA_CFLAGS) $^ -o $@ $(LDLIBS_TEST) $(LDLIBS_PNG) $(FUZZ_LDLIBS)

.DEFAULT_GOAL := $(za_fuzz_saved_goal)
