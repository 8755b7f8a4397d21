# mk/models.mk - robot models and the URDF generator.
#
# tests/integration/check_urdf2mdyn.sh compiles the output of tools/urdf2mdyn with the
# compiler and flags of the build variant under test; it reads them from
# $(BUILD)/urdf2mdyn.flags, rewritten on every `make test-build`.
#
#   make models-reference    regenerate tests/data/ with Pinocchio
#                            (pip install pin example-robot-data)

MODELS_FLAGS := $(BUILD)/urdf2mdyn.flags
EXTRA_TEST_DEPS += $(MODELS_FLAGS)
# The Makefile expands EXTRA_TEST_DEPS in test-build's prerequisites before
# it includes the fragments, so add the prerequisite directly as well.
test-build: $(MODELS_FLAGS)

.PHONY: models-flags-force models-reference
$(MODELS_FLAGS): models-flags-force $(LIB)
	@mkdir -p $(@D)
	@printf "MDYN_CC='%s'\nMDYN_CPPFLAGS='%s'\nMDYN_CFLAGS='%s'\nMDYN_LDFLAGS='%s'\nMDYN_LDLIBS='%s'\n" \
	  "$(CC)" "$(INC_CORE) $(CPPFLAGS_ALL)" "$(CFLAGS_ALL)" "$(LDFLAGS)" "$(LDLIBS_ALL)" > $@.tmp
	@mv $@.tmp $@

models-reference:
	python3 tools/gen_reference.py
