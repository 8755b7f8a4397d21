# mk/accuracy.mk - the float and fixed-point builds against the double build
# in one host program (tests/accuracy/accuracy.c): every bundled robot,
# 10,000 random states within limits, the issue-10 bounds.
#
#   make accuracy    builds the three libraries (each in its own variant
#                    directory) and the program, and runs it
#
# The const model tables every build uses are written from the double build
# by mdyn_model2c, so the table the fixed-point build computes with is the
# one firmware would flash.
.PHONY: accuracy accuracy-build

# The variant directory of another scalar type with every other setting of
# this build (the formula of the Makefile's VARIANT).
acc_variant_dir = $(if $(filter cc-double,$(subst -$(SCALAR),-$(1),$(VARIANT))),build,build/$(subst $(CC_NAME)-$(SCALAR),$(CC_NAME)-$(1),$(VARIANT)))
ACC_DOUBLE := $(call acc_variant_dir,double)
ACC_FLOAT  := $(call acc_variant_dir,float)
ACC_FIXED  := $(call acc_variant_dir,fixed)
ACC_DIR    := $(BUILD)/accuracy
ACC_BIN    := $(ACC_DIR)/accuracy
ACC_FLAGS   = $(filter-out -DMDYN_SCALAR=%,$(CPPFLAGS_ALL)) $(CFLAGS_ALL)

accuracy-build:
	@$(MAKE) --no-print-directory SCALAR=double BUILD=$(ACC_DOUBLE) libs programs
	@$(MAKE) --no-print-directory SCALAR=float BUILD=$(ACC_FLOAT) libs
	@$(MAKE) --no-print-directory SCALAR=fixed BUILD=$(ACC_FIXED) libs
	@mkdir -p $(ACC_DIR)
	@{ echo '/* Written by mk/accuracy.mk with mdyn_model2c: the bundled robots. */'; \
	  echo '#include "mdyn/mdyn.h"'; \
	  echo '#include "acc_variant.h"'; \
	  for r in $$($(ACC_DOUBLE)/bin/mdyn_model2c --list-robots); do \
	    $(ACC_DOUBLE)/bin/mdyn_model2c --robot $$r --name acc_table_$$r || exit 1; done; \
	  echo 'extern const mdyn_model *const ACC_N(acc_tables)[];'; \
	  echo 'extern const int ACC_N(acc_table_count);'; \
	  printf 'const mdyn_model *const ACC_N(acc_tables)[] = {'; \
	  for r in $$($(ACC_DOUBLE)/bin/mdyn_model2c --list-robots); do printf '&acc_table_%s, ' $$r; done; \
	  echo '};'; \
	  echo 'const int ACC_N(acc_table_count) = (int)(sizeof ACC_N(acc_tables) / sizeof ACC_N(acc_tables)[0]);'; \
	} | sed 's/const mdyn_model acc_table_\([a-z0-9_]*\)/static const mdyn_model acc_table_\1/' > $(ACC_DIR)/acc_tables.c
	@for s in float fixed; do \
	  lib=$$(if [ $$s = float ]; then echo $(ACC_FLOAT); else echo $(ACC_FIXED); fi)/lib/libmdyn.a; \
	  $(CC) $(INC_CORE) -Itests/accuracy -DMDYN_SCALAR=$$s $(ACC_FLAGS) -Wno-missing-prototypes \
	    -c tests/accuracy/acc_variant.c -o $(ACC_DIR)/acc_variant_$$s.o || exit 1; \
	  $(CC) $(INC_CORE) -Itests/accuracy -DMDYN_SCALAR=$$s $(ACC_FLAGS) -Wno-missing-prototypes \
	    -c $(ACC_DIR)/acc_tables.c -o $(ACC_DIR)/acc_tables_$$s.o || exit 1; \
	done
	$(Q)$(CC) $(INC_CORE) -Itests/accuracy -DMDYN_SCALAR=double $(ACC_FLAGS) tests/accuracy/accuracy.c \
	  $(ACC_DIR)/acc_variant_float.o $(ACC_DIR)/acc_tables_float.o \
	  $(ACC_DIR)/acc_variant_fixed.o $(ACC_DIR)/acc_tables_fixed.o \
	  $(ACC_FLOAT)/lib/libmdyn.a $(ACC_FIXED)/lib/libmdyn.a $(ACC_DOUBLE)/lib/libmdyn.a \
	  $(LDFLAGS) $(LDLIBS_ALL) -o $(ACC_BIN)

accuracy: accuracy-build
	@$(ACC_BIN)
