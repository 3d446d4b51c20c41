/* fdcan: see fdcan.h. Register and message-RAM formats: RM0440 (STM32G4) section 44.4 and
 * RM0444 (STM32G0) section 34.4, "FDCAN registers" and "Message RAM". */
#include "firmware/mcu/fdcan.h"

#include <stddef.h>

/* Elements in message RAM (word 0 / word 1 of RX and TX elements). */
#define ELEM0_XTD         (1u << 30)
#define ELEM0_RTR         (1u << 29)
#define ELEM0_STDID_SHIFT 18u
#define ELEM1_FDF         (1u << 21)
#define ELEM1_DLC_SHIFT   16u
#define SFE_SFT_CLASSIC   (2u << 30) /* SFID1 = id, SFID2 = mask */
#define SFE_SFEC_FIFO0    (1u << 27)
#define RXGFC_LSS_SHIFT   16u
#define RXGFC_ANFS_REJECT (2u << 4)
#define RXGFC_ANFE_REJECT (2u << 2)
#define RXGFC_RRFS        (1u << 1)
#define RXGFC_RRFE        (1u << 0)
#define IE_RF0NE          (1u << 0)
#define IE_RF0LE          (1u << 2)
#define IE_TCE            (1u << 7)
#define IE_BOE            (1u << 19)
#define TXBC_TFQM         (1u << 24)

/* The controller acknowledges INIT within a few CAN-clock cycles; bound the wait. */
#define FDCAN_INIT_SPINS 100000u

static inline uint32_t reg_rd(const fdcan_dev *dev, uint32_t off)
{
    return dev->regs[off / 4u];
}

static inline void reg_wr(fdcan_dev *dev, uint32_t off, uint32_t v)
{
    dev->regs[off / 4u] = v;
}

static bool wait_init(fdcan_dev *dev, bool want_set)
{
    for (uint32_t i = 0; i < FDCAN_INIT_SPINS; i++) {
        if (((reg_rd(dev, FDCAN_CCCR) & FDCAN_CCCR_INIT) != 0u) == want_set) {
            return true;
        }
    }
    return false;
}

bool fdcan_timing_calc(uint32_t kernel_clock_hz, uint32_t bitrate_bps, uint16_t sample_point_pm,
                       fdcan_timing *out)
{
    if (out == NULL || bitrate_bps == 0u || sample_point_pm < 500u || sample_point_pm > 950u) {
        return false;
    }
    /* Most quanta per bit first: finer sample-point placement and SJW. */
    for (uint32_t tq = 25u; tq >= 8u; tq--) {
        const uint64_t per_bit = (uint64_t)bitrate_bps * tq;
        if (kernel_clock_hz % per_bit != 0u) {
            continue;
        }
        const uint64_t prescaler = kernel_clock_hz / per_bit;
        if (prescaler < 1u || prescaler > 512u) {
            continue;
        }
        /* Sample point = (1 + tseg1) / tq; round to the nearest quantum. */
        uint32_t before = (tq * sample_point_pm + 500u) / 1000u; /* sync + tseg1 */
        if (before < 3u) {
            before = 3u;
        }
        if (before > tq - 2u) {
            before = tq - 2u; /* tseg2 >= 2 */
        }
        out->prescaler = (uint16_t)prescaler;
        out->tseg1_tq = (uint8_t)(before - 1u);
        out->tseg2_tq = (uint8_t)(tq - before);
        out->sjw_tq = out->tseg2_tq; /* widest resynchronisation the segment allows */
        return true;
    }
    return false;
}

fw_hal_status fdcan_init(fdcan_dev *dev, volatile uint32_t *regs, volatile uint32_t *mram,
                         const fdcan_settings *settings)
{
    if (dev == NULL || regs == NULL || mram == NULL || settings == NULL ||
        settings->n_filters > FDCAN_STD_FILTERS) {
        return FW_HAL_ERROR;
    }
    fdcan_timing t;
    if (!fdcan_timing_calc(settings->kernel_clock_hz, settings->bitrate_bps,
                           settings->sample_point_pm, &t)) {
        return FW_HAL_ERROR;
    }
    *dev = (fdcan_dev){.regs = regs, .mram = mram};

    reg_wr(dev, FDCAN_CCCR, reg_rd(dev, FDCAN_CCCR) | FDCAN_CCCR_INIT);
    if (!wait_init(dev, true)) {
        return FW_HAL_ERROR;
    }
    reg_wr(dev, FDCAN_CCCR, reg_rd(dev, FDCAN_CCCR) | FDCAN_CCCR_CCE);
    /* Classical CAN: no FD operation, no bit-rate switch; automatic retransmission on. */
    reg_wr(dev, FDCAN_CCCR,
           reg_rd(dev, FDCAN_CCCR) & ~(FDCAN_CCCR_FDOE | FDCAN_CCCR_BRSE | FDCAN_CCCR_DAR));
    reg_wr(dev, FDCAN_NBTP,
           ((uint32_t)(t.sjw_tq - 1u) << 25) | ((uint32_t)(t.prescaler - 1u) << 16) |
               ((uint32_t)(t.tseg1_tq - 1u) << 8) | (uint32_t)(t.tseg2_tq - 1u));

    /* Message RAM starts undefined after power-up; clear it so no stale element is read. */
    for (uint32_t w = 0; w < FDCAN_MRAM_WORDS; w++) {
        dev->mram[w] = 0u;
    }
    for (uint32_t f = 0; f < settings->n_filters; f++) {
        dev->mram[FDCAN_MRAM_FLSSA + f] = SFE_SFT_CLASSIC | SFE_SFEC_FIFO0 |
                                          ((uint32_t)(settings->filters[f].code & 0x7FFu) << 16) |
                                          (uint32_t)(settings->filters[f].mask & 0x7FFu);
    }
    /* No filter: accept every standard data frame into FIFO 0. Extended and remote frames
     * are not part of the cuff bus and never reach the rings. */
    reg_wr(dev, FDCAN_RXGFC,
           ((uint32_t)settings->n_filters << RXGFC_LSS_SHIFT) |
               (settings->n_filters ? RXGFC_ANFS_REJECT : 0u) | RXGFC_ANFE_REJECT | RXGFC_RRFS |
               RXGFC_RRFE);
    reg_wr(dev, FDCAN_TXBC, reg_rd(dev, FDCAN_TXBC) & ~TXBC_TFQM); /* FIFO order */
    reg_wr(dev, FDCAN_IR, 0xFFFFFFFFu);                            /* clear stale flags */
    reg_wr(dev, FDCAN_ILS, 0u);                                    /* all on line 0 */
    reg_wr(dev, FDCAN_IE, IE_RF0NE | IE_RF0LE | IE_TCE | IE_BOE);
    reg_wr(dev, FDCAN_ILE, FDCAN_ILE_EINT0);

    /* Leaving INIT also clears CCE; the controller joins the bus after 11 recessive bits. */
    reg_wr(dev, FDCAN_CCCR, reg_rd(dev, FDCAN_CCCR) & ~FDCAN_CCCR_INIT);
    return wait_init(dev, false) ? FW_HAL_OK : FW_HAL_ERROR;
}

static void rx_drain(fdcan_dev *dev)
{
    const uint32_t s = reg_rd(dev, FDCAN_RXF0S);
    uint32_t fill = s & FDCAN_RXF0S_F0FL_MASK;
    const uint32_t get = (s >> FDCAN_RXF0S_F0GI_SHIFT) & 0x3u;
    if ((s & FDCAN_RXF0S_RF0L) != 0u) {
        dev->stats.rx_overruns++; /* hardware FIFO was full when a frame arrived */
    }
    if (fill > FDCAN_RX_FIFO_DEPTH || get >= FDCAN_RX_FIFO_DEPTH) {
        /* Not a state the controller can report; treat the FIFO as corrupt and flush it. */
        fill = 0u;
    }
    uint32_t idx = get;
    for (uint32_t k = 0; k < fill; k++) {
        idx = (get + k) % FDCAN_RX_FIFO_DEPTH;
        const volatile uint32_t *e = &dev->mram[FDCAN_MRAM_RXF0 + idx * FDCAN_ELEM_WORDS];
        const uint32_t r0 = e[0], r1 = e[1];
        const uint32_t dlc = (r1 >> ELEM1_DLC_SHIFT) & 0xFu;
        if ((r0 & (ELEM0_XTD | ELEM0_RTR)) != 0u || (r1 & ELEM1_FDF) != 0u || dlc > 8u) {
            dev->stats.rx_bad++;
            continue;
        }
        const uint32_t head = dev->rx_head;
        if (head - dev->rx_tail >= FDCAN_RX_RING) {
            dev->stats.rx_overruns++;
            continue;
        }
        fw_can_frame *f = &dev->rx[head % FDCAN_RX_RING];
        f->id = (r0 >> ELEM0_STDID_SHIFT) & 0x7FFu;
        f->dlc = (uint8_t)dlc;
        const uint32_t w2 = e[2], w3 = e[3];
        for (uint32_t b = 0; b < 8u; b++) {
            f->data[b] = (uint8_t)((b < 4u ? w2 >> (8u * b) : w3 >> (8u * (b - 4u))) & 0xFFu);
        }
        __asm__ volatile("" ::: "memory"); /* frame complete before the consumer sees it */
        dev->rx_head = head + 1u;
        dev->stats.rx_frames++;
    }
    if (fill != 0u) {
        /* Acknowledging the last element read releases it and every one before it. */
        reg_wr(dev, FDCAN_RXF0A, idx);
    }
}

void fdcan_isr(fdcan_dev *dev)
{
    const uint32_t ir = reg_rd(dev, FDCAN_IR);
    reg_wr(dev, FDCAN_IR, ir & (FDCAN_IR_RF0N | FDCAN_IR_RF0L | FDCAN_IR_TC | FDCAN_IR_BO));
    if ((ir & (FDCAN_IR_RF0N | FDCAN_IR_RF0L)) != 0u) {
        rx_drain(dev);
    }
    if ((ir & FDCAN_IR_BO) != 0u && (reg_rd(dev, FDCAN_PSR) & FDCAN_PSR_BO) != 0u) {
        /* Bus-off put the controller into INIT; clearing it starts the standard recovery
         * (128 x 11 recessive bits) in hardware. */
        dev->stats.bus_off++;
        reg_wr(dev, FDCAN_CCCR, reg_rd(dev, FDCAN_CCCR) & ~FDCAN_CCCR_INIT);
    }
    /* TC needs no work here: taking the interrupt woke the main loop, which refills. */
}

void fdcan_tx_kick(fdcan_dev *dev)
{
    const uint32_t s = reg_rd(dev, FDCAN_TXFQS);
    if ((s & FDCAN_TXFQS_TFQF) != 0u) {
        return;
    }
    uint32_t free_n = s & FDCAN_TXFQS_TFFL_MASK;
    const uint32_t put = (s >> FDCAN_TXFQS_TFQPI_SHIFT) & 0x3u;
    if (free_n > FDCAN_TX_FIFO_DEPTH || put >= FDCAN_TX_FIFO_DEPTH) {
        return; /* not a state the controller reports; send nothing rather than overwrite */
    }
    uint32_t add = 0u;
    for (uint32_t k = 0; k < free_n && dev->tx_tail != dev->tx_head; k++) {
        const uint32_t idx = (put + k) % FDCAN_TX_FIFO_DEPTH;
        const fw_can_frame *f = &dev->tx[dev->tx_tail % FDCAN_TX_RING];
        volatile uint32_t *e = &dev->mram[FDCAN_MRAM_TXBUF + idx * FDCAN_ELEM_WORDS];
        uint32_t w2 = 0u, w3 = 0u;
        for (uint32_t b = 0; b < 4u; b++) {
            w2 |= (uint32_t)f->data[b] << (8u * b);
            w3 |= (uint32_t)f->data[b + 4u] << (8u * b);
        }
        e[0] = (f->id & 0x7FFu) << ELEM0_STDID_SHIFT;
        e[1] = (uint32_t)f->dlc << ELEM1_DLC_SHIFT; /* classical, no event FIFO entry */
        e[2] = w2;
        e[3] = w3;
        add |= 1u << idx;
        dev->tx_tail++;
        dev->stats.tx_frames++;
    }
    if (add != 0u) {
        /* One write may add several requests (M_CAN TXBAR); FIFO mode sends them in order. */
        reg_wr(dev, FDCAN_TXBAR, add);
    }
}

fw_hal_status fdcan_send(fdcan_dev *dev, const fw_can_frame *frame)
{
    if (frame->id > 0x7FFu || frame->dlc > 8u) {
        return FW_HAL_ERROR;
    }
    if (dev->tx_head - dev->tx_tail >= FDCAN_TX_RING) {
        fdcan_tx_kick(dev); /* maybe the hardware has room by now */
        if (dev->tx_head - dev->tx_tail >= FDCAN_TX_RING) {
            dev->stats.tx_busy++;
            return FW_HAL_BUSY;
        }
    }
    fw_can_frame *slot = &dev->tx[dev->tx_head % FDCAN_TX_RING];
    *slot = *frame;
    for (uint32_t b = frame->dlc; b < 8u; b++) {
        slot->data[b] = 0u; /* bytes past the DLC are not sent, but keep them defined */
    }
    dev->tx_head++;
    fdcan_tx_kick(dev);
    return FW_HAL_OK;
}

fw_hal_status fdcan_recv(fdcan_dev *dev, fw_can_frame *frame, uint32_t *overruns)
{
    if (overruns != NULL) {
        /* Read once, through volatile: the ISR adds to it. */
        const uint32_t total = *(volatile const uint32_t *)&dev->stats.rx_overruns;
        *overruns = total - dev->rx_overruns_reported;
        dev->rx_overruns_reported = total;
    }
    const uint32_t tail = dev->rx_tail;
    if (tail == dev->rx_head) {
        return FW_HAL_EMPTY;
    }
    *frame = dev->rx[tail % FDCAN_RX_RING];
    __asm__ volatile("" ::: "memory"); /* copy out before the slot is handed back */
    dev->rx_tail = tail + 1u;
    return FW_HAL_OK;
}
