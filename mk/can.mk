# mk/can.mk - fuzzing of the portable CAN codecs and the joint bus
# (can/).
#   make fuzz-can    builds tests/fuzz/fuzz_can_*.c and fuzz_jointbus.c with
#                    clang -fsanitize=fuzzer,address,undefined and runs each
#                    for CAN_FUZZ_SECONDS (default 6; 4 targets, about 25 s)
#                    from the committed corpus tests/fuzz/corpus_can/<target>/
#                    (copied first: the run never writes into the repository).
#                    A crash, a sanitizer report or a failed invariant fails.
.PHONY: fuzz-can

CAN_FUZZ_CC      ?= clang
CAN_FUZZ_SECONDS ?= 6
CAN_FUZZ_DIR     := build/fuzz-can
CAN_FUZZ_FLAGS   := -std=c99 -g -O1 -Wall -Wextra -Werror -fsanitize=fuzzer,address,undefined \
                    -fno-sanitize-recover=all $(INC_CAN) -DMDYN_SCALAR=double
CAN_FUZZ_TARGETS := can_mit can_odrive can_cia402 jointbus
CAN_FUZZ_LIBSRC  := $(CAN_SRCS) src/error.c

$(CAN_FUZZ_DIR)/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_can_common.h $(CAN_FUZZ_LIBSRC) $(wildcard can/*.h can/include/mdyn/*.h)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  FUZZ    $@",true)
	$(Q)$(CAN_FUZZ_CC) $(CAN_FUZZ_FLAGS) $< $(CAN_FUZZ_LIBSRC) -lm -o $@

fuzz-can:
	@sh tools/ensure-deps.sh clang
	@$(MAKE) --no-print-directory $(patsubst %,$(CAN_FUZZ_DIR)/fuzz_%,$(CAN_FUZZ_TARGETS))
	@for t in $(CAN_FUZZ_TARGETS); do \
	  rm -rf $(CAN_FUZZ_DIR)/corpus-$$t; mkdir -p $(CAN_FUZZ_DIR)/corpus-$$t; \
	  cp tests/fuzz/corpus_can/$$t/* $(CAN_FUZZ_DIR)/corpus-$$t/ 2>/dev/null; \
	  echo "== fuzz $$t ($(CAN_FUZZ_SECONDS) s)"; \
	  $(CAN_FUZZ_DIR)/fuzz_$$t -max_total_time=$(CAN_FUZZ_SECONDS) -max_len=1024 -print_final_stats=0 \
	    -artifact_prefix=$(CAN_FUZZ_DIR)/crash-$$t- $(CAN_FUZZ_DIR)/corpus-$$t \
	    2> $(CAN_FUZZ_DIR)/fuzz_$$t.log || { tail -n 40 $(CAN_FUZZ_DIR)/fuzz_$$t.log; exit 1; }; \
	  grep -E '^Done [0-9]+ runs' $(CAN_FUZZ_DIR)/fuzz_$$t.log | tail -n 1; \
	done
