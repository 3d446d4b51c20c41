/* Time-to-contact stiffness schedule (impedance.schedule = ttc; issue 15 item 2): soften for an
 * obstacle that is coming, not for one that is merely near.
 *
 * Per link, every cycle: the closest obstacle distance d (host/perception, ToF at 50 Hz with noise
 * and dropouts, capacitive detections as near virtual points) goes into a window of the last
 * IMP_TTC_WIN cycles; the closing speed v = -dd/dt is the least-squares slope of the window's
 * valid samples (robust to the 50 Hz steps and the noise: a line through ~5 ToF updates). The
 * rate is known when the window holds at least min_valid valid samples, and for hold_s after
 * that (the last estimate is kept): an obstacle at the edge of the ToF cones flickers in and out
 * of view for tens of ms at a time, and forgetting its rate at each gap would hand it to the
 * distance map each time it reappears. Older than hold_s, the rate is unknown.
 *
 * What drives the stiffness map (imp_kmap) for link l, as an equivalent distance:
 *   - rate unknown, or d <= near_field_m (the capacitive near field, and anything this close):
 *     d itself -- the distance map is the floor;
 *   - closing (v > v_min_m_s): tau = d / v, mapped linearly from tau_far_s (-> the map's d_far,
 *     K_max) to tau_near_s (-> the map's d_near, K_min), so K reaches K_min tau_near_s before
 *     the predicted contact (the fall slew takes (K_max - K_min)/k_fall, 5 ms by default);
 *   - not closing (receding, passing tangentially, still): the map's d_far (K_max).
 * Then imp_kmap_joint_dist and the map as for the distance schedule.
 *
 * Style: settings, workspace (fixed size), output; process(..., dt_us), no heap, bounded loops. */
#ifndef HOST_IMPEDANCE_IMP_TTC_H
#define HOST_IMPEDANCE_IMP_TTC_H

#include <stdint.h>

#include "host/impedance/imp_defs.h"
#include "host/impedance/imp_kmap.h"

#define IMP_TTC_WIN 100u /* cycles in the rate window: 0.1 s at 1 kHz */

typedef struct {
    double tau_far_s;    /* predicted time to contact at and beyond which K = K_max (0.4 s) */
    double tau_near_s;   /* ... at and below which K = K_min (0.15 s) */
    double v_min_m_s;    /* closing slower than this is not closing (0.1 m/s) */
    double near_field_m; /* at or below this distance the map rules (0.05 m) */
    uint32_t min_valid;  /* valid samples in the window for a known rate (50) */
    double hold_s;       /* how long the last estimate stands in for a thin window (0.3 s) */
} imp_ttc_settings;

typedef struct {
    double d_m[IMP_NJ][IMP_TTC_WIN]; /* per link, ring buffer of distances */
    uint8_t ok[IMP_NJ][IMP_TTC_WIN]; /* sample valid (finite) */
    uint32_t head;                   /* next slot */
    uint32_t filled;                 /* slots written, up to IMP_TTC_WIN */
    double last_v_m_s[IMP_NJ];       /* the last estimate from a full enough window */
    double last_age_s[IMP_NJ];       /* its age (INFINITY: none yet) */
} imp_ttc_ws;

typedef struct {
    double closing_m_s[IMP_NJ]; /* -dd/dt per link (m/s, > 0 closing); NAN when unknown */
    double ttc_s[IMP_NJ];       /* d / v while closing, else INFINITY; NAN when unknown */
    double dist_eff_m[IMP_NJ];  /* the equivalent distance that drives the map */
} imp_ttc_out;

void imp_ttc_settings_default(imp_ttc_settings *s);
/* 0, or -1 with the reason in why (names the field). */
int imp_ttc_settings_check(const imp_ttc_settings *s, char *why, uint32_t why_len);
void imp_ttc_init(imp_ttc_ws *ws);
/* One cycle: dist_link_m (7; +INFINITY: nothing sensed), the map whose d_far / d_near the
 * schedule maps to. */
void imp_ttc_process(const imp_ttc_settings *s, const imp_kmap *map, imp_ttc_ws *ws,
                     const double dist_link_m[IMP_NJ], imp_ttc_out *out, uint32_t dt_us);

#endif
