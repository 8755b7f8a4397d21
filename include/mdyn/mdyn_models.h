/*
 * mdyn_models.h - bundled robot models, and the joint-table form in which
 * tools/urdf2mdyn writes generated ones.
 *
 * Every bundled model is a builder function `int mdyn_model_<name>(mdyn_model *m)`
 * that resets *m and fills it through the mdyn_model_* API, so the result
 * always passes mdyn_model_check(). The source of every parameter set is
 * cited next to the numbers in src/models/<name>.c; docs/models.md lists the
 * models, their conventions (base frame, q = 0 pose, gravity) and how they
 * compare with Pinocchio.
 *
 * Common contract of the builders:
 * - m must not be NULL (MDYN_ERR_NULL otherwise).
 * - Returns MDYN_OK, or the first error of the model API; on error *m is
 *   reset to an empty model (mdyn_model_init) so that a half-built model is
 *   never used. With the default MDYN_MAX_DOF = 8 every bundled model fits;
 *   a smaller MDYN_MAX_DOF gives MDYN_ERR_TOO_MANY_JOINTS.
 * - Build time only: O(n) with a few sin/cos per joint; no allocation.
 *   Stack: below 1 KB.
 */
#ifndef MDYN_MODELS_H
#define MDYN_MODELS_H

#include "mdyn_model.h"
#include "mdyn_dynamics.h"

/* Link-time configuration guard: the symbols carry the settings (mdyn_config.h). */
#define mdyn_frame_pose MDYN_CORE_API(mdyn_frame_pose)
#define mdyn_model_from_desc MDYN_CORE_API(mdyn_model_from_desc)
#define mdyn_model_lecture_point_mass MDYN_CORE_API(mdyn_model_lecture_point_mass)
#define mdyn_model_lecture_distributed MDYN_CORE_API(mdyn_model_lecture_distributed)
#define mdyn_model_puma560 MDYN_CORE_API(mdyn_model_puma560)
#define mdyn_model_ur5e MDYN_CORE_API(mdyn_model_ur5e)
#define mdyn_model_panda MDYN_CORE_API(mdyn_model_panda)
#define mdyn_model_mit_arm3 MDYN_CORE_API(mdyn_model_mit_arm3)
#define mdyn_model_by_name MDYN_CORE_API(mdyn_model_by_name)
#define mdyn_model_count MDYN_CORE_API(mdyn_model_count)
#define mdyn_model_name MDYN_CORE_API(mdyn_model_name)

/*
 * One joint and the body it moves, in the mdyn conventions of mdyn_model.h:
 * placement (rot, pos) in the parent's joint frame at q = 0, unit axis in the
 * joint frame, and the body's inertia in the joint frame (mass, centre of
 * mass, rotational inertia about the centre of mass as ixx ixy ixz iyy iyz
 * izz), already including every body welded to it by fixed joints.
 * coulomb_velocity 0 selects MDYN_DEFAULT_COULOMB_VELOCITY; limits use
 * MDYN_NO_LIMIT (and MDYN_NO_LOWER_LIMIT, = -MDYN_NO_LIMIT) for none.
 */
typedef struct mdyn_joint_desc {
    const char *name; /* joint name, for people and tools; may be NULL */
    int parent;       /* -1 or the index of an earlier row */
    mdyn_joint_type type;
    mdyn_real rot[9];
    mdyn_real pos[3];
    mdyn_real axis[3];
    mdyn_real mass;
    mdyn_real com[3];
    mdyn_real inertia[6];
    mdyn_real armature;
    mdyn_real viscous;
    mdyn_real coulomb;
    mdyn_real coulomb_velocity;
    mdyn_real q_min;
    mdyn_real q_max;
    mdyn_real qd_max;
    mdyn_real tau_max;
} mdyn_joint_desc;

/*
 * A named frame fixed on a link (a URDF tip link such as a tool flange):
 * its pose (rot: link <- frame, pos) in the joint frame of joint `joint`.
 * Pass pos as the point of mdyn_jacobian() to get the frame origin's
 * Jacobian; compose with mdyn_fk() for its pose.
 */
typedef struct mdyn_frame_desc {
    const char *name;
    int joint;
    mdyn_real rot[9];
    mdyn_real pos[3];
} mdyn_frame_desc;

/*
 * Pose of frame f in the base frame at q: R (base <- frame, row-major) and
 * p, i.e. mdyn_fk of f->joint composed with (f->rot, f->pos). Workspace and
 * failures as mdyn_fk (MDYN_ERR_NULL, MDYN_ERR_BAD_INDEX for a bad
 * f->joint, MDYN_ERR_NONFINITE_Q, ...). O(depth).
 */
int mdyn_frame_pose(const mdyn_model *m, mdyn_data *data, const mdyn_real *q, const mdyn_frame_desc *f,
                    mdyn_real R[9], mdyn_real p[3]);

/*
 * Resets m and builds it from `count` joint rows and a gravity vector (base
 * frame; NULL keeps the default (0, 0, -9.81)). Rows are applied in order
 * with mdyn_model_add_joint, _set_link_inertia, _set_armature,
 * _set_friction and _set_limits.
 * Returns MDYN_OK; MDYN_ERR_NULL (m or desc NULL); MDYN_ERR_BAD_ARG
 * (count < 1); MDYN_ERR_TOO_MANY_JOINTS (count > MDYN_MAX_DOF); or the first
 * error of those functions, with *m reset to an empty model. O(count).
 */
int mdyn_model_from_desc(mdyn_model *m, const mdyn_real gravity[3], const mdyn_joint_desc desc[], int count);

/*
 * The planar 2-link arm of the dynamics lecture (section 1.3 worked
 * examples): point masses m1 = m2 = 1 kg at the link ends, l1 = l2 = 1 m,
 * joints about +z, gravity (0, -9.8, 0), q = 0 hanging straight down along -y.
 * At q = (pi/2, 0): M = [[5, 2], [2, 1]], G = (29.4, 9.8).
 */
int mdyn_model_lecture_point_mass(mdyn_model *m);

/*
 * The lecture's distributed-mass variant (section 1.4): uniform thin rods
 * m1 = m2 = 1 kg, l1 = l2 = 1 m, centre of mass at mid-link, izz = m l^2 / 12,
 * joints about +z, gravity (0, -9.8, 0), q = 0 with both links along +x.
 */
int mdyn_model_lecture_distributed(mdyn_model *m);

/*
 * Unimation PUMA 560, standard DH, the Armstrong/Corke parameter set (as in
 * Corke's Robotics Toolbox, "params of 8/95"), with reflected motor inertia
 * (armature = Jm G^2) and motor friction reflected to the joints (viscous
 * B G^2, Coulomb mean(|Tc+|, |Tc-|) |G|); joint limits of Wang & Chen 1991.
 * 6 joints. Deviations forced by mdyn's physical-consistency check (link 1
 * and 3 inertias) are documented in src/models/puma560.c and docs/models.md.
 */
int mdyn_model_puma560(mdyn_model *m);

/*
 * Universal Robots UR5e, standard DH: UR's published DH parameters, masses
 * and centres of mass, and the inertia tensors of UR's ROS 2 description.
 * 6 joints; base frame = DH frame 0, q = 0 the DH zero pose.
 */
int mdyn_model_ur5e(mdyn_model *m);

/*
 * Franka Emika Panda, modified DH (Franka's documentation) with the
 * identified dynamic parameters of Gaz et al., IEEE RA-L 2019 (without the
 * hand; add it with mdyn_model_merge_fixed_body or mdyn_model_set_payload).
 * Their friction model is a sigmoid with an offset that mdyn's
 * viscous + Coulomb terms cannot represent, so no friction is set (see
 * docs/models.md). 7 joints.
 */
int mdyn_model_panda(mdyn_model *m);

/*
 * A small 3-DOF arm of mdyn's own definition driven by MIT-mode (Mini
 * Cheetah type) actuators, the default robot of the CAN demo: base yaw
 * about +z, shoulder and elbow pitch about +y, upper arm 0.25 m and forearm
 * 0.20 m along +x at q = 0 (horizontal), gravity (0, 0, -9.81).
 */
int mdyn_model_mit_arm3(mdyn_model *m);

/*
 * Builds the bundled model called `name` ("lecture_point_mass",
 * "lecture_distributed", "puma560", "ur5e", "panda", "mit_arm3").
 * MDYN_ERR_NULL, MDYN_ERR_BAD_ARG (unknown name), or the builder's result.
 */
int mdyn_model_by_name(const char *name, mdyn_model *m);

/* Number of bundled models, and the name of model i (NULL if out of range),
 * for listing them (e.g. a demo's --robot option). */
int mdyn_model_count(void);
const char *mdyn_model_name(int i);

#endif /* MDYN_MODELS_H */
