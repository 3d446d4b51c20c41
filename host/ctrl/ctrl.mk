# host/ctrl: the controller cycle (perception -> reactive QP -> variable impedance + tank) and
# the task trajectory. HOST_CORE_SRCS is every source the control cycle needs (lazy: the other
# modules' fragments may be read after this one).
HOST_CTRL_SRCS := host/ctrl/ctrl.c host/ctrl/traj.c
HOST_CORE_SRCS  = $(HOST_CTRL_SRCS) $(KIN_SRCS) $(sort $(RX_SRCS) $(QP_SRCS)) $(PERC_SRCS) $(IMP_SRCS) $(SAFECFG_SRCS) $(PFL_SRCS)
