/*
 * panda.c - Franka Emika Panda, modified (proximal, Craig) DH.
 *
 * Sources:
 * - Kinematics (modified DH) and joint limits (position, velocity, torque):
 *   Franka Emika, "Robot and interface specifications" of the Franka Control
 *   Interface documentation (frankaemika.github.io/docs). The DH frames are
 *   the link frames of Franka's URDF (franka_description), so the URDF and
 *   this model share every link frame.
 * - Dynamic parameters (mass, centre of mass and inertia about the centre of
 *   mass, in link frame i): C. Gaz, M. Cognetti, A. Oliva, P. Robuffo
 *   Giordano, A. De Luca, "Dynamic identification of the Franka Emika Panda
 *   robot with retrieval of feasible parameters using penalty-based
 *   optimization", IEEE Robotics and Automation Letters 4(4), 2019,
 *   pp. 4147-4154, and its supplementary material. The robot was
 *   identified without the hand: add it as a payload or fixed body.
 *   The z component of link 1's centre of mass does not enter the dynamics
 *   (link 1 only turns about z) and is not identifiable; -0.04762 m is the
 *   value adopted by franka_description.
 * - Friction: Gaz et al. identify tau_f = phi1 / (1 + exp(-phi2 (qd + phi3)))
 *   - phi1 / (1 + exp(-phi2 phi3)) per joint; a sigmoid with an offset has no
 *   viscous + symmetric Coulomb equivalent, so the model sets no friction.
 *   Their values (phi1, phi2, phi3), joints 1..7: (0.54615, 5.1181, 0.039533),
 *   (0.87224, 9.0657, 0.025882), (0.64068, 10.136, -0.04607),
 *   (1.2794, 5.5903, 0.036194), (0.83904, 8.3469, 0.026226),
 *   (0.30301, 17.133, -0.021047), (0.56489, 10.336, 0.0035526).
 * Frames: DH frame 0 (= panda_link0) is the base frame, z up; q = 0 the
 * DH zero pose (arm straight up).
 */
#include "dh_util.h"

#include <stddef.h>

#define PANDA_N 7
#define PI_2 MDYN_REAL_C(1.5707963267948966)

int mdyn_model_panda(mdyn_model *m)
{
    /* {type, a_{i-1}, alpha_{i-1}, d_i, theta_i}, mass, com (frame i), inertia about com */
    static const mdyn_dh_link links[PANDA_N] = {
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.333), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(4.970684),
         {MDYN_REAL_C(3.875e-03), MDYN_REAL_C(2.081e-03), MDYN_REAL_C(-4.762e-02)},
         {MDYN_REAL_C(7.0337e-01), MDYN_REAL_C(-1.3900e-04), MDYN_REAL_C(6.7720e-03), MDYN_REAL_C(7.0661e-01),
          MDYN_REAL_C(1.9169e-02), MDYN_REAL_C(9.1170e-03)}},
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0), MDYN_REAL_C(-1.5707963267948966), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(0.646926),
         {MDYN_REAL_C(-3.141e-03), MDYN_REAL_C(-2.872e-02), MDYN_REAL_C(3.495e-03)},
         {MDYN_REAL_C(7.9620e-03), MDYN_REAL_C(-3.9250e-03), MDYN_REAL_C(1.0254e-02), MDYN_REAL_C(2.8110e-02),
          MDYN_REAL_C(7.0400e-04), MDYN_REAL_C(2.5995e-02)}},
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0), PI_2, MDYN_REAL_C(0.316), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(3.228604),
         {MDYN_REAL_C(2.7518e-02), MDYN_REAL_C(3.9252e-02), MDYN_REAL_C(-6.6502e-02)},
         {MDYN_REAL_C(3.7242e-02), MDYN_REAL_C(-4.7610e-03), MDYN_REAL_C(-1.1396e-02),
          MDYN_REAL_C(3.6155e-02), MDYN_REAL_C(-1.2805e-02), MDYN_REAL_C(1.0830e-02)}},
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0825), PI_2, MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(3.587895),
         {MDYN_REAL_C(-5.317e-02), MDYN_REAL_C(1.04419e-01), MDYN_REAL_C(2.7454e-02)},
         {MDYN_REAL_C(2.5853e-02), MDYN_REAL_C(7.7960e-03), MDYN_REAL_C(-1.3320e-03), MDYN_REAL_C(1.9552e-02),
          MDYN_REAL_C(8.6410e-03), MDYN_REAL_C(2.8323e-02)}},
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(-0.0825), MDYN_REAL_C(-1.5707963267948966), MDYN_REAL_C(0.384), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(1.225946),
         {MDYN_REAL_C(-1.1953e-02), MDYN_REAL_C(4.1065e-02), MDYN_REAL_C(-3.8437e-02)},
         {MDYN_REAL_C(3.5549e-02), MDYN_REAL_C(-2.1170e-03), MDYN_REAL_C(-4.0370e-03),
          MDYN_REAL_C(2.9474e-02), MDYN_REAL_C(2.2900e-04), MDYN_REAL_C(8.6270e-03)}},
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.0), PI_2, MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(1.666555),
         {MDYN_REAL_C(6.0149e-02), MDYN_REAL_C(-1.4117e-02), MDYN_REAL_C(-1.0517e-02)},
         {MDYN_REAL_C(1.9640e-03), MDYN_REAL_C(1.0900e-04), MDYN_REAL_C(-1.1580e-03), MDYN_REAL_C(4.3540e-03),
          MDYN_REAL_C(3.4100e-04), MDYN_REAL_C(5.4330e-03)}},
        {{MDYN_JOINT_REVOLUTE, MDYN_REAL_C(0.088), PI_2, MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         MDYN_REAL_C(7.35522e-01),
         {MDYN_REAL_C(1.0517e-02), MDYN_REAL_C(-4.252e-03), MDYN_REAL_C(6.1597e-02)},
         {MDYN_REAL_C(1.2516e-02), MDYN_REAL_C(-4.2800e-04), MDYN_REAL_C(-1.1960e-03),
          MDYN_REAL_C(1.0027e-02), MDYN_REAL_C(-7.4100e-04), MDYN_REAL_C(4.8150e-03)}},
    };
    /* Franka specifications: q_min, q_max (rad), qd_max (rad/s), tau_max (N m). */
    static const mdyn_real limits[PANDA_N][4] = {
        {MDYN_REAL_C(-2.8973), MDYN_REAL_C(2.8973), MDYN_REAL_C(2.1750), MDYN_REAL_C(87.0)},
        {MDYN_REAL_C(-1.7628), MDYN_REAL_C(1.7628), MDYN_REAL_C(2.1750), MDYN_REAL_C(87.0)},
        {MDYN_REAL_C(-2.8973), MDYN_REAL_C(2.8973), MDYN_REAL_C(2.1750), MDYN_REAL_C(87.0)},
        {MDYN_REAL_C(-3.0718), MDYN_REAL_C(-0.0698), MDYN_REAL_C(2.1750), MDYN_REAL_C(87.0)},
        {MDYN_REAL_C(-2.8973), MDYN_REAL_C(2.8973), MDYN_REAL_C(2.6100), MDYN_REAL_C(12.0)},
        {MDYN_REAL_C(-0.0175), MDYN_REAL_C(3.7525), MDYN_REAL_C(2.6100), MDYN_REAL_C(12.0)},
        {MDYN_REAL_C(-2.8973), MDYN_REAL_C(2.8973), MDYN_REAL_C(2.6100), MDYN_REAL_C(12.0)},
    };
    int rc;
    int i;
    if (m == NULL) {
        return MDYN_ERR_NULL;
    }
    rc = mdyni_models_build_dh(m, MDYN_DH_MODIFIED, links, PANDA_N);
    for (i = 0; (i < PANDA_N) && (rc == MDYN_OK); ++i) {
        rc = mdyn_model_set_limits(m, i, limits[i][0], limits[i][1], limits[i][2], limits[i][3]);
    }
    if (rc != MDYN_OK) {
        mdyn_model_init(m);
    }
    return rc;
}
