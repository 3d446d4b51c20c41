/* Shared sizes and status codes of the impedance module (host/impedance/). */
#ifndef HOST_IMPEDANCE_IMP_DEFS_H
#define HOST_IMPEDANCE_IMP_DEFS_H

#include <stdint.h>

/* Joints of the KUKA LBR iiwa 7 (and links 1..7, link i being moved by joint i). */
#define IMP_NJ 7

typedef enum {
    IMP_OK = 0,
    IMP_E_SETTINGS = 1, /* a settings field is out of range (message names it) */
    IMP_E_INPUT = 2,    /* a state input (q, qdot, q_des, qdot_des, g, M) is not finite */
} imp_status;

#endif
