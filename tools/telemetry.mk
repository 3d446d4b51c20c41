# The telemetry tools' C (tools/telemetry/): the LCM log index that telemetry.fastlog loads
# with ctypes (build/lib/liblcmlog_index.so) to find a log's events without a Python pass over
# its bytes; without it, fastlog reads logs with lcm's reader (correct, several times slower).
LCMLOG_INDEX_SRCS := tools/telemetry/lcmlog_index.c

$(eval $(call c_shared_lib,lcmlog_index,$(LCMLOG_INDEX_SRCS),))
$(eval $(call c_unit_test,test_lcmlog_index,tests/unit/tools/test_lcmlog_index.c $(LCMLOG_INDEX_SRCS),))
