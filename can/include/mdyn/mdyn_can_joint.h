/*
 * mdyn_can_joint.h - one joint on a CAN bus: its configuration (protocol,
 * IDs, gear ratio, direction, zero offset, encoder scaling, torque limits,
 * MIT ranges, CiA 402 mapping) and THE conversions between protocol units
 * and SI joint units (rad, rad/s, Nm). Every other part of the CAN layer
 * (joint bus, host tools) converts through these functions only.
 *
 * Conversions, with d = direction (+1/-1), g = gear_ratio (motor turns per
 * joint turn), sp = position_scale, sv = velocity_scale (motor rad, rad/s per
 * protocol unit), st = torque scale (Nm at the motor per protocol unit: 1 for
 * MIT and ODrive, rated_torque / 1000 for CiA 402):
 *   q   = d * sp * raw_p / g - zero_offset      raw_p = d * (q + zero_offset) * g / sp
 *   qd  = d * sv * raw_v / g                    raw_v = d * qd * g / sv
 *   tau = d * st * raw_t * g                    raw_t = d * tau / (g * st)
 * (torque through the gear without losses). Protocol units: MIT rad, rad/s,
 * Nm at the motor's output; ODrive turns, turns/s, Nm; CiA 402 increments,
 * the drive's velocity unit, per mille of rated torque.
 * No OS, no heap; every function is O(1).
 */
#ifndef MDYN_CAN_JOINT_H
#define MDYN_CAN_JOINT_H

#include <stdint.h>

#include "mdyn/mdyn_can.h"
#include "mdyn/mdyn_can_mit.h"
#include "mdyn/mdyn_can_cia402.h"
#include "mdyn/mdyn_can_odrive.h"

/* Link-time configuration guard: the symbols carry the settings (mdyn_config.h). */
#define mdyn_can_joint_config_default MDYN_CAN_API(mdyn_can_joint_config_default)
#define mdyn_can_joint_config_check MDYN_CAN_API(mdyn_can_joint_config_check)
#define mdyn_can_joint_position_to_si MDYN_CAN_API(mdyn_can_joint_position_to_si)
#define mdyn_can_joint_velocity_to_si MDYN_CAN_API(mdyn_can_joint_velocity_to_si)
#define mdyn_can_joint_torque_to_si MDYN_CAN_API(mdyn_can_joint_torque_to_si)
#define mdyn_can_joint_position_from_si MDYN_CAN_API(mdyn_can_joint_position_from_si)
#define mdyn_can_joint_velocity_from_si MDYN_CAN_API(mdyn_can_joint_velocity_from_si)
#define mdyn_can_joint_torque_from_si MDYN_CAN_API(mdyn_can_joint_torque_from_si)
#define mdyn_can_joint_torque_command MDYN_CAN_API(mdyn_can_joint_torque_command)
#define mdyn_can_round_i16 MDYN_CAN_API(mdyn_can_round_i16)

/* Protocols (mdyn_can_joint_config.protocol). */
#define MDYN_CAN_PROTO_NONE 0u
#define MDYN_CAN_PROTO_MIT 1u        /* MIT mode, original reply layout */
#define MDYN_CAN_PROTO_MIT_DAMIAO 2u /* MIT mode, Damiao reply layout */
#define MDYN_CAN_PROTO_CIA402 3u     /* CANopen CiA 402, torque mode */
#define MDYN_CAN_PROTO_ODRIVE 4u     /* ODrive CANSimple */

/*
 * One joint. Fill it with mdyn_can_joint_config_default and change fields;
 * a table of these may be `static const` (in flash).
 */
typedef struct mdyn_can_joint_config {
    uint8_t protocol; /* MDYN_CAN_PROTO_* */
    /* MIT: motor ID = command frame ID (1..0x7FF; Damiao replies carry its low
     * nibble); ODrive: node 0..63; CiA 402: node 1..127. */
    uint16_t node_id;
    /* MIT only: the ID replies arrive on (the master ID; 0 by default in the
     * original firmware, shared by every motor; Damiao: per-motor master ID).
     * Unused for ODrive and CiA 402 (their IDs follow from node_id). */
    uint16_t reply_id;
    int8_t direction;      /* +1 or -1 */
    mdyn_real gear_ratio;  /* motor turns per joint turn, > 0 (1 when the motor reports output-side values) */
    mdyn_real zero_offset; /* rad at the joint: q = raw joint angle - zero_offset */
    mdyn_real position_scale; /* motor rad per protocol position unit, > 0 */
    mdyn_real velocity_scale; /* motor rad/s per protocol velocity unit, > 0 */
    mdyn_real rated_torque;   /* CiA 402: motor Nm of 1000 per mille (0x6076), > 0; else unused */
    mdyn_real torque_limit;   /* |joint torque command| limit, Nm, > 0 */
    uint32_t stale_after_us;  /* feedback older than this is stale, microseconds, > 0 */
    mdyn_mit_range mit_range; /* MIT: the motor's ranges; else unused */
    /* CiA 402: the PDO mapping, NULL = mdyn_cia402_default_mapping(); the
     * pointee must outlive the bus. Mode of operation sent in the RPDO. */
    const mdyn_cia402_mapping *cia402_mapping;
    int8_t cia402_mode;
    /* CiA 402: a heartbeat older than this marks the drive lost,
     * microseconds; 0 = do not monitor. */
    uint32_t heartbeat_timeout_us;
} mdyn_can_joint_config;

/*
 * Defaults for a protocol: node_id as given, reply_id 0 (MIT), direction +1,
 * gear 1, offset 0, position/velocity scale 1 (MIT), 2 pi (ODrive: turns),
 * 2 pi / 65536 (CiA 402: a 16-bit-per-turn encoder, increments/s), rated
 * torque 1 Nm, torque limit 1 Nm, stale after 50000 us, MIT ranges of
 * "mit-original", CiA 402 default mapping (NULL) in mode 10 (CST), heartbeat
 * timeout 300000 us (CiA 402). MDYN_OK; MDYN_ERR_NULL; MDYN_ERR_BAD_ARG (unknown
 * protocol; *c is then zeroed with protocol MDYN_CAN_PROTO_NONE). O(1).
 */
int mdyn_can_joint_config_default(mdyn_can_joint_config *c, uint32_t protocol, uint32_t node_id);

/*
 * Validates one joint: known protocol, node ID in the protocol's range
 * (MIT original 1..255, Damiao 1..0x7FF with a non-zero low nibble, ODrive
 * 0..63, CiA 402 1..127),
 * reply ID <= 0x7FF (MIT), direction +-1, gear ratio, scales, rated torque
 * (CiA 402) and torque limit finite and > 0, staleness > 0, zero offset
 * finite, CiA 402 mode 4 or 10 (torque modes), valid MIT ranges (MIT), valid mapping
 * (CiA 402). MDYN_OK; MDYN_ERR_NULL; MDYN_ERR_CAN_BAD_CONFIG. O(1).
 */
int mdyn_can_joint_config_check(const mdyn_can_joint_config *c);

/*
 * Protocol -> SI. Each returns MDYN_OK or MDYN_ERR_NULL, MDYN_ERR_NONFINITE_ARG
 * (raw not finite), MDYN_ERR_NONFINITE_RESULT (overflow); *si unchanged on
 * failure. The configuration is assumed valid (mdyn_can_joint_config_check).
 */
int mdyn_can_joint_position_to_si(const mdyn_can_joint_config *c, mdyn_real raw, mdyn_real *si);
int mdyn_can_joint_velocity_to_si(const mdyn_can_joint_config *c, mdyn_real raw, mdyn_real *si);
int mdyn_can_joint_torque_to_si(const mdyn_can_joint_config *c, mdyn_real raw, mdyn_real *si);

/* SI -> protocol units, the inverses, same codes. No limits applied. */
int mdyn_can_joint_position_from_si(const mdyn_can_joint_config *c, mdyn_real si, mdyn_real *raw);
int mdyn_can_joint_velocity_from_si(const mdyn_can_joint_config *c, mdyn_real si, mdyn_real *raw);
int mdyn_can_joint_torque_from_si(const mdyn_can_joint_config *c, mdyn_real si, mdyn_real *raw);

/*
 * A joint torque command (Nm) -> protocol units, clamped to +-torque_limit
 * first (*clamped, may be NULL, set to 1 when it was). MDYN_ERR_NONFINITE_TAU
 * for NaN or infinity (nothing converted); otherwise as above.
 */
int mdyn_can_joint_torque_command(const mdyn_can_joint_config *c, mdyn_real tau, mdyn_real *raw,
                                  int *clamped);

/*
 * A real -> int16 per mille (CiA 402), rounded to nearest and saturated to
 * +-32767 (*clamped, may be NULL, set to 1 when saturated).
 * MDYN_ERR_NONFINITE_ARG for NaN or infinity; MDYN_ERR_NULL. O(1).
 */
int mdyn_can_round_i16(mdyn_real x, int16_t *out, int *clamped);

#endif /* MDYN_CAN_JOINT_H */
