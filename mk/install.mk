# mk/install.mk - make install / make uninstall, and the settings record of
# a build directory.
#
#   make install PREFIX=/opt/mdyn [DESTDIR=/stage]
#       builds the current variant ($(BUILD)) and installs, under
#       $(DESTDIR)$(PREFIX):
#         include/mdyn/*.h        the public headers of every layer
#         lib/libmdyn*.a          the six archives
#         bin/gravcomp, bin/virtual_arm, bin/urdf2mdyn
#         lib/pkgconfig/mdyn{,-can,-control,-sim,-socketcan,-programs}.pc
#         lib/cmake/mdyn/mdynConfig.cmake, mdynConfigVersion.cmake
#       Install the settings you built with: `make SCALAR=float install
#       PREFIX=...`. The .pc and CMake files record those settings (every
#       -D of CONFIG_DEFS, and -m32 / the sanitizer and coverage runtimes of
#       such builds), so a program built through them matches the archives.
#   make uninstall PREFIX=... [DESTDIR=...]   removes exactly those files.
#
# $(BUILD)/config.mk records the settings a build directory was built with
# (MDYN_BUILT_<VAR> := value). It is needed because every make run rewrites
# $(BUILD)/flags.stamp from its own settings at parse time: `make install
# BUILD=build/clang-float` without CC=clang SCALAR=float would rebuild that
# directory as gcc/double and install that. So `make install` refuses
# settings that differ from the record, and tests/build/check_install.sh
# reads the record to run make install with the build's own settings.

MDYN_VERSION := 0.2.0
MDYN_VERSION_MAJOR := $(word 1,$(subst ., ,$(MDYN_VERSION)))
MDYN_VERSION_MINOR := $(word 2,$(subst ., ,$(MDYN_VERSION)))
MDYN_VERSION_PATCH := $(word 3,$(subst ., ,$(MDYN_VERSION)))

DESTDIR ?=
INSTALL ?= install

mdyn_empty :=
mdyn_space := $(mdyn_empty) $(mdyn_empty)
mdyn_comma := ,
mdyn_hash := \#
mdyn_list = $(subst $(mdyn_space),;,$(strip $(1)))
# A value for a sed replacement inside '...' (delimiter |).
mdyn_sedq = $(subst ','\'',$(subst |,\|,$(subst &,\&,$(subst \,\\,$(1)))))
# Non-empty when two strings differ.
mdyn_neq = $(subst x$(1),,x$(2))$(subst x$(2),,x$(1))

# ---- the settings record -------------------------------------------------
MDYN_CONFIG_MK := $(BUILD)/config.mk
# The settings that name a variant directory, and OPT; user flags only when
# the user gave them (the Makefile's own additions are recomputed from these).
MDYN_VARIANT_VARS := CC SCALAR MAX_DOF JOINTBUS_MAX_JOINTS GRAVCOMP_HIST_BINS SANITIZE COVERAGE M32
MDYN_CONFIG_VARS := $(MDYN_VARIANT_VARS) OPT \
  $(foreach v,CPPFLAGS CFLAGS LDFLAGS LDLIBS,$(if $(filter command% environment%,$(origin $(v))),$(v)))

define mdyn_nl


endef
MDYN_CONFIG_HEAD = $(mdyn_hash) The settings of $(BUILD), for tests/build/check_install.sh (mk/install.mk).
MDYN_CONFIG_TEXT = $(subst $(mdyn_nl) ,$(mdyn_nl),$(MDYN_CONFIG_HEAD)$(mdyn_nl)$(foreach v,$(MDYN_CONFIG_VARS),MDYN_BUILT_$(v) := $($(v))$(mdyn_nl)))

# Rewritten with the flags stamp, which changes whenever a setting does.
$(MDYN_CONFIG_MK): $(FLAGS_STAMP) mk/install.mk
	$(file >$@,$(MDYN_CONFIG_TEXT))
	@:

libs: $(MDYN_CONFIG_MK)
test-build: $(MDYN_CONFIG_MK)

# Refuse to install a directory built with other settings (see the top).
ifneq ($(filter install,$(MAKECMDGOALS)),)
ifneq ($(wildcard $(MDYN_CONFIG_MK)),)
$(eval $(file <$(MDYN_CONFIG_MK)))
MDYN_CONFIG_DIFF := $(strip $(foreach v,$(MDYN_VARIANT_VARS),$(if $(call mdyn_neq,$(MDYN_BUILT_$(v)),$($(v))),$(v))))
ifneq ($(MDYN_CONFIG_DIFF),)
$(error $(BUILD) was built with $(foreach v,$(MDYN_CONFIG_DIFF),$(v)=$(MDYN_BUILT_$(v))), not \
$(foreach v,$(MDYN_CONFIG_DIFF),$(v)=$($(v))): run make install with the settings of that build \
(make install BUILD=$(BUILD) $(foreach v,$(MDYN_CONFIG_DIFF),$(v)=$(MDYN_BUILT_$(v))) PREFIX=...) or leave \
BUILD out. Nothing was installed; this run rewrote $(FLAGS_STAMP), so the next build there recompiles it)
endif
endif
endif

# ---- what is installed ---------------------------------------------------
# Every public header: the include directories a user of the tree sees.
MDYN_PUBLIC_HEADERS := $(wildcard $(patsubst -I%,%/mdyn/*.h,$(INC_PUBLIC)))
MDYN_HEADER_NAMES := $(notdir $(MDYN_PUBLIC_HEADERS))
MDYN_PC_NAMES := mdyn mdyn-can mdyn-control mdyn-sim mdyn-socketcan mdyn-programs
MDYN_CMAKE_NAMES := mdynConfig.cmake mdynConfigVersion.cmake

MDYN_I_PREFIX := $(DESTDIR)$(PREFIX)
MDYN_I_INC := $(MDYN_I_PREFIX)/include/mdyn
MDYN_I_LIB := $(MDYN_I_PREFIX)/lib
MDYN_I_BIN := $(MDYN_I_PREFIX)/bin
MDYN_I_PC := $(MDYN_I_LIB)/pkgconfig
MDYN_I_CMAKE := $(MDYN_I_LIB)/cmake/mdyn

ifneq ($(filter install uninstall,$(MAKECMDGOALS)),)
ifeq ($(filter /%,$(PREFIX)),)
$(error PREFIX must be an absolute path (got '$(PREFIX)'): the .pc files record it)
endif
ifneq ($(words $(PREFIX)),1)
$(error PREFIX must not contain spaces (pkg-config and make cannot quote it))
endif
ifneq ($(words $(MDYN_HEADER_NAMES)),$(words $(sort $(MDYN_HEADER_NAMES))))
$(error two layers have a public header of the same name: they would overwrite each other in include/mdyn)
endif
endif

# What a program needs beyond the -D settings to use the archives: the ABI
# of a 32-bit build, and the runtime an instrumented build references.
MDYN_USE_CFLAGS := $(if $(filter 1,$(M32)),-m32)
MDYN_USE_LDFLAGS := $(if $(filter 1,$(SANITIZE)),-fsanitize=address$(mdyn_comma)undefined) \
                    $(if $(filter 1,$(COVERAGE)),--coverage) $(if $(filter 1,$(M32)),-m32)

# The template placeholders; @SIZEOF_VOID_P@ is asked of the compiler.
MDYN_SED := sed \
  -e 's|@PREFIX@|$(call mdyn_sedq,$(PREFIX))|g' \
  -e 's|@VERSION@|$(MDYN_VERSION)|g' \
  -e 's|@VERSION_MAJOR@|$(MDYN_VERSION_MAJOR)|g' \
  -e 's|@VERSION_MINOR@|$(MDYN_VERSION_MINOR)|g' \
  -e 's|@PC_CFLAGS@|$(call mdyn_sedq,$(strip $(CONFIG_DEFS) $(MDYN_USE_CFLAGS)))|g' \
  -e 's|@PC_LIBS@|$(call mdyn_sedq,$(strip $(LDLIBS_ALL) $(MDYN_USE_LDFLAGS)))|g' \
  -e 's|@CMAKE_DEFS@|$(call mdyn_sedq,$(call mdyn_list,$(patsubst -D%,%,$(CONFIG_DEFS))))|g' \
  -e 's|@CMAKE_LIBS@|$(call mdyn_sedq,$(call mdyn_list,$(patsubst -lm,m,$(LDLIBS_ALL))))|g' \
  -e 's|@CMAKE_COMPILE_OPTIONS@|$(call mdyn_sedq,$(call mdyn_list,$(MDYN_USE_CFLAGS)))|g' \
  -e 's|@CMAKE_LINK_OPTIONS@|$(call mdyn_sedq,$(call mdyn_list,$(MDYN_USE_LDFLAGS)))|g'

.PHONY: install uninstall

install: $(ALL_LIBS) $(PROGRAM_BINS) $(MDYN_CONFIG_MK)
	@# The version is written twice (here and in mdyn.h): they must agree.
	@grep -q '^#define MDYN_VERSION_STRING "$(MDYN_VERSION)"$$' include/mdyn/mdyn.h && \
	 grep -q '^#define MDYN_VERSION_MAJOR $(MDYN_VERSION_MAJOR)$$' include/mdyn/mdyn.h && \
	 grep -q '^#define MDYN_VERSION_MINOR $(MDYN_VERSION_MINOR)$$' include/mdyn/mdyn.h && \
	 grep -q '^#define MDYN_VERSION_PATCH $(MDYN_VERSION_PATCH)$$' include/mdyn/mdyn.h || \
	 { echo "install: MDYN_VERSION $(MDYN_VERSION) (mk/install.mk) differs from the MDYN_VERSION_* macros of include/mdyn/mdyn.h" >&2; exit 1; }
	@$(if $(Q),echo "  INSTALL $(MDYN_I_PREFIX)",true)
	$(Q)$(INSTALL) -d $(MDYN_I_INC) $(MDYN_I_LIB) $(MDYN_I_BIN) $(MDYN_I_PC) $(MDYN_I_CMAKE)
	$(Q)$(INSTALL) -m 644 $(MDYN_PUBLIC_HEADERS) $(MDYN_I_INC)/
	$(Q)$(INSTALL) -m 644 $(ALL_LIBS) $(MDYN_I_LIB)/
	$(Q)$(INSTALL) -m 755 $(PROGRAM_BINS) $(MDYN_I_BIN)/
	$(Q)$(INSTALL) -m 755 tools/urdf2mdyn $(MDYN_I_BIN)/urdf2mdyn
	$(Q)ptr=$$($(CC) $(CFLAGS_ALL) -dM -E -x c /dev/null | sed -n 's/^#define __SIZEOF_POINTER__ //p') && \
	 for n in $(MDYN_PC_NAMES); do \
	   $(MDYN_SED) mk/pkgconfig/$$n.pc.in > $(MDYN_I_PC)/$$n.pc || exit 1; \
	 done && \
	 for n in $(MDYN_CMAKE_NAMES); do \
	   $(MDYN_SED) -e "s|@SIZEOF_VOID_P@|$$ptr|g" mk/cmake/$$n.in > $(MDYN_I_CMAKE)/$$n || exit 1; \
	 done && \
	 cd $(MDYN_I_LIB) && chmod 644 $(addprefix pkgconfig/,$(addsuffix .pc,$(MDYN_PC_NAMES))) \
	   $(addprefix cmake/mdyn/,$(MDYN_CMAKE_NAMES)) && \
	 if grep -n '@[A-Z_]*@' $(addprefix pkgconfig/,$(addsuffix .pc,$(MDYN_PC_NAMES))) \
	      $(addprefix cmake/mdyn/,$(MDYN_CMAKE_NAMES)); then \
	   echo "install: a placeholder above has no value in mk/install.mk" >&2; exit 1; \
	 fi

# Only our own files and directories: PREFIX is usually shared.
uninstall:
	@$(if $(Q),echo "  UNINST  $(MDYN_I_PREFIX)",true)
	$(Q)rm -f $(addprefix $(MDYN_I_INC)/,$(MDYN_HEADER_NAMES)) \
	  $(addprefix $(MDYN_I_LIB)/,$(notdir $(ALL_LIBS))) \
	  $(addprefix $(MDYN_I_BIN)/,$(notdir $(PROGRAM_BINS)) urdf2mdyn) \
	  $(addprefix $(MDYN_I_PC)/,$(addsuffix .pc,$(MDYN_PC_NAMES))) \
	  $(addprefix $(MDYN_I_CMAKE)/,$(MDYN_CMAKE_NAMES))
	$(Q)for d in $(MDYN_I_INC) $(MDYN_I_CMAKE); do \
	  if [ -d "$$d" ]; then rmdir "$$d" 2>/dev/null || echo "uninstall: $$d is not empty, left in place"; fi; \
	done
