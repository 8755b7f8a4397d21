/*
 * ur5e.c - Universal Robots UR5e, standard (distal) DH.
 *
 * Sources:
 * - DH parameters, link masses and centres of mass (in DH frame i): Universal
 *   Robots, "DH parameters for calculations of kinematics and dynamics"
 *   (universal-robots.com support article, UR5e table). UR states there that
 *   it publishes no UR5e inertia matrices (negligible at this size).
 * - Inertia tensors about the centre of mass, axes of DH frame i: UR's ROS 2
 *   description, Universal_Robots_ROS2_Description,
 *   config/ur5e/physical_parameters.yaml ("tensor"; its "rotation" entries
 *   map the URDF link frames onto the DH frames, in which these tensors are
 *   given).
 * - Limits: the same description's config/ur5e/joint_limits.yaml (and the
 *   UR5e data sheet): +-2 pi rad, pi rad/s, 150 N m (joints 1-3, size-3
 *   joints) and 28 N m (joints 4-6, size-1 joints).
 * Frames: DH frame 0 is the base frame (z up along joint 1), q = 0 the DH
 * zero pose (arm stretched out along -x of the base at the shoulder height).
 */
#include "dh_util.h"

#include <stddef.h>

#define UR_N 6
#define PI_2 MDYN_REAL_C(1.5707963267948966)
#define TWO_PI MDYN_REAL_C(6.283185307179586)
#define PI MDYN_REAL_C(3.141592653589793)

int mdyn_model_ur5e(mdyn_model *m)
{
    /* {type, a, alpha, d, theta}, mass, com in DH frame i, inertia about com (ixx ixy ixz iyy iyz izz) */
    static const mdyn_dh_link links[UR_N] = {
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0), PI_2, MDYN_REAL_C(0.1625), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(3.761),
         {MDYN_REAL_C(0.0), MDYN_REAL_C(-0.02561), MDYN_REAL_C(0.00193)},
         {MDYN_REAL_C(0.00700210), MDYN_REAL_C(0.00000073), MDYN_REAL_C(-0.00001053), MDYN_REAL_C(0.00648091),
          MDYN_REAL_C(0.00049994), MDYN_REAL_C(0.00657286)}},
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(-0.425), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(8.058),
         {MDYN_REAL_C(0.2125), MDYN_REAL_C(0.0), MDYN_REAL_C(0.11336)},
         {MDYN_REAL_C(0.01505885), MDYN_REAL_C(-0.00005400), MDYN_REAL_C(0.00000563), MDYN_REAL_C(0.33388086),
          MDYN_REAL_C(-0.00000181), MDYN_REAL_C(0.33247207)}},
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(-0.3922), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(2.846),
         {MDYN_REAL_C(0.15), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0265)},
         {MDYN_REAL_C(0.00399632), MDYN_REAL_C(-0.00001365), MDYN_REAL_C(0.00137272), MDYN_REAL_C(0.07879254),
          MDYN_REAL_C(-0.00000660), MDYN_REAL_C(0.07848510)}},
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0), PI_2, MDYN_REAL_C(0.1333), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(1.37),
         {MDYN_REAL_C(0.0), MDYN_REAL_C(-0.0018), MDYN_REAL_C(0.01634)},
         {MDYN_REAL_C(0.00165491), MDYN_REAL_C(-0.00000282), MDYN_REAL_C(-0.00000438),
          MDYN_REAL_C(0.00135962), MDYN_REAL_C(0.00010157), MDYN_REAL_C(0.00126279)}},
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0), MDYN_REAL_C(-1.5707963267948966), MDYN_REAL_C(0.0997), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(1.3),
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0018), MDYN_REAL_C(0.01634)},
         {MDYN_REAL_C(0.00135617), MDYN_REAL_C(-0.00000274), MDYN_REAL_C(0.00000444), MDYN_REAL_C(0.00127827),
          MDYN_REAL_C(-0.00005048), MDYN_REAL_C(0.00096614)}},
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0996), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(0.365),
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(-0.001159)},
         {MDYN_REAL_C(0.00018694), MDYN_REAL_C(0.00000006), MDYN_REAL_C(-0.00000017), MDYN_REAL_C(0.00018908),
          MDYN_REAL_C(-0.00000092), MDYN_REAL_C(0.00025756)}},
    };
    static const mdyn_real tau_max[UR_N] = {MDYN_REAL_C(150.0), MDYN_REAL_C(150.0), MDYN_REAL_C(150.0),
                                            MDYN_REAL_C(28.0),  MDYN_REAL_C(28.0),  MDYN_REAL_C(28.0)};
    int rc;
    int i;
    if (m == NULL) {
        return MDYN_ERR_NULL;
    }
    rc = mdyni_models_build_dh(m, MDYN_DH_STANDARD, links, UR_N);
    for (i = 0; (i < UR_N) && (rc == MDYN_OK); ++i) {
        rc = mdyn_model_set_limits(m, i, MDYN_REAL_C(-6.283185307179586), TWO_PI, PI, tau_max[i]);
    }
    if (rc != MDYN_OK) {
        mdyn_model_init(m);
    }
    return rc;
}
