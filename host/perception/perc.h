/* Proximity perception geometry (paper section III): cuff module poses from the one cuff
 * description (build/gen/cuff_geom.h) and the link poses of host/kin, ToF ranges and capacitive
 * detections to a point cloud in the base frame, and the closest point between that cloud and
 * each link's capsule, with the Jacobians the reactive QP (3) needs.
 *
 * Style: settings / model / data split; everything sized up front (32 modules, at most one ToF
 * point and one capacitive virtual point each), no heap, bounded loops. Malformed readings are
 * counted soft errors, never asserts; asserts guard our own invariants only. */
#ifndef HOST_PERCEPTION_PERC_H
#define HOST_PERCEPTION_PERC_H

#include <stdint.h>

#include "cuff_desc.h"
#include "host/kin/kin.h"

#define PERC_NMOD      CUFF_MODULES_TOTAL /* sensing modules, numbered cuff by cuff (32) */
#define PERC_NPTS      (2u * PERC_NMOD)   /* ToF point + capacitive virtual point per module */
#define PERC_NO_MODULE 0xFFu              /* pt_module of a point not from a cuff module */

typedef struct {
    /* ToF blind zone: shorter ranges are dropped (the capacitive part covers it) */
    double tof_min_m;
    double tof_max_m; /* ToF far limit (1 m): longer ranges mean "no target" */
    /* range of the virtual point a capacitive detection makes (section III-A) */
    double cap_range_m;
    double influence_m; /* J_a weights fall linearly from 1 at |s| = 0 to 0 at this distance */
} perc_settings;

/* Defaults (documented in docs/kinematics.md): ToF 0.04 .. 1.0 m, capacitive virtual points at
 * 0.04 m in front of the module, influence distance 0.3 m (where the stiffness map starts). */
void perc_settings_default(perc_settings *s);

/* Link collision geometry: a capsule = segment a..b (link frame) swept by a sphere. */
typedef struct {
    double a_m[3];
    double b_m[3];
    double radius_m;
} perc_capsule;

typedef struct {
    perc_capsule capsule[KIN_NJ];   /* links 1..7 at index 0..6 (the base cannot move away) */
    uint8_t mod_link[PERC_NMOD];    /* link (1..7) carrying module k */
    double mod_pos_m[PERC_NMOD][3]; /* module position, link frame */
    double mod_dir[PERC_NMOD][3];   /* unit viewing direction, link frame */
} perc_model;

/* Fill pm with the iiwa 7 capsules and the modules of proto/cuffs.json. Call once at start-up. */
void perc_model_init(perc_model *pm);

/* One module's reading of one cycle, as decoded from the cuff bus. */
typedef struct {
    double tof_range_m; /* ToF range along the viewing direction */
    uint8_t tof_valid;  /* firmware marks the range usable (else: no ToF point, not an error) */
    uint8_t cap_active; /* capacitive electrode above threshold */
} perc_reading;

enum { PERC_PT_TOF = 1, PERC_PT_CAP = 2, PERC_PT_EXT = 3 };

typedef struct {
    double mod_pos_w[PERC_NMOD][3]; /* module poses in the base frame this cycle */
    double mod_dir_w[PERC_NMOD][3];
    uint32_t n_pts;
    double pt_w[PERC_NPTS][3];     /* obstacle points, base frame */
    double pt_dir_w[PERC_NPTS][3]; /* viewing direction that produced the point (0 if none) */
    uint8_t pt_module[PERC_NPTS];  /* source module, or PERC_NO_MODULE */
    uint8_t pt_kind[PERC_NPTS];    /* PERC_PT_* */
    /* per-cycle counts */
    uint32_t n_bad;   /* soft errors: range NaN/inf or negative (an obstacle behind the sensor) */
    uint32_t n_blind; /* valid ranges inside the ToF blind zone, dropped */
    uint32_t n_no_target; /* valid ranges beyond tof_max_m: nothing seen */
    uint32_t n_full;      /* points refused because the cloud was full (external points only) */
} perc_cloud;

/* Module poses from link poses d (kin_forward at this cycle's q); cloud emptied. */
void perc_cloud_begin(const perc_model *pm, const kin_data *d, perc_cloud *pc);
/* Turn the 32 readings into points (after perc_cloud_begin, which placed the modules).
 * Returns the number of soft errors (malformed ranges) of this call. */
uint32_t perc_cloud_add_readings(const perc_settings *s, const perc_reading rd[PERC_NMOD],
                                 perc_cloud *pc);
/* Add one point from another source (e.g. a test or a scene model); 0 = ok, -1 = full/bad. */
int perc_cloud_add_point(perc_cloud *pc, const double p_w[3]);

typedef struct {
    uint8_t valid;        /* the cloud had a point, so the fields below are set */
    uint8_t inside;       /* that point is inside the capsule: |s| clamped to 0 */
    uint8_t on_axis;      /* the point is on the capsule axis: s_hat from the fallback rule */
    uint8_t pt;           /* index of the closest point in the cloud */
    double dist_m;        /* |s| >= 0, point to capsule surface */
    double s_hat[3];      /* unit, from the robot point c towards the obstacle */
    double c_w[3];        /* robot point on the capsule surface, base frame */
    double jc[3][KIN_NJ]; /* translational Jacobian of c as a point fixed on this link */
} perc_link_closest;

typedef struct {
    perc_link_closest link[KIN_NJ]; /* links 1..7 at index 0..6 */
    uint32_t nearest_link;          /* 1..7 with the smallest |s|; 0 when the cloud is empty */
    double min_dist_m;              /* that |s|; INFINITY when the cloud is empty */
    double wsum_m;                  /* sum over points of w_k |s_k| (|s_k|: to the nearest link) */
    double ja[KIN_NJ];              /* J_a (1 x 7): d(wsum)/dq with the weights w_k held fixed */
    uint32_t n_inside;              /* points inside some capsule */
} perc_result;

/* Closest points of the cloud to every link, and J_a (section III-B). */
void perc_closest(const perc_settings *s, const perc_model *pm, const kin_data *d,
                  const perc_cloud *pc, perc_result *res);

/* Distance from world point p to link `link`'s capsule (link 1..7), for the QP builder and tests:
 * fills one perc_link_closest as if p were the only point (pt = 0, jc included). */
void perc_point_to_link(const perc_model *pm, const kin_data *d, uint32_t link, const double p_w[3],
                        const double view_dir_w[3], perc_link_closest *out);

/* Everything perception needs for one control cycle: link poses (kin_forward at q_rad), module
 * poses, the point cloud from the 32 readings, closest points per link and J_a. Allocation-free;
 * this is the geometry part of the full-cycle benchmark. Returns the soft-error count. */
uint32_t perc_cycle(const perc_settings *s, const kin_model *km, const perc_model *pm,
                    const double q_rad[KIN_NJ], const perc_reading rd[PERC_NMOD], kin_data *d,
                    perc_cloud *pc, perc_result *res);

#endif
