# mk/oracle.mk - zalpha-oracle, the ray-traced truth (issue 10), included by
# the Makefile after its variables.  Host only: Embree 3 (Debian 12's
# libembree-dev ships no embree3.pc, hence -lembree3 when pkg-config has
# none), double precision, pthreads.
#
#   make oracle        build/zalpha-oracle and its unit test
#   make oracle-check  every shipped scene and tests/oracle_scenes/*.scn by
#                      zalpha and by the oracle (cached in .cache/oracle/),
#                      compared (zalpha compare), the table in docs/truth.md,
#                      error maps in docs/truth/, limits tests/oracle_limits.txt
#   make oracle-before the baseline (BASELINE, default db85401) against the
#                      same cached truth: docs/truth_before.md, docs/truth/before/

za_oracle_saved_goal := $(.DEFAULT_GOAL)

ORACLE_SRC  := $(filter-out tools/oracle/test_%,$(wildcard tools/oracle/*.c))
ORACLE_OBJ  := $(ORACLE_SRC:tools/oracle/%.c=$(B)/oracle/%.o)
ORACLE_LIBOBJ := $(filter-out $(B)/oracle/main.o,$(ORACLE_OBJ))
ORACLE      := $(B)/zalpha-oracle
ORACLE_TEST := $(B)/oracle/test_oracle
LDLIBS_EMBREE := $(shell pkg-config --libs embree3 2>/dev/null || echo -lembree3)

.PHONY: oracle oracle-check oracle-before

$(B)/oracle/%.o: tools/oracle/%.c tools/oracle/oracle.h $(wildcard include/*.h targets/host/*.h targets/common/*.h)
	@mkdir -p $(@D)
	$(CC) $(HOST_CFLAGS) -Itargets/host -Itargets/common -c $< -o $@

$(ORACLE): $(ORACLE_OBJ) $(B)/host/exr_writer.o $(COMMON_OBJ) $(CORE_LIB)
	$(CC) $(OPT) $(EXTRA_CFLAGS) $^ -o $@ $(LDLIBS_EMBREE) $(LDLIBS_EXR) -lpthread -lm

$(ORACLE_TEST): $(B)/oracle/test_oracle.o $(ORACLE_LIBOBJ) $(CORE_LIB)
	$(CC) $(OPT) $(EXTRA_CFLAGS) $^ -o $@ $(LDLIBS_TEST) $(LDLIBS_EMBREE) -lpthread -lm

oracle: $(ORACLE) $(ORACLE_TEST)

oracle-check: setup $(ORACLE) $(ORACLE_TEST) $(ZALPHA)
	$(ORACLE_TEST)
	@ZALPHA=$(ZALPHA) ORACLE=$(ORACLE) tools/oracle_check.sh

oracle-before: $(ZALPHA)
	@tools/oracle_before.sh

.DEFAULT_GOAL := $(za_oracle_saved_goal)
