/*
 * mdyn_jointbus.h - the joint bus: a set of joints (MIT, Damiao, CiA 402,
 * ODrive, Robstride / CyberGear, MyActuator RMD-X, mixed freely) on one CAN
 * transport.
 *
 * - Reception: every received frame goes through mdyn_jointbus_handle_frame
 *   (directly, or through mdyn_jointbus_poll which drains the transport).
 *   The frame is matched to a joint STRICTLY BY ITS ARBITRATION ID (and, for
 *   the MIT reply ID shared by several motors, by the motor-ID byte only
 *   after the ID matched; for Robstride, by the motor and host IDs in bits
 *   15..0 of the extended ID of a motor -> host type); a frame on no
 *   configured ID is counted as unknown and never decoded, whatever its
 *   payload. A matched frame is decoded by
 *   the protocol's codec and converted to SI by mdyn_can_joint.h; the
 *   joint's position (rad), velocity (rad/s), torque (Nm, when the protocol
 *   reports it), drive status and the time of the last valid frame are
 *   kept. Every anomaly is counted (mdyn_jointbus_counters).
 * - Freshness: a joint is fresh when its last position/velocity feedback is
 *   at most stale_after_us old (and, for CiA 402 with heartbeat monitoring,
 *   its last heartbeat at most heartbeat_timeout_us old and operational).
 * - Commands: one torque command per joint (Nm at the joint), clamped to
 *   the joint's torque limit, converted, encoded and sent; CiA 402 RPDOs are
 *   followed by one SYNC (use_sync). Non-finite torques are never encoded.
 * - Enable / disable sequences, driven by mdyn_jointbus_service (never
 *   blocking) and advanced by the feedback that arrives:
 *     MIT: enter motor mode (FC) until a reply arrives (Damiao: a reply with
 *       state 1 = enabled); exit (FD) until a reply arrives.
 *     ODrive: Set_Controller_Mode(torque, passthrough), Set_Input_Torque(0),
 *       Set_Axis_Requested_State(closed loop) until a heartbeat reports
 *       closed loop; disable: requested state idle until a heartbeat says so.
 *     Robstride: enable (type 3), preceded by a stop that clears the faults
 *       (type 4, byte 0 = 1) when the last feedback reported fault bits,
 *       until a feedback in motor mode without faults; disable: stop until
 *       a feedback in reset mode.
 *     MyActuator: read status 1 (0x9A) and a torque command of 0 A until a
 *       torque reply follows an error-free status; disable: motor shutdown
 *       (0x80) until its echo.
 *     CiA 402: NMT start, then RPDOs with the controlword of
 *       mdyn_cia402_next_controlword (target torque 0) until the statusword
 *       says operation enabled (with fault reset on the way); disable:
 *       shutdown (0x06) until ready to switch on / switch on disabled.
 *   While an MIT joint enables, the torque and safe commands skip it: the
 *   original firmware reports no mode and answers every frame, so only a
 *   reply after nothing but FC proves motor mode.
 *   Frames are re-sent every retry_us; a sequence not finished within
 *   sequence_timeout_us puts the joint in MDYN_JOINT_FAULT when the joint
 *   answered but did not reach the state, in MDYN_JOINT_LOST when not a
 *   single frame of it arrived (both counted as sequence timeouts).
 *   An enabled joint whose feedback goes stale becomes MDYN_JOINT_LOST
 *   (mdyn_jointbus_service; counted): after a power loss or an e-stop cycle
 *   the drive answers again un-enabled, and only a new enable sequence
 *   makes it drive the joint. Enabling a joint in MDYN_JOINT_FAULT first
 *   clears the drive's error where the protocol has a command for it
 *   (Damiao: FF..FB; ODrive: Clear_Errors; CiA 402: the fault reset of the
 *   sequence).
 *   A drive that reports a fault (CiA 402 fault state, ODrive axis error,
 *   a Damiao state code other than 0 = disabled and 1 = enabled: the
 *   documented errors are 8..14, and the undefined codes 2..7 count as
 *   faults too; Robstride fault bits or a fault report while enabled;
 *   MyActuator error flags in status 1 while enabling or enabled) or leaves
 *   its enabled state while enabled puts
 *   the joint in MDYN_JOINT_FAULT (counted); enable again to recover.
 *
 * - CAN FD (Damiao joints with fd_flags, mdyn_can_joint.h): every frame to
 *   the drive goes out as an FD frame (with bit-rate switch when asked);
 *   its replies are taken as FD or classic frames, the classic ones
 *   counted (fd_classic_replies). Other joints send and take classic
 *   frames only (an FD frame on their IDs counts as bad_flags).
 * - Range check (optional, before enabling): mdyn_jointbus_verify_start
 *   reads PMAX/VMAX/TMAX of the Damiao drives and holds back the enable of
 *   a joint whose drive disagrees with its range table.
 *
 * Storage: the bus object is the caller's (static or on a stack), sized at
 * compile time by MDYN_JOINTBUS_MAX_JOINTS; the joint configurations are
 * the caller's array (may be const, in flash) and must outlive the bus. No
 * heap, no OS. Not reentrant per bus object: one thread at a time.
 * Time: microseconds of the transport's clock (now_us), or frame timestamps.
 */
#ifndef MDYN_JOINTBUS_H
#define MDYN_JOINTBUS_H

#include <stdint.h>

#include "mdyn/mdyn_can.h"
#include "mdyn/mdyn_can_joint.h"

/* Link-time configuration guard: the symbols carry the settings (mdyn_config.h). */
#define mdyn_jointbus_init MDYN_CAN_API(mdyn_jointbus_init)
#define mdyn_jointbus_find MDYN_CAN_API(mdyn_jointbus_find)
#define mdyn_jointbus_handle_frame MDYN_CAN_API(mdyn_jointbus_handle_frame)
#define mdyn_jointbus_poll MDYN_CAN_API(mdyn_jointbus_poll)
#define mdyn_jointbus_is_fresh MDYN_CAN_API(mdyn_jointbus_is_fresh)
#define mdyn_jointbus_stale_mask MDYN_CAN_API(mdyn_jointbus_stale_mask)
#define mdyn_jointbus_read MDYN_CAN_API(mdyn_jointbus_read)
#define mdyn_jointbus_send_torque MDYN_CAN_API(mdyn_jointbus_send_torque)
#define mdyn_jointbus_send_hold MDYN_CAN_API(mdyn_jointbus_send_hold)
#define mdyn_jointbus_has_hold MDYN_CAN_API(mdyn_jointbus_has_hold)
#define mdyn_jointbus_send_holds MDYN_CAN_API(mdyn_jointbus_send_holds)
#define mdyn_jointbus_send_torques MDYN_CAN_API(mdyn_jointbus_send_torques)
#define mdyn_jointbus_send_safe MDYN_CAN_API(mdyn_jointbus_send_safe)
#define mdyn_jointbus_now_us MDYN_CAN_API(mdyn_jointbus_now_us)
#define mdyn_jointbus_enable MDYN_CAN_API(mdyn_jointbus_enable)
#define mdyn_jointbus_disable MDYN_CAN_API(mdyn_jointbus_disable)
#define mdyn_jointbus_service MDYN_CAN_API(mdyn_jointbus_service)
#define mdyn_jointbus_set_zero MDYN_CAN_API(mdyn_jointbus_set_zero)
#define mdyn_jointbus_request_feedback MDYN_CAN_API(mdyn_jointbus_request_feedback)
#define mdyn_jointbus_set_plausibility MDYN_CAN_API(mdyn_jointbus_set_plausibility)
#define mdyn_jointbus_verify_start MDYN_CAN_API(mdyn_jointbus_verify_start)
#define mdyn_jointbus_verify_status MDYN_CAN_API(mdyn_jointbus_verify_status)


/* Joint modes (mdyn_joint_state.mode). */
#define MDYN_JOINT_DISABLED 0u
#define MDYN_JOINT_ENABLING 1u
#define MDYN_JOINT_ENABLED 2u
#define MDYN_JOINT_DISABLING 3u
#define MDYN_JOINT_FAULT 4u
/* Not heard from: an enabled joint whose feedback went stale, or an enable
 * sequence that timed out without a single frame of the joint. The drive
 * may have lost power or rebooted (most MIT motors cannot report that they
 * left motor mode), so it must go through its enable sequence again before
 * it counts as enabled: mdyn_jointbus_enable starts it. */
#define MDYN_JOINT_LOST 5u

/* Bits of mdyn_joint_state.have: which values have been received. */
#define MDYN_JOINT_HAVE_POSITION 0x01u
#define MDYN_JOINT_HAVE_VELOCITY 0x02u
#define MDYN_JOINT_HAVE_TORQUE 0x04u
#define MDYN_JOINT_HAVE_STATUS 0x08u
#define MDYN_JOINT_HAVE_HEARTBEAT 0x10u

/* What the bus knows about one joint. Read it; do not write it. */
typedef struct mdyn_joint_state {
    mdyn_real position; /* rad (joint side, offset and direction applied) */
    mdyn_real velocity; /* rad/s */
    /* Nm at the joint, when the protocol reports it (not ODrive):
     * torque_scale x the motor's torque + torque_offset */
    mdyn_real torque;
    uint8_t have;       /* MDYN_JOINT_HAVE_* */
    uint8_t mode;       /* MDYN_JOINT_* */
    /* Drive state: CiA 402 power state (MDYN_CIA402_STATE_*), ODrive axis
     * state, Damiao state nibble, Robstride mode (MDYN_RS_MODE_*); 0 for MIT
     * original and MyActuator. */
    uint8_t drive_state;
    uint8_t nmt_state;          /* CiA 402 heartbeat state (MDYN_CANOPEN_HB_*) */
    /* ODrive axis_error, Damiao error nibble, Robstride fault bits (or the
     * fault word of a fault report), MyActuator status-1 error flags; 0
     * otherwise */
    uint32_t drive_error;
    uint16_t statusword;        /* CiA 402 */
    uint16_t emcy_code;         /* CiA 402: last EMCY error code (0 = none or reset) */
    /* Damiao: MOSFET, rotor; Robstride, MyActuator: [0] the motor's (degrees C) */
    uint8_t temperature[2];
    uint8_t voltage_raw;        /* MIT original DLC 7: byte 6 */
    uint64_t last_rx_us;        /* time of the last valid frame of this joint */
    uint64_t last_feedback_us;  /* ... of the last position/velocity feedback */
    uint64_t last_heartbeat_us; /* CiA 402 heartbeat, ODrive heartbeat */
    uint32_t rx_count;          /* valid frames */
    uint32_t feedback_count;    /* valid position/velocity frames */
    uint8_t implausible;        /* MDYN_JOINT_IMPLAUSIBLE_* of the last refused or faulting frame */
} mdyn_joint_state;

/* What made a frame implausible (mdyn_joint_state.implausible, bits). */
#define MDYN_JOINT_IMPLAUSIBLE_JUMP 0x01u      /* moved farther than max_velocity allows */
#define MDYN_JOINT_IMPLAUSIBLE_RANGE 0x02u     /* outside the position range + margin */
#define MDYN_JOINT_IMPLAUSIBLE_HOT 0x04u       /* temperature above temperature_max */
#define MDYN_JOINT_IMPLAUSIBLE_DUPLICATE 0x08u /* more replies than frames sent: two motors on one ID */

/* Responses to an implausible frame (mdyn_joint_plausibility.action). */
/* cppcheck-suppress misra-c2012-2.5 */
#define MDYN_PLAUSIBILITY_IGNORE 0u /* drop the frame (counted); the joint goes stale if they continue */
#define MDYN_PLAUSIBILITY_FAULT 1u  /* drop it and put the joint in MDYN_JOINT_FAULT (counted) */

/*
 * Plausibility of one joint's feedback, checked on every frame before it is
 * stored (mdyn_jointbus_set_plausibility). A check whose limit is 0 is off.
 * - Range: a position outside [position_min - position_margin,
 *   position_max + position_margin] (rad at the joint; off when
 *   position_min >= position_max).
 * - Jump: a position farther from the last stored one than
 *   max_velocity * dt + position_margin (rad/s; dt between the frames).
 *   Two motors answering on one ID with different states alternate, and
 *   trip it.
 * - Temperature: a reported temperature (Damiao: the hotter of MOSFET and
 *   rotor) above temperature_max (degrees C).
 * - Duplicate (MIT joints, whose motors answer each frame once): in each
 *   window of 32 frames sent to the joint, more than 40 replies.
 * A drive's own error report is a drive fault in every case (top of this
 * header). Reals finite and >= 0; action MDYN_PLAUSIBILITY_*. The array
 * is the caller's (may be const, in flash) and must outlive the bus.
 */
typedef struct mdyn_joint_plausibility {
    mdyn_real position_min;
    mdyn_real position_max;
    mdyn_real position_margin;
    mdyn_real max_velocity;
    uint16_t temperature_max; /* degrees C, whole: as the drives report them */
    uint8_t action;
} mdyn_joint_plausibility;

/* Anomaly and traffic counters (wrap at 2^32). */
typedef struct mdyn_jointbus_counters {
    uint32_t rx_frames;          /* frames handled (including error frames) */
    uint32_t rx_decoded;         /* frames decoded for a joint */
    uint32_t bad_length;         /* known ID, wrong length */
    uint32_t bad_flags;          /* known ID, wrong frame kind (EXT, RTR, FD where not expected) */
    uint32_t bad_value;          /* known ID, impossible value (NaN float, undefined state) */
    uint32_t unknown_id;         /* no configured joint on this ID (or motor ID) */
    uint32_t ignored;            /* a joint's ID but no feedback (other ODrive messages, RTR requests) */
    uint32_t error_frames;       /* MDYN_CAN_FLAG_ERR frames */
    uint32_t bus_off;            /* ... of class bus-off */
    uint32_t rx_overruns;        /* lost-frame reports (error frames, receive() codes) */
    uint32_t rx_errors;          /* receive() failed otherwise */
    uint32_t tx_frames;          /* frames sent */
    uint32_t tx_failures;        /* send() failed */
    uint32_t nonfinite_commands; /* torque commands refused for NaN/infinity */
    uint32_t clamped_commands;   /* torque commands clamped (limit, range) */
    uint32_t sequence_timeouts;  /* enable/disable sequences that timed out */
    uint32_t drive_faults;       /* joints that went into fault */
    uint32_t emcy;               /* CiA 402 EMCY frames */
    uint32_t lost;               /* joints that became MDYN_JOINT_LOST */
    uint32_t implausible_jump;   /* frames refused by each plausibility check */
    uint32_t implausible_range;
    uint32_t implausible_hot;
    uint32_t implausible_duplicate; /* windows with more replies than frames sent */
    uint32_t fd_classic_replies; /* Damiao FD joints: replies that came as classic frames (accepted) */
    uint32_t range_mismatches;   /* range checks that found a drive's PMAX/VMAX/TMAX off the table */
} mdyn_jointbus_counters;

/* The range check of a Damiao joint (mdyn_jointbus_verify_start). */
#define MDYN_JOINT_VERIFY_NONE 0u     /* never asked for: enable is not held back */
#define MDYN_JOINT_VERIFY_RUNNING 1u  /* reading PMAX, VMAX, TMAX */
#define MDYN_JOINT_VERIFY_OK 2u       /* all three equal the range table */
#define MDYN_JOINT_VERIFY_MISMATCH 3u /* at least one differs (mismatch bits) */
#define MDYN_JOINT_VERIFY_TIMEOUT 4u  /* no valid answer within sequence_timeout_us */
#define MDYN_JOINT_VERIFY_SKIPPED 5u  /* not a Damiao joint: nothing to check */
/* The three registers, index k of drive[] / table[] and bit k of the masks. */
/* cppcheck-suppress misra-c2012-2.5 */
#define MDYN_JOINT_VERIFY_PMAX 0u
#define MDYN_JOINT_VERIFY_VMAX 1u
#define MDYN_JOINT_VERIFY_TMAX 2u

/* Per-joint state of the range check, in the caller's array (see
 * mdyn_jointbus_verify_start); read it through mdyn_jointbus_verify_status. */
typedef struct mdyn_jointbus_verify {
    uint8_t state;      /* MDYN_JOINT_VERIFY_* */
    uint8_t step;       /* register being read, MDYN_JOINT_VERIFY_PMAX.. */
    uint8_t have;       /* bit k: register k was read */
    uint8_t mismatch;   /* bit k: register k differs from the table */
    uint8_t sent;       /* 1 once the current read went out */
    mdyn_real drive[3]; /* PMAX, VMAX, TMAX as the drive reports them */
    uint64_t start_us;  /* check start */
    uint64_t sent_us;   /* last read request sent */
} mdyn_jointbus_verify;

struct mdyn_jointbus;
/* internal: the range check's hooks, set by mdyn_jointbus_verify_start (so
 * that firmware that never checks links none of its code) */
typedef struct mdyn_jointbus_verify_ops {
    int (*service)(struct mdyn_jointbus *bus, uint64_t now_us, int *pending);
    int (*rx)(struct mdyn_jointbus *bus, int j, const mdyn_can_frame *f);
} mdyn_jointbus_verify_ops;

/* Per-joint bookkeeping of the sequences; internal. */
typedef struct mdyn_jointbus_seq {
    uint64_t start_us;       /* sequence start */
    uint64_t sent_us;        /* last frame of the sequence sent */
    uint32_t rx_at_send;     /* rx_count when it was sent */
    uint16_t controlword;    /* CiA 402: last controlword sent */
    uint8_t sent;            /* 1 once the sequence sent its first frame */
    uint8_t new_status;      /* 1 when a status arrived since the last send */
    uint8_t clear_fault;     /* 1: the enable sequence starts by clearing the drive's error */
    uint8_t sent_window;     /* MIT: frames sent in the current duplicate window */
    uint8_t replies_window;  /* ... replies received in it */
    mdyn_cia402_feedback fb; /* CiA 402: the last feedback fields */
} mdyn_jointbus_seq;

/* internal: the bytes of an MIT torque command that do not depend on the
 * torque (mdyn_jointbus.mit_head) */
#define MDYN_JOINTBUS_MIT_HEAD_LEN 7U

typedef struct mdyn_jointbus {
    const mdyn_can_joint_config *config; /* caller's array of n joints */
    const mdyn_can_transport *transport; /* may be NULL: decoding only */
    int n;
    /* Settings, set to defaults by init; may be changed afterwards. */
    uint32_t retry_us;            /* re-send interval of the sequences, default 20000 */
    uint32_t sequence_timeout_us; /* default 1000000 */
    uint8_t use_sync;             /* 1 (default): SYNC after CiA 402 RPDOs */
    /* MyActuator: how often each enabled joint's error status (status 1,
     * 0x9A) is read, default 100000. Its torque replies carry no error, so
     * without this read a drive that faults while enabled (and stops
     * producing torque) would look healthy. The reads are spread: one joint
     * per status_interval_us / (MyActuator joints) in mdyn_jointbus_service.
     * 0: never (errors are then seen only while enabling). */
    uint32_t status_interval_us;
    /* internal: the joint whose reply is expected next (replies come in
     * the order of the commands): tried before the search by ID */
    uint8_t rx_hint;
    uint8_t any_cia402; /* internal: 1 when a joint is CiA 402 (SYNC after the RPDOs) */
    uint8_t n_myact;     /* internal: MyActuator joints (their status reads) */
    uint8_t status_next; /* internal: the joint whose status is read next */
    uint64_t status_due_us; /* internal: when the next status read is due */
    mdyn_joint_state joint[MDYN_JOINTBUS_MAX_JOINTS];
    mdyn_jointbus_counters counters;
    mdyn_jointbus_seq seq[MDYN_JOINTBUS_MAX_JOINTS]; /* internal */
    /* internal: each joint's factors (mdyn_can_joint_units_init): every
     * protocol's torque (torque scale and offset folded in), CiA 402 counts
     * and per mille, MyActuator degrees and 0.01 A */
    mdyn_can_joint_units units[MDYN_JOINTBUS_MAX_JOINTS];
    /* internal: MIT and Damiao joints, the bytes of a torque command that
     * do not depend on the torque (p, v, kp, kd = 0 quantised once) */
    uint8_t mit_head[MDYN_JOINTBUS_MAX_JOINTS][MDYN_JOINTBUS_MIT_HEAD_LEN];
    /* caller's array of n, or NULL (no checks): mdyn_jointbus_set_plausibility */
    const mdyn_joint_plausibility *plausibility;
    /* the range checks: the caller's array of n entries given to
     * mdyn_jointbus_verify_start (NULL until then: a bus that never checks
     * carries no storage for it) */
    mdyn_jointbus_verify *verify;
    const mdyn_jointbus_verify_ops *verify_ops; /* internal, NULL until a check starts */
} mdyn_jointbus;

/*
 * Initialises *bus for joints[0..n-1] over transport (NULL allowed: only
 * handle_frame and the read functions work then). Checks each joint
 * (mdyn_can_joint_config_check) and computes its integer-unit factors
 * (mdyn_can_joint_units_init: CiA 402 positions, velocities and torques
 * convert through them, exactly, any int32 count) and checks the IDs: no two joints receive on an
 * ID they could not tell apart (MIT joints of one layout may share a reply
 * ID when their motor IDs differ in the byte / nibble the layout carries),
 * no ID is both sent and received, no two Robstride joints share a motor ID,
 * no two joints are commanded on one ID
 * (except the NMT and SYNC broadcasts of CiA 402), and with a CiA 402 joint
 * on the bus no MIT reply comes on 0x000 (NMT) or 0x080 (SYNC).
 * MDYN_OK; MDYN_ERR_NULL; MDYN_ERR_TOO_MANY_JOINTS (n < 1 or above the
 * maximum); MDYN_ERR_CAN_BAD_CONFIG (a joint, or two overlapping; *bus is
 * then zeroed). O(n^2). All joints start DISABLED with nothing received.
 * The joints are read here once: checked, their unit factors and the
 * fixed bytes of the MIT torque command (p = v = kp = kd = 0) computed,
 * so that the cycle's functions (handle_frame, poll, send_torques) check
 * only the frames and numbers of the cycle. joints[] must stay as it was
 * (it is const to the bus): to change a joint, change the array and call
 * mdyn_jointbus_init again.
 */
int mdyn_jointbus_init(mdyn_jointbus *bus, const mdyn_can_joint_config *joints, int n,
                       const mdyn_can_transport *transport);

/*
 * The joint a frame belongs to, by arbitration ID: its index, or
 * MDYN_ERR_CAN_UNKNOWN_ID (also for error frames, and extended IDs of no
 * Robstride joint). Which IDs a joint owns: MIT its reply ID (with the
 * motor ID in byte 0, or its low nibble for Damiao, when several motors
 * share it); ODrive the 32 IDs of its node; CiA 402 its mapped TPDOs,
 * heartbeat and EMCY; MyActuator 0x240 + ID; Robstride the extended IDs of
 * types 2, 17 and 21 with its motor ID in bits 15..8 and its host ID in
 * bits 7..0, type 21 in the opposite order too, and its get-ID reply. For a frame on
 * a MIT reply ID that cannot be attributed: MDYN_ERR_CAN_BAD_FRAME (no
 * byte 0, wrong frame kind), MDYN_ERR_CAN_BAD_VALUE (the ID has one motor
 * and byte 0 names another). MDYN_ERR_NULL. Does not change the bus. O(n).
 */
int mdyn_jointbus_find(const mdyn_jointbus *bus, const mdyn_can_frame *f);

/*
 * Consumes one received frame: error frames are counted (bus-off, overruns
 * too) and return MDYN_ERR_CAN_ERROR_FRAME / MDYN_ERR_CAN_BUS_OFF /
 * MDYN_ERR_CAN_RX_OVERRUN; a frame on no configured ID returns
 * MDYN_ERR_CAN_UNKNOWN_ID; a frame of a joint that fails to decode returns
 * the codec's code (MDYN_ERR_CAN_BAD_FRAME, _BAD_VALUE, _WRONG_MESSAGE) and
 * changes nothing but the counters; a valid frame updates the joint and
 * returns its index (>= 0). The frame's time is f->timestamp_us, or now_us
 * when that is 0. MDYN_ERR_NULL. O(n); O(1) for an MIT reply of the joint
 * after the one heard last (replies in the order of the commands): that
 * joint is tried before the search. No division but the MIT fields'
 * dequantisation (one each).
 */
int mdyn_jointbus_handle_frame(mdyn_jointbus *bus, const mdyn_can_frame *f, uint64_t now_us);

/*
 * Drains the transport: waits at most timeout_us for the first frame, then
 * takes what is already queued (timeout 0) up to max_frames in all, handing
 * each to handle_frame (whose codes are counted, not returned). Never waits
 * longer than timeout_us in total beyond the transport's own polling time.
 * Returns the number of frames handled (>= 0), MDYN_ERR_NULL (no bus or no
 * transport), or a negative code of receive() other than
 * MDYN_ERR_CAN_RX_OVERRUN (counted as rx_errors; frames handled before it
 * are kept). O(max_frames * n). The transport's clock is read only for a
 * frame without a timestamp.
 */
int mdyn_jointbus_poll(mdyn_jointbus *bus, uint32_t timeout_us, uint32_t max_frames);

/*
 * 1 when joint j is fresh at now_us (see the top of this header), 0 when
 * stale (or never heard from); MDYN_ERR_NULL; MDYN_ERR_BAD_INDEX. O(1).
 */
int mdyn_jointbus_is_fresh(const mdyn_jointbus *bus, int j, uint64_t now_us);

/* Bit j set for each stale joint j (0 when bus is NULL). O(n). */
uint32_t mdyn_jointbus_stale_mask(const mdyn_jointbus *bus, uint64_t now_us);

/*
 * Copies the joints' positions, velocities and torques (SI) into the
 * arrays of n entries (each may be NULL). MDYN_OK; MDYN_ERR_NULL. O(n).
 */
int mdyn_jointbus_read(const mdyn_jointbus *bus, mdyn_real *q, mdyn_real *qd, mdyn_real *tau);

/*
 * Sends one torque command (Nm at the joint) to joint j: clamps the joint
 * torque to the torque limit, converts (the joint's torque scale and
 * offset inverted, mdyn_can_joint.h: one product, no division), clamps to
 * the protocol's range (MIT and Robstride T range, CiA 402 / MyActuator
 * int16; either clamp counted), encodes (MIT and Robstride operation control: p = v = kp = kd
 * = 0, t = torque; MyActuator: torque closed loop in 0.01 A through the
 * torque constant; ODrive: Set_Input_Torque;
 * CiA 402: RPDO with the sequence's controlword, operation enabled once
 * enabled), sends. Does not send SYNC. MDYN_OK; MDYN_ERR_NULL;
 * MDYN_ERR_BAD_INDEX; MDYN_ERR_NONFINITE_TAU (nothing sent, counted);
 * the transport's code (counted as tx failure). O(1).
 */
int mdyn_jointbus_send_torque(mdyn_jointbus *bus, int j, mdyn_real tau);

/* A hold command in joint units: the drive's own PD loop about (q, qd) with
 * gains kp (N m/rad), kd (N m s/rad) plus the feed-forward torque tau (N m),
 * all at the joint. */
typedef struct mdyn_joint_hold {
    mdyn_real q;
    mdyn_real qd;
    mdyn_real kp;
    mdyn_real kd;
    mdyn_real tau;
} mdyn_joint_hold;

/*
 * Sends joint j a hold command that its drive's own loop closes (MIT and
 * Damiao MIT mode, Robstride operation control: p, v, kp, kd and t in one
 * frame): the drive applies kp (q - q_meas) + kd (qd - qd_meas) + tau at
 * its own rate, from its own encoder, with no bus delay in the loop. The
 * conversion to the motor's side: p and v as positions and velocities
 * (mdyn_can_joint_position_from_si, _velocity_from_si), tau as a torque
 * command (clamped to torque_limit, counted, then inverted as
 * send_torque), and the gains through the gear and the torque scale:
 * kp_motor = kp sp / (ks g^2), kd_motor = kd sv / (ks g^2) (sp, sv the
 * position and velocity scales), so that the joint sees kp and kd. Every
 * field is clamped to the motor's range (counted once per frame). The
 * joint torque of the loop itself is not bounded here: a drive with a
 * large error applies up to its T range; a caller that must bound it
 * (mdyn_calib_step_buses) sends a torque instead when its own estimate of
 * the total exceeds the limit. An MIT joint whose enable sequence runs gets
 * nothing (as send_torque). MDYN_OK; MDYN_ERR_NULL; MDYN_ERR_BAD_INDEX;
 * MDYN_ERR_NONFINITE_TAU (a field not finite: nothing sent, counted as a
 * non-finite command); MDYN_ERR_BAD_ARG (kp or kd negative);
 * MDYN_ERR_UNSUPPORTED (a protocol without a drive-side PD here: CiA 402,
 * ODrive, MyActuator; or a joint whose positions are counts per turn): the
 * caller sends a torque (mdyn_jointbus_send_torque) with its own PD; the
 * transport's code. O(1), a handful of multiplications and one division.
 */
int mdyn_jointbus_send_hold(mdyn_jointbus *bus, int j, const mdyn_joint_hold *h);

/*
 * One cycle's commands, as mdyn_jointbus_send_torques, where joint j with
 * bit j of hold_mask set and a drive-side PD (mdyn_jointbus_has_hold) gets
 * the hold command hold[j] (mdyn_jointbus_send_hold) instead of the torque
 * tau[j]; hold may be NULL when hold_mask is 0. Every number of the cycle
 * is checked first: one not finite sends nothing (counted,
 * MDYN_ERR_NONFINITE_TAU); a negative gain: MDYN_ERR_BAD_ARG, nothing
 * sent. SYNC after CiA 402 joints as send_torques. Other returns as
 * send_torques. O(n).
 */
int mdyn_jointbus_send_holds(mdyn_jointbus *bus, const mdyn_real *tau, const mdyn_joint_hold *hold,
                             uint32_t hold_mask);

/* 1 when mdyn_jointbus_send_hold takes joint j (MIT, Damiao, Robstride,
 * positions as scales), else 0 (also for a bad argument). O(1). */
int mdyn_jointbus_has_hold(const mdyn_jointbus *bus, int j);

/*
 * Sends tau[0..n-1] to all joints, then one SYNC when a CiA 402 joint is on
 * the bus and use_sync is set. If any torque is non-finite, nothing at all
 * is sent: MDYN_ERR_NONFINITE_TAU. A failed send does not stop the others;
 * the first failure code is returned. MDYN_OK; MDYN_ERR_NULL. O(n).
 */
int mdyn_jointbus_send_torques(mdyn_jointbus *bus, const mdyn_real *tau);

/*
 * The safe command, to every joint, for a controller that stops driving the
 * arm (stale feedback, a fault, shutdown): with damping > 0 (Nm s/rad at the
 * joint), pure damping on MIT and Robstride joints (p = v = kp = t = 0 and kd = damping /
 * (torque_scale gear_ratio^2) at the motor: the motor's own loop brakes the
 * joint and needs no fresh state from the host); zero torque on every other
 * joint, and on MIT joints with damping 0. Zero torque is zero in the
 * motor's own units: torque_offset is not added (the safe command asks
 * nothing of the motor; an offset is a calibration of the torques it is
 * asked for). Then one SYNC when a CiA 402 joint is on the
 * bus and use_sync is set. A failed send does not stop the others; the first
 * failure code is returned (counted as tx failures). MDYN_OK; MDYN_ERR_NULL
 * (also: no transport); MDYN_ERR_BAD_ARG (damping negative or not finite:
 * nothing sent). O(n).
 */
int mdyn_jointbus_send_safe(mdyn_jointbus *bus, mdyn_real damping);

/*
 * The transport's clock (microseconds), or fallback_us when the bus has no
 * transport (or bus is NULL). O(1).
 */
uint64_t mdyn_jointbus_now_us(const mdyn_jointbus *bus, uint64_t fallback_us);

/*
 * Starts the enable (or disable) sequence of joint j, or of every joint
 * when j is -1; the frames go out in mdyn_jointbus_service. A joint already
 * enabled (disabled) is left as is. From MDYN_JOINT_FAULT, the enable
 * sequence first clears the drive's error (see the top of this header);
 * from MDYN_JOINT_LOST or FAULT it runs in full again. A joint whose range
 * check was started (mdyn_jointbus_verify_start) and has not ended
 * MDYN_JOINT_VERIFY_OK is not enabled (with j = -1 the other joints are).
 * MDYN_OK; MDYN_ERR_NULL; MDYN_ERR_BAD_INDEX;
 * MDYN_ERR_CAN_RANGE_MISMATCH (a joint refused). O(n).
 */
int mdyn_jointbus_enable(mdyn_jointbus *bus, int j, uint64_t now_us);
int mdyn_jointbus_disable(mdyn_jointbus *bus, int j, uint64_t now_us);

/*
 * Advances the sequences at now_us: sends each sequence's next frames
 * when it has not sent yet, when new status arrived since its last send
 * (CiA 402) or when retry_us has passed; times sequences out; marks an
 * enabled joint whose feedback is stale MDYN_JOINT_LOST. Never blocks
 * beyond the transport's send; serves the range checks the same way
 * (mdyn_jointbus_verify_start) and reads the error status of enabled
 * MyActuator joints (status_interval_us; one frame at most per call). Call it
 * every cycle. Returns the number of joints still enabling
 * or disabling, plus those whose range check runs (>= 0), or the first transport failure (counted; the other
 * joints are still served); MDYN_ERR_NULL. O(n).
 */
int mdyn_jointbus_service(mdyn_jointbus *bus, uint64_t now_us);

/*
 * MIT joints: sends the set-zero frame (FE) to joint j; Robstride joints:
 * set mechanical zero (type 6, lost at power-off). MDYN_OK; MDYN_ERR_NULL;
 * MDYN_ERR_BAD_INDEX; MDYN_ERR_BAD_ARG (neither); the transport's code.
 * O(1).
 */
int mdyn_jointbus_set_zero(mdyn_jointbus *bus, int j);

/*
 * ODrive joints: sends a Get_Encoder_Estimates request (RTR) to joint j;
 * MyActuator joints: a multi-turn angle request (0x92, answered in 0.01
 * degree). Same codes as mdyn_jointbus_set_zero (MDYN_ERR_BAD_ARG:
 * neither). O(1).
 */
int mdyn_jointbus_request_feedback(mdyn_jointbus *bus, int j);

/*
 * Sets (or, with NULL, removes) the plausibility checks of every joint:
 * checks[0..n-1], n = the bus's joints (see mdyn_joint_plausibility).
 * MDYN_OK; MDYN_ERR_NULL (no bus); MDYN_ERR_BAD_ARG (a value not finite or
 * negative, an unknown action; nothing changed). O(n).
 */
int mdyn_jointbus_set_plausibility(mdyn_jointbus *bus, const mdyn_joint_plausibility *checks);

/*
 * The range check of Damiao drives, an optional startup step before
 * enabling: starts it for joint j, or for every joint when j is -1. For
 * each Damiao joint it reads the drive's registers PMAX, VMAX and TMAX
 * (21, 22, 23; mdyn_can_damiao.h), one after the other, in
 * mdyn_jointbus_service (never blocking; re-sent every retry_us, failed
 * after sequence_timeout_us: MDYN_JOINT_VERIFY_TIMEOUT, counted as a
 * sequence timeout), and compares them with the joint's range table
 * (mit_range: p_max = -p_min = PMAX, v_max = -v_min = VMAX, t_max =
 * -t_min = TMAX, each within 0.05 % of the table value + 0.0005). A
 * difference ends in MDYN_JOINT_VERIFY_MISMATCH (counted as
 * range_mismatches); until a check ends OK, mdyn_jointbus_enable refuses
 * the joint. Other joints get MDYN_JOINT_VERIFY_SKIPPED. Register requests
 * go to ID 0x7FF in the joint's frame kind (fd_flags); a reply on the
 * joint's reply ID is taken only while its read is outstanding and only
 * with the joint's motor ID, command 0x33 and the register asked for;
 * other register replies are counted as ignored, replies with a NaN or
 * infinite value as bad_value, and dropped. A joint that is not disabled
 * (or in fault) is not checked: with j >= 0 MDYN_ERR_BAD_ARG, with j = -1
 * it keeps its state. store: the caller's array of at least n entries for
 * the checks' state, which must outlive the bus; the first call zeroes it
 * and the bus keeps it (later calls may pass NULL, or the same array).
 * MDYN_OK; MDYN_ERR_NULL (bus, or no store given yet); MDYN_ERR_BAD_INDEX.
 * O(n). Links the register codec and the binary32 decoder; firmware that
 * never calls it does not, and its bus object carries no storage for it.
 */
int mdyn_jointbus_verify_start(mdyn_jointbus *bus, mdyn_jointbus_verify *store, int j, uint64_t now_us);

/*
 * What the range check of joint j found, for a message such as "joint 2
 * (motor 0x03): drive reports TMAX 28, table dm4340 says 27" (the joint
 * and motor names are the caller's, e.g. mdyn_busconfig): *out = the
 * check's state (drive values valid where `have` has the bit; all zero,
 * MDYN_JOINT_VERIFY_NONE, when no check was ever started) and table[0..2]
 * = the range table's p_max, v_max, t_max. MDYN_OK; MDYN_ERR_NULL;
 * MDYN_ERR_BAD_INDEX. O(1).
 */
int mdyn_jointbus_verify_status(const mdyn_jointbus *bus, int j, mdyn_jointbus_verify *out, mdyn_real table[3]);

#endif /* MDYN_JOINTBUS_H */
