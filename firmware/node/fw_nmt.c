/* fw_nmt.c: node state machine (see fw_nmt.h). */
#include "firmware/node/fw_nmt.h"

#include <assert.h>

void fw_nmt_init(fw_nmt *m)
{
    assert(m);
    m->state = FW_NMT_BOOT;
    m->fault = FW_FAULT_NONE;
}

void fw_nmt_booted(fw_nmt *m)
{
    assert(m);
    if (m->state == FW_NMT_BOOT) {
        m->state = FW_NMT_PRE_OP;
    }
}

void fw_nmt_raise(fw_nmt *m, fw_fault f)
{
    assert(m && f != FW_FAULT_NONE);
    if (m->state == FW_NMT_OP) {
        m->state = FW_NMT_FAULT;
        m->fault = (uint8_t)f;
    }
}

fw_nmt_result fw_nmt_command(fw_nmt *m, uint8_t cmd)
{
    assert(m);
    switch (cmd) {
    case FW_CMD_START:
        if (m->state == FW_NMT_PRE_OP || m->state == FW_NMT_OP) {
            m->state = FW_NMT_OP;
            return FW_NMT_DONE;
        }
        return FW_NMT_REFUSED;
    case FW_CMD_STOP:
        if (m->state == FW_NMT_PRE_OP || m->state == FW_NMT_OP) {
            m->state = FW_NMT_PRE_OP;
            return FW_NMT_DONE;
        }
        return FW_NMT_REFUSED;
    case FW_CMD_CLEAR_FAULT:
        if (m->state == FW_NMT_FAULT) {
            m->state = FW_NMT_PRE_OP;
            m->fault = FW_FAULT_NONE;
            return FW_NMT_DONE;
        }
        return FW_NMT_REFUSED;
    case FW_CMD_RESET: fw_nmt_init(m); return FW_NMT_DO_RESET;
    default: return FW_NMT_UNKNOWN;
    }
}
