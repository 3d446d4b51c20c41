/* fdcan: register-level driver for the FDCAN controller of STM32G0/G4 parts (a Bosch M_CAN
 * with ST's fixed message-RAM layout, RM0444 / RM0440 "FDCAN"), used in classical CAN mode.
 *
 * OS-free and clock-free: the port gives it the register block and the instance's message RAM
 * (so host and qemu tests can hand it a plain RAM image of both), calls fdcan_isr() from the
 * controller's interrupt (or a poll), and fdcan_send()/fdcan_recv() from the main loop.
 * Received frames go through a software ring, because the hardware RX FIFO holds only 3
 * frames (about 0.14 ms of back-to-back short frames at 1 Mbit/s); transmit frames through
 * another, because the node queues a burst of proximity frames at once and the hardware TX
 * FIFO holds 3. Only fdcan_isr() runs in interrupt context and it touches only the RX ring
 * (single producer, single consumer), so no lock is needed; the main loop refills the TX
 * FIFO with fdcan_tx_kick() (the transmit-complete interrupt wakes it from WFI).
 */
#ifndef FIRMWARE_MCU_FDCAN_H
#define FIRMWARE_MCU_FDCAN_H
#include <stdbool.h>
#include <stdint.h>

#include "firmware/hal/fw_hal.h"

/* Register offsets (bytes) from the instance base. */
enum {
    FDCAN_CCCR = 0x018u,
    FDCAN_NBTP = 0x01Cu,
    FDCAN_ECR = 0x040u,
    FDCAN_PSR = 0x044u,
    FDCAN_IR = 0x050u,
    FDCAN_IE = 0x054u,
    FDCAN_ILS = 0x058u,
    FDCAN_ILE = 0x05Cu,
    FDCAN_RXGFC = 0x080u,
    FDCAN_RXF0S = 0x090u,
    FDCAN_RXF0A = 0x094u,
    FDCAN_TXBC = 0x0C0u,
    FDCAN_TXFQS = 0x0C4u,
    FDCAN_TXBAR = 0x0CCu,
    FDCAN_REG_SPAN = 0x104u, /* through CKDIV; size of a register image for tests */
};

/* Bits. */
#define FDCAN_CCCR_INIT         (1u << 0)
#define FDCAN_CCCR_CCE          (1u << 1)
#define FDCAN_CCCR_DAR          (1u << 6)
#define FDCAN_CCCR_FDOE         (1u << 8)
#define FDCAN_CCCR_BRSE         (1u << 9)
#define FDCAN_IR_RF0N           (1u << 0)
#define FDCAN_IR_RF0L           (1u << 2)
#define FDCAN_IR_TC             (1u << 7)
#define FDCAN_IR_BO             (1u << 19) /* bus-off status changed (G0/G4 IR layout) */
#define FDCAN_ILE_EINT0         (1u << 0)
#define FDCAN_PSR_BO            (1u << 7)
#define FDCAN_RXF0S_F0FL_MASK   0xFu
#define FDCAN_RXF0S_F0GI_SHIFT  8u
#define FDCAN_RXF0S_RF0L        (1u << 25)
#define FDCAN_TXFQS_TFFL_MASK   0x7u
#define FDCAN_TXFQS_TFQPI_SHIFT 16u
#define FDCAN_TXFQS_TFQF        (1u << 21)

/* Message RAM layout of one instance (words from its start), fixed by ST. */
enum {
    FDCAN_MRAM_FLSSA = 0u,   /* 28 standard filter elements, 1 word each */
    FDCAN_MRAM_RXF0 = 44u,   /* 3 RX FIFO 0 elements, 18 words each (0x0B0) */
    FDCAN_MRAM_TXBUF = 158u, /* 3 TX buffers, 18 words each (0x278) */
    FDCAN_MRAM_WORDS = 212u, /* 0x350 bytes per instance */
    FDCAN_ELEM_WORDS = 18u,
    FDCAN_STD_FILTERS = 28u,
    FDCAN_RX_FIFO_DEPTH = 3u,
    FDCAN_TX_FIFO_DEPTH = 3u,
};

/* Software rings: powers of two so the free-running indices wrap correctly. */
#define FDCAN_RX_RING 32u
#define FDCAN_TX_RING 16u

/* Nominal bit timing: the register fields, each the value that is written + 1. */
typedef struct {
    uint16_t prescaler; /* 1..512: kernel clock / time quantum */
    uint8_t tseg1_tq;   /* 2..256: prop + phase 1 segment */
    uint8_t tseg2_tq;   /* 2..128: phase 2 segment */
    uint8_t sjw_tq;     /* 1..128 */
} fdcan_timing;

typedef struct {
    uint32_t kernel_clock_hz; /* FDCAN kernel clock (PCLK on these parts) */
    uint32_t bitrate_bps;     /* nominal bitrate, classical CAN */
    uint16_t sample_point_pm; /* sample point, per mille of the bit (CiA 301: 875) */
    /* Acceptance: a frame passes if (id & mask) == code for one of the pairs. */
    uint8_t n_filters; /* 0..FDCAN_STD_FILTERS; 0 accepts every standard id */
    struct {
        uint16_t code;
        uint16_t mask;
    } filters[FDCAN_STD_FILTERS];
} fdcan_settings;

typedef struct {
    uint32_t rx_frames;   /* moved from hardware to the ring */
    uint32_t rx_overruns; /* dropped: ring full or hardware FIFO lost a frame */
    uint32_t rx_bad;      /* dropped: extended/remote/FD element (not on this bus) */
    uint32_t tx_frames;   /* handed to the hardware */
    uint32_t tx_busy;     /* refused: software ring full */
    uint32_t bus_off;     /* bus-off events seen */
} fdcan_stats;

typedef struct {
    volatile uint32_t *regs; /* instance register block */
    volatile uint32_t *mram; /* instance message RAM (FDCAN_MRAM_WORDS words) */
    /* RX ring: producer fdcan_isr, consumer fdcan_recv. Indices run free; 32-bit aligned
     * loads/stores are single-copy atomic on ARMv6-M/ARMv7-M. */
    volatile uint32_t rx_head, rx_tail;
    fw_can_frame rx[FDCAN_RX_RING];
    uint32_t rx_overruns_reported; /* rx_overruns already returned by fdcan_recv */
    /* TX ring: producer fdcan_send, consumer fdcan_tx_kick, both main-loop only. */
    uint32_t tx_head, tx_tail;
    fw_can_frame tx[FDCAN_TX_RING];
    fdcan_stats stats;
} fdcan_dev;

/* Pick the timing for kernel_clock_hz / bitrate_bps with the sample point nearest
 * sample_point_pm, using as many time quanta per bit as possible (8..25 tq, the range CiA
 * recommends). false if no prescaler divides the clock into a whole 8..25 tq bit. */
bool fdcan_timing_calc(uint32_t kernel_clock_hz, uint32_t bitrate_bps, uint16_t sample_point_pm,
                       fdcan_timing *out);

/* Configure (classical CAN, automatic retransmission, FIFO TX mode, filters, interrupts for
 * RX FIFO 0 new message and message lost, transmit complete and bus-off, all on line 0)
 * and start.
 * FW_HAL_ERROR if the settings are impossible or the controller does not enter/leave INIT. */
fw_hal_status fdcan_init(fdcan_dev *dev, volatile uint32_t *regs, volatile uint32_t *mram,
                         const fdcan_settings *settings);

/* Interrupt work: drain RX FIFO 0 into the ring, count lost frames and bus-off (and restart
 * after bus-off), acknowledge transmit-complete. Bounded: at most FDCAN_RX_FIFO_DEPTH frames
 * per call. */
void fdcan_isr(fdcan_dev *dev);

/* Move queued frames into free hardware TX buffers (at most FDCAN_TX_FIFO_DEPTH). */
void fdcan_tx_kick(fdcan_dev *dev);

/* fw_hal semantics: queue one frame (FW_HAL_BUSY if the ring is full, FW_HAL_ERROR for an
 * id or dlc out of range); take one received frame (FW_HAL_EMPTY if none). */
fw_hal_status fdcan_send(fdcan_dev *dev, const fw_can_frame *frame);
fw_hal_status fdcan_recv(fdcan_dev *dev, fw_can_frame *frame, uint32_t *overruns);

#endif
