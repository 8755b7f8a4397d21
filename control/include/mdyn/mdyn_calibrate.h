/*
 * mdyn_calibrate.h - the gravity calibration sequence: moves the arm
 * through static poses, holds each, averages the measured holding torques
 * and fits the gravity parameters and the motors' torque scales
 * (mdyn_ident.h) from them.
 *
 * The sequence, per pose p (the caller's poses, or mdyn_calib_generate_
 * poses'): move to p - d (d = cfg.approach on every joint), then to p
 * (arriving from below), settle, average; move to p + d, then to p
 * (arriving from above), settle, average. Each arrival is one sample (the
 * averaged q and motor torques r); the two arrivals of a pose see Coulomb
 * friction with opposite signs (a joint that comes to rest while moving up
 * sticks with friction pushing down, and the reverse), so their mean, the
 * pose's measurement in the fit, has the stuck friction cancelled to first
 * order. Averaging before the fit, not two rows in it: the measured
 * torques are also the regressors of the scale unknowns, and noise in a
 * regressor biases its coefficient towards zero (errors in variables: two
 * rows per pose left the Panda's scales 2 % low with 0.5 N m Coulomb
 * friction in tests/integration/test_calibrate.c). Every move is a quintic
 * rest-to-rest profile s(t) = 10 t^3 - 15 t^4 + 6 t^5 over a duration T
 * common to all joints, the shortest with peak speed 1.875 |dq| / T <=
 * max_velocity and peak acceleration 5.774 |dq| / T^2 <= max_accel on
 * every joint (at least 0.1 s).
 *
 * The command each cycle (software PD, which works for every protocol):
 *   tau = G_nominal(q) + kp (q_ref - q) + kd (qd_ref - qd),
 * clamped to +-torque_limit per joint (counted), with q_ref, qd_ref the
 * profile's; with cfg.drive_pd the same law closed in the drives that
 * have a PD of their own (the bus steps send p = q_ref, v = qd_ref, kp, kd,
 * t = G_nominal(q)), software where they have none or the clamp acts. G_nominal is the model's gravity (the current estimate: the
 * nominal model; the fit is not updated during the run).
 *
 * Settled: after the move ended, every joint stays within settle_band of
 * where it was at the start of a window of settle_us (a joint that leaves
 * the band starts a new window); then every cycle of the next average_us
 * is averaged (q and the measured torques). Position, not velocity: the
 * drives' velocity fields are coarse (an AK80-9's MIT velocity field, 12
 * bits over +-50 rad/s, steps by 0.024 rad/s and reads +-0.012 at rest)
 * while its position field resolves 0.4 mrad, so the band (default 2 mrad in 300 ms: a mean speed below
 * 0.007 rad/s) is the sharper test. A pose that does not settle within
 * settle_timeout_us after its move ends aborts the run
 * (MDYN_CALIB_ERR_NOT_SETTLED): a loop that cannot hold still is not
 * measuring gravity.
 *
 * Composition with the bus and mdyn_gravcomp. The sequence drives the
 * joint bus itself (mdyn_calib_step_bus), with the checks mdyn_gravcomp
 * applies each cycle: a stale joint (or one not ENABLED), a drive fault,
 * a bus-off since the last cycle, a non-finite state or command. On the
 * first of these it sends the safe command (mdyn_jointbus_send_safe with
 * cfg.safe_damping) in the same cycle, stops for good (the data gathered
 * so far stays, but no more commands come from it) and returns the fault;
 * the caller then hands the arm to its own safe state, e.g. an
 * mdyn_gravcomp bound to the same bus, whose own resume policy applies.
 * Why not feed targets through mdyn_gravcomp: it has no position target or
 * feed-forward input (it is a pure gravity compensator with slew limits
 * that would fight a position loop) and every added input there is one more
 * path to an actuator; here one step owns the command and its checks.
 * mdyn_calib_step is the same step without a bus (the caller reads the
 * states and sends the torques, with its own checks) for other transports
 * and for tests.
 *
 * Memory (MDYN_MAX_DOF 8, MDYN_CALIB_MAX_POSES 32): the caller's
 * mdyn_calib, 11,296 bytes in double (5,728 in float; the samples are
 * 2 x MDYN_CALIB_MAX_POSES x 2 MDYN_MAX_DOF reals of it), the caller's
 * mdyn_ident (27,952 / 14,076 bytes, mdyn_ident.h) and, for the fit, an
 * mdyn_calib_result (2,688 / 1,360 bytes); the poses are the caller's
 * array and must outlive the run. Keep them static: none of it belongs on
 * an MCU's stack.
 *
 * Cost, measured (valgrind --tool=callgrind, gcc -O2, x86-64, double, the
 * bundled Panda, 16 poses, 12 candidates each): mdyn_calib_step 2,900
 * instructions per cycle (mdyn_gravity 2,200 of them);
 * mdyn_calib_generate_poses 115 M; mdyn_calib_init 3.0 M;
 * mdyn_calib_solve 1.0 M. Stack (gcc -fstack-usage, same build, own
 * frames): step 208 bytes + mdyn_gravity's 176; step_bus(es) 368 + the
 * larger of step's and the bus's (service 288, send_safe 224, send_torques
 * 128, send_holds 160 + send_hold 208, plus their codecs'); solve 704; generate_poses 800; init 224 + the
 * ident set-up's (below 600). No heap, no printing, no OS:
 * runs on Cortex-M. Time is the caller's clock in microseconds, one step per
 * control cycle, as mdyn_gravcomp_step.
 *
 * Number types: double and float; in fixed point mdyn_calib_init refuses
 * (MDYN_ERR_UNSUPPORTED), as the fit does.
 */
#ifndef MDYN_CALIBRATE_H
#define MDYN_CALIBRATE_H

#include <stdint.h>

#include "mdyn/mdyn.h"
#include "mdyn/mdyn_jointbus.h"

/* Link-time configuration guard: the symbols carry the settings (mdyn_config.h). */
#define mdyn_calib_config_default MDYN_CALIB_API(mdyn_calib_config_default)
#define mdyn_calib_generate_poses MDYN_CALIB_API(mdyn_calib_generate_poses)
#define mdyn_calib_init MDYN_CALIB_API(mdyn_calib_init)
#define mdyn_calib_step MDYN_CALIB_API(mdyn_calib_step)
#define mdyn_calib_step_bus MDYN_CALIB_API(mdyn_calib_step_bus)
#define mdyn_calib_step_buses MDYN_CALIB_API(mdyn_calib_step_buses)
#define mdyn_calib_solve MDYN_CALIB_API(mdyn_calib_solve)
#define mdyn_calib_hold MDYN_CALIB_API(mdyn_calib_hold)

/* Poses one run holds at most (two samples each). */
#ifndef MDYN_CALIB_MAX_POSES
#define MDYN_CALIB_MAX_POSES 32
#endif
#if (MDYN_CALIB_MAX_POSES < 1) || (MDYN_CALIB_MAX_POSES > 1000)
#error "MDYN_CALIB_MAX_POSES must be between 1 and 1000"
#endif
#define MDYN_CALIB_MAX_SAMPLES (2 * MDYN_CALIB_MAX_POSES)
#define MDYN_CALIB_API(name) \
    MDYN_PASTE(MDYN_PASTE(MDYN_PASTE(name, MDYN_CORE_ABI_TAG), MDYN_PASTE(_MAX_JOINTS_, MDYN_JOINTBUS_MAX_JOINTS)), \
               MDYN_PASTE(_CALIB_POSES_, MDYN_CALIB_MAX_POSES))

/* mdyn_calib_step's positive returns. */
#define MDYN_CALIB_RUNNING 0  /* = MDYN_OK: torques out, more to come */
#define MDYN_CALIB_MEASURED 1 /* every pose measured; the last one is held: call mdyn_calib_solve */
#define MDYN_CALIB_HELD 2     /* interrupted (mdyn_calib_hold): holding where it stopped, no more poses */

/* Why a run stopped (negative returns of the steps, latched in cal->error),
 * beyond the core's codes (MDYN_ERR_NONFINITE_*). */
#define MDYN_CALIB_ERR_NOT_SETTLED (-900) /* a pose did not settle in time */
#define MDYN_CALIB_ERR_FAULT (-901)       /* the bus reported a fault (cal->fault says which) */
#define MDYN_CALIB_ERR_SATURATED (-902)   /* a command hit torque_limit while averaging */

/* Fault reasons of mdyn_calib_step_bus (cal->fault, bits), with the meaning
 * of mdyn_gravcomp's. */
#define MDYN_CALIB_FAULT_STALE 0x01u     /* a joint stale or not enabled */
#define MDYN_CALIB_FAULT_NONFINITE 0x02u /* non-finite state or command */
#define MDYN_CALIB_FAULT_BUS_OFF 0x04u   /* bus-off since the last step */
#define MDYN_CALIB_FAULT_DRIVE 0x08u     /* a drive fault */

/* What mdyn_calib_init found wrong in the poses (cal->refusal), with the
 * pose and joint in cal->bad_pose, cal->bad_joint for the message. */
#define MDYN_CALIB_BAD_NONE 0
#define MDYN_CALIB_BAD_NONFINITE 1   /* a pose entry is NaN or infinite */
#define MDYN_CALIB_BAD_LIMITS 2      /* pose -+ approach beyond the joint's limits */
#define MDYN_CALIB_BAD_TOO_FEW 3     /* fewer rows (n per pose) than unknowns */
#define MDYN_CALIB_BAD_TOO_MANY 4    /* more than MDYN_CALIB_MAX_POSES */
#define MDYN_CALIB_BAD_TORQUE 5      /* the nominal holding torque at the pose exceeds torque_limit */

typedef struct mdyn_calib_config {
    mdyn_real kp[MDYN_MAX_DOF];           /* N m/rad, >= 0 */
    mdyn_real kd[MDYN_MAX_DOF];           /* N m s/rad, >= 0 */
    mdyn_real torque_limit[MDYN_MAX_DOF]; /* N m at the joint, > 0: every command is clamped to it */
    mdyn_real max_velocity;               /* rad/s of the moves, > 0 */
    mdyn_real max_accel;                  /* rad/s^2 of the moves, > 0 */
    mdyn_real approach;                   /* rad, >= 0: the approach offset d (0: one arrival per pose) */
    mdyn_real settle_band;                /* rad, > 0: settled when every joint stays this close ... */
    uint32_t settle_us;                   /* ... to where it was, for this long */
    uint32_t average_us;                  /* then averaged for this long, > 0 */
    uint32_t settle_timeout_us;           /* settled within this after a move, > settle_us */
    /* Torque scales: scale_free[j] 1 = joint j's scale is identified;
     * scale_fixed[j] the trusted scale of the others (relative to the bus's
     * torque_scale: the fit's scales multiply what the bus reports).
     * scale_auto 1 (default): scale_free is ignored and every joint but the
     * reference is identified where gravity can identify it (the others are
     * reported in the result's scale_unseen[] and keep scale_fixed);
     * reference -1 (default): the first joint from the base that sees
     * gravity (its torque carries every link beyond it; mdyn_ident.h). */
    uint8_t scale_auto;
    int reference;
    uint8_t scale_free[MDYN_MAX_DOF];
    mdyn_real scale_fixed[MDYN_MAX_DOF];
    mdyn_real safe_damping; /* mdyn_calib_step_bus's safe command (mdyn_jointbus_send_safe), >= 0 */
    /* scale_auto: a joint whose nominal gravity torque stays below this at
     * every pose (N m, >= 0) keeps its fixed scale (scale_weak[]): a scale
     * is only as good as the torque it multiplies, and a wrist's 0.1 N m
     * against a drive's torque resolution (MIT: 0.03 N m at +-60) would be
     * fitted to noise. Default 3 N m. */
    mdyn_real scale_min_torque;
    /* drive_pd 1: mdyn_calib_step_bus(es) gives the PD to the drives that
     * have one (MIT, Damiao, Robstride: mdyn_jointbus_send_hold, p = q_ref,
     * v = qd_ref, kp, kd and t = G_nominal(q)), so the loop closes in the
     * drive at its own rate with no bus delay in it; the other joints, and
     * any joint in a cycle where the estimate of its command (the software
     * PD's, the drive's own loop being the same law) exceeds torque_limit,
     * get the clamped torque as with 0. Default 0 (software PD everywhere):
     * the same law on every protocol, and the one the demo and the vcan test
     * measured first; mdyn_calib_step (no bus) ignores it. */
    uint8_t drive_pd;
} mdyn_calib_config;

/* One measured arrival: averaged positions and motor torques (as the bus
 * reports them). */
typedef struct mdyn_calib_sample {
    mdyn_real q[MDYN_MAX_DOF];
    mdyn_real tau[MDYN_MAX_DOF];
} mdyn_calib_sample;

typedef struct mdyn_calib {
    const mdyn_model *model; /* caller's, the nominal model */
    mdyn_ident *id;          /* caller's workspace */
    mdyn_calib_config cfg;
    mdyn_data data;
    const mdyn_real *poses; /* caller's, n_poses x n row-major */
    int n;
    int n_poses;
    /* refusal of mdyn_calib_init (MDYN_CALIB_BAD_*) and where */
    int refusal;
    int bad_pose;
    int bad_joint;
    int reference;                        /* the reference joint used (-1: none, scales all fixed) */
    uint8_t scale_unseen[MDYN_MAX_DOF];   /* scale_auto: asked for, not identifiable */
    uint8_t scale_weak[MDYN_MAX_DOF];     /* scale_auto: below scale_min_torque at every pose */
    /* progress */
    int phase;  /* internal */
    int pose;   /* pose being measured */
    int leg;    /* 0..3: to p - d, to p, to p + d, to p */
    int error;  /* 0, or the latched reason the run stopped */
    uint32_t fault;        /* MDYN_CALIB_FAULT_* of mdyn_calib_step_bus */
    uint32_t fault_joints; /* bit j (j < 32): joints that caused it */
    uint32_t clamped;      /* commands clamped to torque_limit */
    uint8_t clamped_last;  /* the last command was */
    uint8_t hold_requested; /* internal: mdyn_calib_hold was called, the next step stops the moves */
    uint32_t bus_off_seen;
    uint64_t t0_us;        /* start of the move or of the phase */
    uint64_t still_since_us;
    mdyn_real win_q[MDYN_MAX_DOF]; /* where the settle window began */
    uint32_t move_us;      /* duration of the current move */
    uint32_t n_avg;
    mdyn_real from[MDYN_MAX_DOF];
    mdyn_real to[MDYN_MAX_DOF];
    mdyn_real sum_q[MDYN_MAX_DOF];
    mdyn_real sum_tau[MDYN_MAX_DOF];
    mdyn_real tau_cmd[MDYN_MAX_DOF]; /* last command sent */
    /* the last step's hold commands (cfg.drive_pd): the reference q_ref,
     * qd_ref, the gains and the feed-forward G_nominal(q), per joint; and the
     * joints whose command it clamped (bit j) */
    mdyn_joint_hold hold[MDYN_MAX_DOF];
    uint32_t clamped_mask;
    int n_samples;
    mdyn_calib_sample sample[MDYN_CALIB_MAX_SAMPLES];
} mdyn_calib;

/* What the fit found. */
typedef struct mdyn_calib_result {
    int nb;                                     /* base parameters */
    int n_samples;                              /* arrivals measured */
    int n_poses;                                /* poses fitted (n rows each) */
    mdyn_real beta[MDYN_IDENT_MAX_PARAMS];      /* identified base parameters */
    mdyn_real beta_nominal[MDYN_IDENT_MAX_PARAMS]; /* the nominal model's */
    mdyn_real scale[MDYN_MAX_DOF];              /* fitted, or the fixed value */
    uint8_t scale_identified[MDYN_MAX_DOF];     /* 1: scale[j] was fitted */
    uint8_t scale_unseen[MDYN_MAX_DOF];         /* 1: asked for, not identifiable (kept fixed) */
    uint8_t scale_weak[MDYN_MAX_DOF];           /* 1: too little torque to fit (kept fixed) */
    mdyn_real cond;                             /* condition number of the fit (mdyn_ident_solve) */
    mdyn_real rss;                              /* residual sum of squares, N m^2 */
    /* Y_1(q_k) beta - s_j r_kj, N m, pose k (the mean of its arrivals), joint j */
    mdyn_real residual[MDYN_CALIB_MAX_POSES][MDYN_MAX_DOF];
    mdyn_real residual_max; /* largest |residual| */
} mdyn_calib_result;

/*
 * Defaults for model (n joints): kp 200 N m/rad, kd 4 N m s/rad,
 * torque_limit the joint's tau_max (50 N m where none is set), 0.4 rad/s,
 * 1 rad/s^2, approach 0.05 rad, settled within 0.002 rad for 300 ms within
 * 5 s, average 400 ms, scale_auto 1, reference -1, scale_fixed 1,
 * scale_min_torque 3 N m, safe_damping 0. kp and kd suit the bundled Panda at 1 kHz; other arms
 * need their own (stiff enough that gravity errors leave a small
 * offset, damped at the control rate). MDYN_OK; MDYN_ERR_NULL;
 * MDYN_ERR_TOO_MANY_JOINTS.
 */
int mdyn_calib_config_default(mdyn_calib_config *cfg, const mdyn_model *model);

/*
 * Generates n_poses poses (into poses, n_poses x n) that excite every base
 * parameter and identified scale: greedily, each the best of `candidates`
 * pseudo-random ones (seeded by seed; revolute joints uniform within
 * [q_min + d + 0.1, q_max - d - 0.1], d = cfg->approach, +-pi where no
 * limit is set) by the condition number the fit would have with it
 * (mdyn_ident_trial_cond with the nominal gravity torques and a ridge of
 * 1e-3, so that the first poses have a figure too); a candidate whose
 * nominal holding torque exceeds 0.6 torque_limit, there or at 7 points
 * of the straight joint-space move from the previous pose, is skipped
 * (room for an arm 1.6 times heavier than its model, or a motor that weak,
 * before the hold saturates: MDYN_CALIB_ERR_SATURATED; the first pose's
 * move from wherever the arm starts is not checked). *cond is the
 * final design's condition number (nominal torques). The poses are NOT
 * checked for collisions of the arm with itself or its surroundings: review
 * them (or supply your own) before a real arm moves. id is set up as
 * mdyn_calib_init does it (base parameters, scales) and its fit emptied.
 * MDYN_OK; MDYN_ERR_NULL; MDYN_ERR_BAD_ARG (n_poses outside
 * 1..MDYN_CALIB_MAX_POSES, candidates < 1, a joint's range too narrow,
 * no candidate within the torque limits); mdyn_ident_init's and
 * set_scales' codes; MDYN_ERR_ILL_CONDITIONED (the best design still above
 * MDYN_IDENT_COND_MAX: more poses needed). Cost: n_poses x candidates trial
 * fits (mdyn_ident_trial_cond, 0.6 M instructions each on the Panda) and 8
 * mdyn_gravity per candidate: 115 M for 16 x 12 (a host's job, or a slow
 * start-up on an MCU). Stack: 800 bytes of its own plus the trial fit's.
 */
int mdyn_calib_generate_poses(const mdyn_model *model, mdyn_ident *id, mdyn_data *data, const mdyn_calib_config *cfg,
                              int n_poses, int candidates, uint32_t seed, mdyn_real *poses, mdyn_real *cond);

/*
 * Binds a run to the nominal model, the caller's ident workspace and poses
 * (n_poses x model->n, row-major), checks everything and sets up the fit
 * (mdyn_ident_init, the scale choice: mdyn_ident_set_scales; with
 * scale_auto, unseen scales are dropped and reported in cal->scale_unseen,
 * weak ones in cal->scale_weak, the reference in cal->reference). The run
 * starts at the first step, from where the arm is then.
 * Errors: MDYN_ERR_NULL; MDYN_ERR_BAD_ARG (a config value out of range, or
 * a pose refused: cal->refusal, bad_pose, bad_joint say which and why,
 * MDYN_CALIB_BAD_*); MDYN_ERR_TOO_FEW_POSES (refusal
 * MDYN_CALIB_BAD_TOO_FEW); the codes of mdyn_ident_init and
 * mdyn_ident_set_scales (without scale_auto, an unseen scale is
 * MDYN_ERR_RANK_DEFICIENT with id->scale_unseen[]); MDYN_ERR_UNSUPPORTED
 * (fixed point). Cost: mdyn_ident_init plus up to n set_scales calls
 * (3.0 M instructions on the Panda) and n_poses mdyn_gravity.
 */
int mdyn_calib_init(mdyn_calib *cal, const mdyn_model *model, mdyn_ident *id, const mdyn_calib_config *cfg,
                    const mdyn_real *poses, int n_poses);

/*
 * One control cycle at now_us with the measured joint positions q,
 * velocities qd and motor torques tau_meas (n each; tau_meas NULL: the
 * last command stands in, for drives that report no torque): computes the
 * command into tau_cmd (n, N m at the joint). Returns MDYN_CALIB_RUNNING,
 * MDYN_CALIB_MEASURED (holding the last pose; it keeps returning that and
 * holding), MDYN_CALIB_HELD (after mdyn_calib_hold), or a latched negative reason with tau_cmd zeroed:
 * MDYN_ERR_NONFINITE_Q / _QD / _TAU (an input), MDYN_ERR_NONFINITE_RESULT
 * (a command), MDYN_CALIB_ERR_NOT_SETTLED, MDYN_CALIB_ERR_SATURATED (a
 * command clamped while averaging), MDYN_CALIB_ERR_FAULT (after a
 * fault of mdyn_calib_step_bus); MDYN_ERR_NULL. Cost: one mdyn_gravity, the
 * profile (a dozen flops per joint) and 4 n more for the averages, one
 * reciprocal per cycle while moving (top of this header for the figures).
 */
int mdyn_calib_step(mdyn_calib *cal, uint64_t now_us, const mdyn_real *q, const mdyn_real *qd,
                    const mdyn_real *tau_meas, mdyn_real *tau_cmd);

/*
 * mdyn_calib_step over a joint bus with bus->n == model->n (the caller
 * drains it first, mdyn_jointbus_poll, and enables the drives): serves the
 * bus's sequences, checks the faults (the top of this header), reads the
 * states (the reported torque where the protocol has one, else the last
 * command), steps and sends the commands (mdyn_jointbus_send_torques). On
 * a fault: the safe command goes out at once, cal->fault and fault_joints
 * are set, MDYN_CALIB_ERR_FAULT is returned and latched. Other returns as
 * mdyn_calib_step's, or the transport's code of a failed send (negative,
 * not latched). Cost: mdyn_calib_step's plus n sends.
 */
int mdyn_calib_step_bus(mdyn_calib *cal, mdyn_jointbus *bus, uint64_t now_us);

/* Most joint buses mdyn_calib_step_buses drives (a bound on the argument:
 * the buses are the caller's array), as MDYN_GRAVCOMP_MAX_BUSES. */
#define MDYN_CALIB_MAX_BUSES 8

/*
 * mdyn_calib_step_bus over the arm's joints spread on n_buses buses
 * (buses[0..n_buses-1]; their joints, bus after bus, are the model's, so
 * the bus sizes add up to model->n; e.g. the shoulder on can0 and the wrist
 * on can1). One sequence: every cycle serves, checks and reads every bus
 * and then commands every bus; a fault on any bus (a stale or lost joint, a
 * drive fault, bus-off) sends the safe command on every bus, with
 * fault_joints in the model's numbering. MDYN_ERR_BAD_ARG: n_buses outside
 * 1..MDYN_CALIB_MAX_BUSES or sizes that do not add up. Otherwise as
 * mdyn_calib_step_bus (the first failed send's code). The transports must
 * share one clock (now_us). Cost: mdyn_calib_step's plus n sends.
 */
int mdyn_calib_step_buses(mdyn_calib *cal, mdyn_jointbus *buses, int n_buses, uint64_t now_us);

/*
 * Fits the poses measured so far (after MDYN_CALIB_MEASURED, or after an
 * abort with enough of them): adds each pose's measurement (the mean of
 * its two arrivals) to the fit, solves for the base
 * parameters and scales, fills *res (residuals per pose and joint) and,
 * when corrected is not NULL, writes the corrected model (mdyn_ident_
 * write_back of the nominal one: masses and centres of mass; the scales are
 * the bus's to apply: new torque_scale = old x scale[j]). Not for a
 * control cycle: run it between cycles or after the run, with the arm held
 * by something else meanwhile (it keeps no time). Can be called again.
 * Errors: MDYN_ERR_NULL; MDYN_ERR_TOO_FEW_POSES; the codes of
 * mdyn_ident_add_pose, mdyn_ident_solve_scales (MDYN_ERR_RANK_DEFICIENT,
 * MDYN_ERR_ILL_CONDITIONED: res->cond says how badly) and
 * mdyn_ident_write_back. Cost: per pose one add_pose and one regressor,
 * one solve, one write-back: 1.0 M instructions for 16 Panda poses.
 */
int mdyn_calib_solve(mdyn_calib *cal, mdyn_calib_result *res, mdyn_model *corrected);

/*
 * Interrupts the sequence (an operator's stop, e.g. SIGINT) and leaves the
 * arm held: from the next step on there are no more moves or samples, and
 * each step commands the same PD hold plus the nominal gravity, about the
 * reference of that moment (mid-move: where the profile had got to, so the
 * command does not jump; before the first move: where the arm is), and
 * returns MDYN_CALIB_HELD. The samples measured so far stay (mdyn_calib_
 * solve may fit them if they are enough). After MDYN_CALIB_MEASURED the
 * last pose is held already and this changes nothing. MDYN_OK;
 * MDYN_ERR_NULL; the latched reason when the run has stopped already
 * (nothing to hold: the caller's safe state applies). O(1), no command
 * sent here.
 */
int mdyn_calib_hold(mdyn_calib *cal);

#endif /* MDYN_CALIBRATE_H */
