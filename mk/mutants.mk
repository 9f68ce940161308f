# mk/mutants.mk - make mutants: tools/mutants.sh applies each deliberate bug
# of tools/mutants/list.sh to a scratch copy of the tree, runs the tests
# listed for it and says caught / MISSED (not part of make test).

# Rules below must not take the default goal from `all`.
za_mutants_saved_goal := $(.DEFAULT_GOAL)

.PHONY: mutants
mutants:
	@MAKE="$(MAKE)" tools/mutants.sh

.DEFAULT_GOAL := $(za_mutants_saved_goal)
