# host/config: the controller's sections of a scenario file ([impedance], [controller],
# [trajectory]) and what the host makes of them. Includes nothing from sim/.
#   HOST_CONFIG_SRCS       reading and checking the keys (needs only common/)
#   HOST_CONFIG_CTRL_SRCS  the mapping to ctrl_settings and the task plan (links $(HOST_CORE_SRCS))

HOST_CONFIG_SRCS := host/config/host_config.c $(INI_KEYS_SRCS)
HOST_CONFIG_CTRL_SRCS := host/config/host_config_ctrl.c

# HOST_CORE_SRCS is complete only after every fragment (host/ctrl is read after this one).
define host_config_test_rules
$(call c_unit_test,test_host_config,tests/unit/config/test_host_config.c $(HOST_CONFIG_SRCS) \
       $(HOST_CONFIG_CTRL_SRCS) $(HOST_CORE_SRCS))
endef
DEFERRED += host_config_test_rules
