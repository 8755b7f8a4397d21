# mk/bxcan.mk - the STM32 bxCAN transport (drivers/stm32-bxcan/) on the host.
#
# It is firmware code, but it reaches the peripheral only through a struct
# of volatile registers at a caller-given address, so it builds here too:
# into libmdyn_bxcan.a with the host's flags (every variant: gcc, clang,
# sanitizers, -m32), linked by tests/unit/test_bxcan.c, which points it at a
# register model in RAM. It sees the CAN layer's headers and its own only
# (no POSIX). Not installed; mk/firmware.mk (firmware-drivers) compiles it
# for Cortex-M3 and M4.

BXCAN_SRCS := $(wildcard drivers/stm32-bxcan/*.c)
INC_BXCAN  := $(INC_CAN) -Idrivers/stm32-bxcan/include
BXCAN_OBJS := $(call obj,$(BXCAN_SRCS))
BXCAN_LIB  := $(LIBDIR)/libmdyn_bxcan.a

$(BXCAN_OBJS): LAYER_INC := $(INC_BXCAN)

$(BXCAN_LIB): $(BXCAN_OBJS)
	@mkdir -p $(@D)
	@rm -f $@
	@$(if $(Q),echo "  AR      $@",true)
	$(Q)ar rcs $@ $^

# The test sees only the driver's and the CAN layer's headers.
$(BUILD)/tests/unit/test_bxcan: tests/unit/test_bxcan.c $(BXCAN_LIB) $(FLAGS_STAMP)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CCLD    $@",true)
	$(Q)$(CC) $(INC_BXCAN) $(CPPFLAGS_ALL) $(CFLAGS_ALL) -MMD -MP $< $(BXCAN_LIB) $(LDFLAGS) $(TEST_LIBS) -o $@
