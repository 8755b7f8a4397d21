/*
 * puma560.c - Unimation PUMA 560, standard (distal) DH.
 *
 * Source of every number below: the parameter set of P. Corke and
 * B. Armstrong-Helouvry, "A search for consensus among model parameters
 * reported for the PUMA 560 robot", Proc. IEEE ICRA 1994, pp. 1608-1613,
 * as tabulated in P. Corke's Robotics Toolbox for MATLAB (mdl_puma560.m,
 * "params of 8/95"), which is based on B. Armstrong, O. Khatib, J. Burdick,
 * "The explicit dynamic model and inertial parameters of the PUMA 560 arm",
 * Proc. IEEE ICRA 1986. Joint limits there are from Wang & Chen, IEEE
 * Trans. Robotics and Automation 7(4), 1991. Frames: DH frame 0 is the base
 * frame (z up along joint 1); q = 0 is the toolbox's "qz" (L-shaped) pose.
 *
 * Link inertias are about the centre of mass, in DH frame i (the toolbox's
 * [Lxx Lyy Lzz] with zero products, here in mdyn's ixx ixy ixz iyy iyz izz
 * order). Two published values violate the physical-consistency condition
 * that mdyn_model_check enforces (principal moments obey the triangle
 * inequality), and are changed as little as possible:
 * - link 1 (mass 0): only Iyy = 0.35 (about joint 1's axis, which is y of
 *   DH frame 1) is published. Ixx = Izz = 0.175 are added; link 1 only ever
 *   rotates about that axis, so they change no torque or mass-matrix entry.
 * - link 3: Iyy = 0.086 > Ixx + Izz = 0.066 + 0.0125. Izz (about the
 *   forearm's long axis, the smallest and least certain moment) is raised to
 *   0.020 = Iyy - Ixx, the nearest consistent value.
 *
 * Motor terms (also from that set, all at the motor side): rotor inertia
 * Jm, gear ratio G, viscous friction B, Coulomb friction Tc = [Tc+, Tc-].
 * Reflected to the joint: armature Jm G^2, viscous B G^2, and Coulomb
 * |G| (|Tc+| + |Tc-|) / 2 (mdyn's Coulomb term is symmetric; the published
 * asymmetry is averaged).
 */
#include "dh_util.h"

#include <stddef.h>

#define PUMA_N 6
#define PI_2 MDYN_REAL_C(1.5707963267948966)

/* Joint-side friction and limits of one joint, reflected from the motor-
 * side parameters at compile time (in double, so that every build, fixed
 * point included, gets them to the last bit of its type). */
typedef struct puma_motor {
    mdyn_real armature; /* jm g^2, kg m^2 */
    mdyn_real viscous;  /* b g^2, N m s/rad */
    mdyn_real coulomb;  /* (|tc+| + |tc-|) / 2 |g|, N m */
    mdyn_real q_min;    /* rad */
    mdyn_real q_max;
} puma_motor;

#define ABS_D(x) (((x) < 0.0) ? -(x) : (x))
#define DEG_D 0.017453292519943295
/* jm: rotor inertia kg m^2; g: gear ratio (sign: motor direction); b:
 * viscous friction N m s/rad at the motor; tcp, tcn: Coulomb friction N m
 * at the motor in the two directions (Corke & Armstrong-Helouvry 1994);
 * q_min, q_max: deg (Wang & Chen 1991). */
#define PUMA_MOTOR(jm, g, b, tcp, tcn, qmin, qmax)                                                        \
    {                                                                                                     \
        MDYN_REAL_CE((jm) * (g) * (g)), MDYN_REAL_CE((b) * (g) * (g)),                                    \
            MDYN_REAL_CE(0.5 * (ABS_D(tcp) + ABS_D(tcn)) * ABS_D(g)), MDYN_REAL_CE((qmin) * DEG_D),       \
            MDYN_REAL_CE((qmax) * DEG_D)                                                                  \
    }

int mdyn_model_puma560(mdyn_model *m)
{
    /*                {type, a, alpha, d, theta}, mass, com (DH frame i), inertia about com */
    static const mdyn_dh_link links[PUMA_N] = {
        /* link 1: d = 0, a = 0, alpha = pi/2; m = 0; I = diag(0, 0.35, 0) published, see above */
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0), PI_2, MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(0.0),
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         {MDYN_REAL_C(0.175), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.35), MDYN_REAL_C(0.0),
          MDYN_REAL_C(0.175)}},
        /* link 2: a = 0.4318, alpha = 0; m = 17.4; r = (-0.3638, 0.006, 0.2275); I = diag(0.13, 0.524, 0.539)
         */
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.4318), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(17.4),
         {MDYN_REAL_C(-0.3638), MDYN_REAL_C(0.006), MDYN_REAL_C(0.2275)},
         {MDYN_REAL_C(0.13), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.524), MDYN_REAL_C(0.0),
          MDYN_REAL_C(0.539)}},
        /* link 3: d = 0.15005, a = 0.0203, alpha = -pi/2; m = 4.8; r = (-0.0203, -0.0141, 0.070);
         * I = diag(0.066, 0.086, 0.0125) published, Izz raised to 0.020 (see above) */
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0203), MDYN_REAL_C(-1.5707963267948966), MDYN_REAL_C(0.15005), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(4.8),
         {MDYN_REAL_C(-0.0203), MDYN_REAL_C(-0.0141), MDYN_REAL_C(0.070)},
         {MDYN_REAL_C(0.066), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.086), MDYN_REAL_C(0.0),
          MDYN_REAL_C(0.020)}},
        /* link 4: d = 0.4318, alpha = pi/2; m = 0.82; r = (0, 0.019, 0); I = diag(1.8e-3, 1.3e-3, 1.8e-3) */
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0), PI_2, MDYN_REAL_C(0.4318), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(0.82),
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.019), MDYN_REAL_C(0.0)},
         {MDYN_REAL_C(1.8e-3), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(1.3e-3), MDYN_REAL_C(0.0),
          MDYN_REAL_C(1.8e-3)}},
        /* link 5: alpha = -pi/2; m = 0.34; r = 0; I = diag(0.3e-3, 0.4e-3, 0.3e-3) */
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0), MDYN_REAL_C(-1.5707963267948966), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(0.34),
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         {MDYN_REAL_C(0.3e-3), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.4e-3), MDYN_REAL_C(0.0),
          MDYN_REAL_C(0.3e-3)}},
        /* link 6: alpha = 0; m = 0.09; r = (0, 0, 0.032); I = diag(0.15e-3, 0.15e-3, 0.04e-3) */
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(0.09),
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.032)},
         {MDYN_REAL_C(0.15e-3), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.15e-3), MDYN_REAL_C(0.0),
          MDYN_REAL_C(0.04e-3)}},
    };
    /*      Jm,      G,         B,       Tc+,       Tc-,       qlim (deg) */
    static const puma_motor motors[PUMA_N] = {
        PUMA_MOTOR(200e-6, -62.6111, 1.48e-3, 0.395, -0.435, -160.0, 160.0),
        PUMA_MOTOR(200e-6, 107.815, 0.817e-3, 0.126, -0.071, -45.0, 225.0),
        PUMA_MOTOR(200e-6, -53.7063, 1.38e-3, 0.132, -0.105, -225.0, 45.0),
        PUMA_MOTOR(33e-6, 76.0364, 71.2e-6, 11.2e-3, -16.9e-3, -110.0, 170.0),
        PUMA_MOTOR(33e-6, 71.923, 82.6e-6, 9.26e-3, -14.5e-3, -100.0, 100.0),
        PUMA_MOTOR(33e-6, 76.686, 36.7e-6, 3.96e-3, -10.5e-3, -266.0, 266.0),
    };
    int rc;
    int i;
    if (m == NULL) {
        return MDYN_ERR_NULL;
    }
    rc = mdyni_models_build_dh(m, MDYN_DH_STANDARD, links, PUMA_N);
    for (i = 0; (i < PUMA_N) && (rc == MDYN_OK); ++i) {
        const puma_motor *mo = &motors[i];
        rc = mdyn_model_set_armature(m, i, mo->armature);
        if (rc == MDYN_OK) {
            rc = mdyn_model_set_friction(m, i, mo->viscous, mo->coulomb, MDYN_DEFAULT_COULOMB_VELOCITY);
        }
        if (rc == MDYN_OK) {
            rc = mdyn_model_set_limits(m, i, mo->q_min, mo->q_max, MDYN_NO_LIMIT, MDYN_NO_LIMIT);
        }
    }
    if (rc != MDYN_OK) {
        mdyn_model_init(m);
    }
    return rc;
}
