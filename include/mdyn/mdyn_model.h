/*
 * mdyn_model.h - the robot model: a tree of revolute and prismatic joints.
 *
 * Conventions (see also README.md, "Conventions"):
 * - SI units throughout: m, kg, kg m^2, rad, s, N, N m.
 * - Joints are numbered 0..n-1 in the order they are added; each joint's
 *   parent has a lower index, or is -1 for the fixed base. Link i is the body
 *   moved by joint i, and its frame is the joint frame of joint i.
 * - Joint placement: the pose of joint i's frame in its parent's frame at
 *   q = 0, as a rotation R (row-major, maps joint-frame coordinates to
 *   parent-frame coordinates) and a translation p (joint origin in the
 *   parent frame). At q the joint frame is additionally rotated by q about
 *   (revolute) or translated by q along (prismatic) its unit axis, given in
 *   the joint frame. This is the URDF joint model.
 * - Link inertia is given in the joint frame of its joint: mass, centre of
 *   mass, and the rotational inertia about the centre of mass as
 *   {ixx, ixy, ixz, iyy, iyz, izz} (the URDF order; the products are the
 *   matrix entries, I = [[ixx ixy ixz][ixy iyy iyz][ixz iyz izz]]).
 * - Gravity is a vector in the base frame, default (0, 0, -9.81).
 *
 * A model is plain data. Build it at run time with the functions below, or
 * fill a `static const` table (generated, e.g. by tools/urdf2mdyn) and pass
 * it through mdyn_model_check() once at start-up. The algorithms treat the
 * model as read-only and assume it passed the check: every builder function
 * validates its arguments, so a model built only through them always does.
 */
#ifndef MDYN_MODEL_H
#define MDYN_MODEL_H

#include "mdyn_scalar.h"
#include "mdyn_error.h"

/* Link-time configuration guard: the symbols carry the settings (mdyn_config.h). */
#define mdyn_model_init MDYN_CORE_API(mdyn_model_init)
#define mdyn_model_add_joint MDYN_CORE_API(mdyn_model_add_joint)
#define mdyn_model_set_link_inertia MDYN_CORE_API(mdyn_model_set_link_inertia)
#define mdyn_model_set_link_inertia_in_frame MDYN_CORE_API(mdyn_model_set_link_inertia_in_frame)
#define mdyn_model_merge_fixed_body MDYN_CORE_API(mdyn_model_merge_fixed_body)
#define mdyn_model_set_payload MDYN_CORE_API(mdyn_model_set_payload)
#define mdyn_model_set_gravity MDYN_CORE_API(mdyn_model_set_gravity)
#define mdyn_model_set_armature MDYN_CORE_API(mdyn_model_set_armature)
#define mdyn_model_set_friction MDYN_CORE_API(mdyn_model_set_friction)
#define mdyn_model_set_limits MDYN_CORE_API(mdyn_model_set_limits)
#define mdyn_model_check MDYN_CORE_API(mdyn_model_check)
#define mdyn_rpy_to_matrix MDYN_CORE_API(mdyn_rpy_to_matrix)
#define mdyn_pose_compose MDYN_CORE_API(mdyn_pose_compose)
#define mdyn_model_add_dh_chain MDYN_CORE_API(mdyn_model_add_dh_chain)
#define mdyn_dh_link_frame MDYN_CORE_API(mdyn_dh_link_frame)

typedef enum mdyn_joint_type {
    MDYN_JOINT_REVOLUTE = 0,
    MDYN_JOINT_PRISMATIC = 1
} mdyn_joint_type;

/* Joint axis classification, derived from the axis when a joint is added so
 * that the common coordinate axes take a cheaper path. */
typedef enum mdyn_axis_code {
    MDYN_AXIS_X = 0,
    MDYN_AXIS_Y = 1,
    MDYN_AXIS_Z = 2,
    MDYN_AXIS_NEG_X = 3,
    MDYN_AXIS_NEG_Y = 4,
    MDYN_AXIS_NEG_Z = 5,
    MDYN_AXIS_GENERAL = 6
} mdyn_axis_code;

/* Inertial parameters of a rigid body in a given frame. */
typedef struct mdyn_inertia {
    mdyn_real mass;       /* kg, >= 0 */
    mdyn_real com[3];     /* centre of mass, m */
    mdyn_real inertia[6]; /* about the centre of mass: ixx ixy ixz iyy iyz izz */
} mdyn_inertia;

/*
 * The body's spatial inertia in the form the algorithms use, derived from
 * link + payload: mass m, first mass moment h = m * com, and the rotational
 * inertia about the joint-frame origin (ixx ixy ixz iyy iyz izz).
 */
typedef struct mdyn_body_inertia {
    mdyn_real mass;
    mdyn_real h[3];
    mdyn_real inertia_o[6];
} mdyn_body_inertia;

typedef struct mdyn_joint {
    /* Hot data, read by every algorithm. */
    int parent;                /* -1 for the base, else < own index */
    mdyn_joint_type type;
    mdyn_axis_code axis_code;  /* derived from axis */
    mdyn_real rot[9];          /* placement rotation, parent <- joint, row-major */
    mdyn_real pos[3];          /* placement translation, in the parent frame */
    mdyn_real axis[3];         /* unit axis in the joint frame */
    mdyn_body_inertia body;    /* derived: link + payload */
    mdyn_real armature;        /* reflected rotor inertia, kg m^2 (or kg) */
    /* Cold data. */
    mdyn_inertia link;         /* the link's own inertia, joint frame */
    mdyn_inertia payload;      /* carried load, joint frame; mass 0 = none */
    mdyn_real viscous;         /* N m s/rad (N s/m) */
    mdyn_real coulomb;         /* N m (N) */
    mdyn_real coulomb_rate;    /* 1 / velocity of full Coulomb friction, > 0 */
    mdyn_real q_min;           /* position limits */
    mdyn_real q_max;
    mdyn_real qd_max;          /* velocity limit, >= 0 */
    mdyn_real tau_max;         /* torque limit, >= 0 */
} mdyn_joint;

typedef struct mdyn_model {
    int n;                     /* number of moving joints */
    mdyn_real gravity[3];      /* base frame, m/s^2 */
    mdyn_joint joint[MDYN_MAX_DOF];
} mdyn_model;

/* Value of a limit that is not set (finite, so that the model stays checkable). */
#define MDYN_NO_LIMIT MDYN_REAL_MAX
/* The lower limit that is not set (-MDYN_NO_LIMIT, also a constant). */
#define MDYN_NO_LOWER_LIMIT MDYN_REAL_LOWEST
/* Default friction smoothing velocity (rad/s or m/s), see mdyn_friction(). */
#define MDYN_DEFAULT_COULOMB_VELOCITY MDYN_REAL_C(1.0e-3)

/*
 * Resets m to an empty model: no joints, gravity (0, 0, -9.81).
 * m must not be NULL (void: cannot fail). O(1).
 */
void mdyn_model_init(mdyn_model *m);

/*
 * Appends a joint. parent: -1 (the base) or the index of an existing joint.
 * R: row-major rotation parent <- joint at q = 0; p: joint origin in the
 * parent frame; axis: unit axis in the joint frame (renormalised exactly if
 * within MDYN_AXIS_TOL of unit length). The new link has zero inertia, no
 * armature, no friction and no limits until set.
 * Returns the new joint's index (>= 0), or MDYN_ERR_NULL,
 * MDYN_ERR_TOO_MANY_JOINTS, MDYN_ERR_BAD_PARENT, MDYN_ERR_BAD_JOINT_TYPE,
 * MDYN_ERR_NONFINITE_MODEL, MDYN_ERR_BAD_ROTATION, MDYN_ERR_BAD_AXIS; on error
 * the model is unchanged. O(1).
 */
int mdyn_model_add_joint(mdyn_model *m, int parent, mdyn_joint_type type,
                         const mdyn_real R[9], const mdyn_real p[3],
                         const mdyn_real axis[3]);

/*
 * Sets link `joint`'s own inertial parameters, in its joint frame: mass,
 * centre of mass com, rotational inertia about the centre of mass.
 * Returns MDYN_OK, or MDYN_ERR_NULL, MDYN_ERR_BAD_INDEX,
 * MDYN_ERR_NONFINITE_MODEL, MDYN_ERR_NEGATIVE_MASS, MDYN_ERR_INERTIA_NOT_PSD,
 * MDYN_ERR_INERTIA_TRIANGLE (model unchanged on error). O(1).
 */
int mdyn_model_set_link_inertia(mdyn_model *m, int joint, mdyn_real mass,
                                const mdyn_real com[3], const mdyn_real inertia[6]);

/*
 * As mdyn_model_set_link_inertia, with com and inertia given in a frame F
 * whose pose in the joint frame is (R, p) (R: joint <- F). This is the URDF
 * <inertial><origin xyz rpy/> case and the standard-DH case (see
 * mdyn_dh_link_frame). Extra failure: MDYN_ERR_BAD_ROTATION. O(1).
 */
int mdyn_model_set_link_inertia_in_frame(mdyn_model *m, int joint,
                                         const mdyn_real R[9], const mdyn_real p[3],
                                         mdyn_real mass, const mdyn_real com[3],
                                         const mdyn_real inertia[6]);

/*
 * Lumps a body rigidly attached to link `parent` (a URDF fixed joint) into
 * that link's inertia, with the parallel-axis shift. (R, p) is the fixed
 * body's frame in the parent's joint frame; com and inertia are in the fixed
 * body's frame. parent = -1 (attached to the base) is accepted and changes
 * nothing, since the base does not move. Joints attached beyond a fixed
 * joint take the composed placement (see mdyn_pose_compose). Failures as
 * mdyn_model_set_link_inertia_in_frame. O(1).
 */
int mdyn_model_merge_fixed_body(mdyn_model *m, int parent,
                                const mdyn_real R[9], const mdyn_real p[3],
                                mdyn_real mass, const mdyn_real com[3],
                                const mdyn_real inertia[6]);

/*
 * Sets the payload carried by link `joint` (a tool, a grasped object), in
 * the joint frame, replacing any previous payload; mass 0 removes it. Safe
 * at run time between algorithm calls: it only rewrites that link's derived
 * inertia. Failures as mdyn_model_set_link_inertia. O(1).
 */
int mdyn_model_set_payload(mdyn_model *m, int joint, mdyn_real mass,
                           const mdyn_real com[3], const mdyn_real inertia[6]);

/*
 * Sets the gravity vector, in the base frame (m/s^2).
 * MDYN_OK, MDYN_ERR_NULL or MDYN_ERR_NONFINITE_MODEL. O(1).
 */
int mdyn_model_set_gravity(mdyn_model *m, const mdyn_real g[3]);

/*
 * Sets the reflected rotor inertia of a joint (added to the diagonal of the
 * mass matrix; armature * qdd in the torque). MDYN_OK, MDYN_ERR_NULL,
 * MDYN_ERR_BAD_INDEX, MDYN_ERR_NONFINITE_MODEL, MDYN_ERR_BAD_JOINT_PARAM.
 */
int mdyn_model_set_armature(mdyn_model *m, int joint, mdyn_real armature);

/*
 * Sets a joint's friction: viscous * qd + coulomb * s(qd / coulomb_velocity),
 * see mdyn_friction(). viscous, coulomb >= 0, coulomb_velocity > 0.
 * Failures as mdyn_model_set_armature.
 */
int mdyn_model_set_friction(mdyn_model *m, int joint, mdyn_real viscous,
                            mdyn_real coulomb, mdyn_real coulomb_velocity);

/*
 * Sets a joint's limits: q_min <= q_max, qd_max >= 0, tau_max >= 0; use
 * MDYN_NO_LIMIT (and MDYN_NO_LOWER_LIMIT, = -MDYN_NO_LIMIT) for none. The dynamics ignore limits;
 * controllers read them. Failures: MDYN_ERR_NULL, MDYN_ERR_BAD_INDEX,
 * MDYN_ERR_NONFINITE_MODEL, MDYN_ERR_BAD_LIMITS.
 */
int mdyn_model_set_limits(mdyn_model *m, int joint, mdyn_real q_min,
                          mdyn_real q_max, mdyn_real qd_max, mdyn_real tau_max);

/*
 * Validates a whole model, e.g. a `static const` table, and returns the
 * first problem found, joint by joint in index order: MDYN_ERR_NULL,
 * MDYN_ERR_TOO_MANY_JOINTS, MDYN_ERR_NONFINITE_MODEL (any NaN or infinity,
 * checked before the other tests of the same joint), MDYN_ERR_BAD_PARENT,
 * MDYN_ERR_BAD_JOINT_TYPE, MDYN_ERR_BAD_ROTATION, MDYN_ERR_BAD_AXIS,
 * MDYN_ERR_NEGATIVE_MASS, MDYN_ERR_INERTIA_NOT_PSD,
 * MDYN_ERR_INERTIA_TRIANGLE (link, then payload), MDYN_ERR_BAD_JOINT_PARAM,
 * MDYN_ERR_BAD_LIMITS, MDYN_ERR_STALE_MODEL; MDYN_OK if none.
 * O(n), no side effects.
 */
int mdyn_model_check(const mdyn_model *m);

/* ---- Helpers for building models -------------------------------------- */

/*
 * URDF roll-pitch-yaw (rad) to a row-major rotation matrix:
 * R = Rz(yaw) * Ry(pitch) * Rx(roll), i.e. rotations about the fixed axes
 * x, then y, then z. Calls sin/cos (build time, not a hot path).
 * MDYN_OK, MDYN_ERR_NULL or MDYN_ERR_NONFINITE_ARG.
 */
int mdyn_rpy_to_matrix(mdyn_real roll, mdyn_real pitch, mdyn_real yaw, mdyn_real R[9]);

/*
 * Composes two poses: (R, p) = (R1, p1) * (R2, p2), i.e. R = R1 R2 and
 * p = p1 + R1 p2. Used to attach a joint beyond a merged fixed joint.
 * Output may alias neither input. void: cannot fail (no pointer is NULL).
 */
void mdyn_pose_compose(const mdyn_real R1[9], const mdyn_real p1[3],
                       const mdyn_real R2[9], const mdyn_real p2[3],
                       mdyn_real R[9], mdyn_real p[3]);

typedef enum mdyn_dh_convention {
    /*
     * Standard (distal) DH, Denavit-Hartenberg 1955 as in Spong and Corke:
     * ^{i-1}T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); joint i moves
     * about/along z_{i-1}; link i's inertia is usually given in frame i.
     */
    MDYN_DH_STANDARD = 0,
    /*
     * Modified (proximal) DH, Craig: ^{i-1}T_i = Rx(alpha_{i-1})
     * Tx(a_{i-1}) Rz(theta_i) Tz(d_i); joint i moves about/along z_i; link
     * i's inertia is given in frame i. The row of joint i holds
     * (a_{i-1}, alpha_{i-1}, d_i, theta_i).
     */
    MDYN_DH_MODIFIED = 1
} mdyn_dh_convention;

/* One DH row. theta (revolute) or d (prismatic) is the offset at q = 0;
 * the joint variable adds to it. */
typedef struct mdyn_dh_row {
    mdyn_joint_type type;
    mdyn_real a;
    mdyn_real alpha;
    mdyn_real d;
    mdyn_real theta;
} mdyn_dh_row;

/*
 * Appends `count` joints forming a serial chain described by DH rows, the
 * first attached to `parent` (-1 for the base; the DH base frame 0 is then
 * the model base frame). Every joint axis is +z of its joint frame. In the
 * modified convention each joint frame is the DH frame i. In the standard
 * convention joint frame i is DH frame i-1 after the joint motion; DH frame
 * i lies at mdyn_dh_link_frame() in it (so set inertias given in DH frame i
 * with mdyn_model_set_link_inertia_in_frame and that pose).
 * Returns the index of the first new joint, or an error of
 * mdyn_model_add_joint, MDYN_ERR_NONFINITE_ARG (a row value),
 * MDYN_ERR_BAD_JOINT_TYPE (a row's type) or MDYN_ERR_BAD_ARG (unknown
 * convention, count < 1); on error no joint is added. O(count).
 */
int mdyn_model_add_dh_chain(mdyn_model *m, mdyn_dh_convention conv, int parent,
                            const mdyn_dh_row rows[], int count);

/*
 * Pose (R: joint <- DH, p) of DH frame i in the mdyn joint frame of the
 * joint built from `row`: identity for MDYN_DH_MODIFIED; for
 * MDYN_DH_STANDARD Tz(d) Tx(a) Rx(alpha) (revolute) or Tx(a) Rx(alpha)
 * (prismatic). For a standard chain, the last row's pose is the flange.
 * MDYN_OK, MDYN_ERR_NULL, MDYN_ERR_BAD_ARG (convention),
 * MDYN_ERR_BAD_JOINT_TYPE, MDYN_ERR_NONFINITE_ARG.
 */
int mdyn_dh_link_frame(mdyn_dh_convention conv, const mdyn_dh_row *row,
                       mdyn_real R[9], mdyn_real p[3]);

#endif /* MDYN_MODEL_H */
