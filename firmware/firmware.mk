# firmware/firmware.mk: the cuff node firmware (hardware-free logic, fixed and float builds
# from one source), its Linux SocketCAN port, and the E2E wire-contract code of proto/e2e/.

E2E_SRCS := proto/e2e/e2e_p11.c

$(eval $(call c_unit_test,test_e2e_p11,tests/unit/e2e/test_e2e_p11.c $(E2E_SRCS),))
