/* Robot model constants of the KUKA LBR iiwa 7 R800 as the controller knows it.
 *
 * One const model struct (MuJoCo-style "model"): the link-frame chain, limits and inertials of
 * docs/CONVENTIONS.md, which are those of the lbr_fri_ros2_stack iiwa7 URDF. The controller's
 * model never includes the payload (it exists only in the plant).
 *
 * Frame indices used throughout host/kin: 0 = base (link 0), 1..7 = link i (joint Ai turns link i
 * relative to link i-1), 8 = flange (fixed to link 7). Joint index j = 0..6 is joint A(j+1).
 */
#ifndef HOST_KIN_KIN_MODEL_H
#define HOST_KIN_KIN_MODEL_H

#include <stdint.h>

#define KIN_NJ     7u /* joints */
#define KIN_NLINK  8u /* links with inertia: 0 (base) .. 7 */
#define KIN_NFRAME 9u /* frames: base, links 1..7, flange */
#define KIN_FLANGE 8u /* frame index of the flange */

typedef struct {
    double mass_kg;
    double com_m[3];        /* centre of mass in the link frame */
    double inertia_kgm2[6]; /* about the COM, link-frame axes: ixx, iyy, izz, ixy, ixz, iyz */
} kin_inertial;

typedef struct {
    /* origin_m[j]: origin of frame j+1 in frame j at q = 0 (joint A(j+1)); origin_m[7]: flange in
     * link 7. All frames have the base orientation at q = 0, so no fixed rotations are needed. */
    double origin_m[KIN_NJ + 1u][3];
    double axis[KIN_NJ][3]; /* unit joint axis in the child frame */
    double q_min_rad[KIN_NJ];
    double q_max_rad[KIN_NJ];
    double qd_max_rad_s[KIN_NJ]; /* symmetric velocity limit */
    double tau_max_nm[KIN_NJ];   /* symmetric torque limit */
    /* reflected rotor inertia of each drive (the plant's MuJoCo armature): not part of M(q)
     * (kin_mass_matrix is the links' alone, as the impedance law uses it); the effective mass
     * at a contact counts it (kin_effective_mass), since the rotors move with the links */
    double armature_kgm2[KIN_NJ];
    kin_inertial link[KIN_NLINK]; /* link 0 (fixed base) .. link 7 */
    double gravity_m_s2[3];       /* in the base frame; MuJoCo's default (0, 0, -9.81) */
} kin_model;

/* The iiwa 7 R800 model of docs/CONVENTIONS.md. */
extern const kin_model kin_iiwa7;

#endif
