/*
 * mit_arm3.c - a small 3-DOF arm of mdyn's own definition, the default robot
 * of the CAN demo, driven by three MIT-mode actuators of the MIT Mini
 * Cheetah type.
 *
 * Geometry and masses are this project's design values (not a product):
 * base yaw joint 0.10 m above the base origin, shoulder 0.06 m above it,
 * upper arm 0.25 m and forearm 0.20 m, both along +x at q = 0 (horizontal),
 * so the largest gravity torque is at q = 0: about 2.7 N m at the shoulder.
 * The actuator figures follow the Mini Cheetah actuator as published by
 * B. Katz, J. Di Carlo, S. Kim, "Mini Cheetah: a platform for pushing the
 * limits of dynamic quadruped control", IEEE ICRA 2019: 0.48 kg per
 * actuator (carried by the links below: the elbow actuator sits at the end
 * of the upper arm), 6:1 reduction, 17 N m peak torque (tau_max).
 * Assumed, not published: rotor inertia 6e-5 kg m^2 (armature 6^2 x 6e-5 =
 * 2.16e-3 kg m^2), 30 rad/s speed limit, +-2.6 rad range, and the friction.
 */
#include "mdyn/mdyn_models.h"

#include <stddef.h>

#define EYE                                                                                                  \
    {                                                                                                        \
        MDYN_REAL_C(1.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(1.0),            \
            MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(1.0)                           \
    }
#define ARMATURE MDYN_REAL_C(2.16e-3)
#define VISCOUS MDYN_REAL_C(0.02)
#define COULOMB MDYN_REAL_C(0.1)
#define VC MDYN_REAL_C(0.01)
#define QLIM MDYN_REAL_C(2.6)
#define QDMAX MDYN_REAL_C(30.0)
#define TAUMAX MDYN_REAL_C(17.0)

int mdyn_model_mit_arm3(mdyn_model *m)
{
    static const mdyn_joint_desc rows[3] = {
        /* base yaw: shoulder bracket + shoulder actuator, 0.60 kg */
        {"base_yaw",
         -1,
         MDYN_JOINT_REVOLUTE,
         EYE,
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.10)},
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(1.0)},
         MDYN_REAL_C(0.60),
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.03)},
         {MDYN_REAL_C(8.0e-4), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(8.0e-4), MDYN_REAL_C(0.0),
          MDYN_REAL_C(6.0e-4)},
         ARMATURE,
         VISCOUS,
         COULOMB,
         VC,
         MDYN_REAL_C(-2.6),
         QLIM,
         QDMAX,
         TAUMAX},
        /* shoulder pitch: upper-arm tube (0.32 kg) + elbow actuator (0.48 kg) at its end */
        {"shoulder_pitch",
         0,
         MDYN_JOINT_REVOLUTE,
         EYE,
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.06)},
         {MDYN_REAL_C(0.0), MDYN_REAL_C(1.0), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(0.80),
         {MDYN_REAL_C(0.20), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         {MDYN_REAL_C(6.0e-4), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(4.0e-3), MDYN_REAL_C(0.0),
          MDYN_REAL_C(4.0e-3)},
         ARMATURE,
         VISCOUS,
         COULOMB,
         VC,
         MDYN_REAL_C(-2.6),
         QLIM,
         QDMAX,
         TAUMAX},
        /* elbow pitch: forearm tube + small end effector, 0.30 kg */
        {"elbow_pitch",
         1,
         MDYN_JOINT_REVOLUTE,
         EYE,
         {MDYN_REAL_C(0.25), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         {MDYN_REAL_C(0.0), MDYN_REAL_C(1.0), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(0.30),
         {MDYN_REAL_C(0.12), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         {MDYN_REAL_C(2.0e-4), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(1.2e-3), MDYN_REAL_C(0.0),
          MDYN_REAL_C(1.2e-3)},
         ARMATURE,
         VISCOUS,
         COULOMB,
         VC,
         MDYN_REAL_C(-2.6),
         QLIM,
         QDMAX,
         TAUMAX},
    };
    return mdyn_model_from_desc(m, NULL, rows, 3);
}
