/*
 * mdyn_vdrive.h - the drive side of each joint-bus protocol, for the
 * simulated arm (virtual_arm): the frames a real drive takes, the frames it
 * sends back, its enable state and faults, on top of the simulated
 * actuators of mdyn_simarm.h (which apply the torque and integrate the arm).
 *
 * Protocols (mdyn_vdrive_find; one table entry each, with two functions:
 * `frame` for a received frame and `tick` for what the drive sends or
 * decides by itself as time passes):
 *   "mit"         original MIT firmware: motor IDs first_id + j, one reply
 *                 (original layout, DLC 6) per frame on master_id; enter /
 *                 exit motor mode (FC / FD); the firmware's watchdog (zero
 *                 torque after watchdog_us, still in motor mode: mdyn_simarm).
 *   "mit-damiao"  Damiao: the same commands; replies in the Damiao layout on
 *                 a per-motor master ID (master_id + j), state nibble 0 until
 *                 enabled by FC, 1 enabled, 0xA (overcurrent) after a drive
 *                 fault; FD disables; FF..FB clears the error (then FC
 *                 enables); MOSFET and rotor temperatures; the watchdog as
 *                 MIT. The register protocol (mdyn_can_damiao.h): reads on
 *                 0x7FF of PMAX, VMAX, TMAX (the joint's range, see
 *                 mdyn_vdrive_set_damiao_range), MST_ID, ESC_ID and
 *                 CTRL_MODE (1, MIT) answered on the master ID; writes and
 *                 saves are not simulated (no answer). With cfg.fd the
 *                 drives also take CAN FD frames (8 bytes, with or without
 *                 bit-rate switch) and answer each in the kind it came in.
 *   "robstride"   Robstride / CyberGear private protocol (mdyn_can_robstride.h,
 *                 29-bit IDs): motor IDs first_id + j (1..255), feedback
 *                 (type 2) to the host ID master_id (default 0) after every
 *                 operation control (type 1), enable (3), stop (4) and set
 *                 zero (6, not simulated: the encoder keeps its zero);
 *                 mode 2 (run) while enabled, 0 (reset) otherwise; a drive
 *                 fault is an over-temperature: a fault report (type 21,
 *                 fault word MDYN_VDRIVE_RS_FAULT_WORD) at once, then fault
 *                 bit MDYN_RS_FAULT_OVERTEMPERATURE in every feedback, out
 *                 of run mode until a stop with byte 0 = 1 (clear faults);
 *                 temperature in 0.1 deg C; the watchdog as MIT.
 *   "myactuator"  MyActuator RMD-X V3 (mdyn_can_myactuator.h): requests on
 *                 0x140 + motor ID (first_id + j, 1..32), replies on
 *                 0x240 + ID: torque closed loop 0xA1 (iq in 0.01 A,
 *                 rated_torque Nm per A at the output; enables the loop),
 *                 0x9C feedback, 0x9A status 1 (temperature, 48 V, error
 *                 flags), 0x92 multi-turn angle, 0x81 stop and 0x80
 *                 shutdown (disable; shutdown also clears the error); a
 *                 drive fault sets error flag MDYN_VDRIVE_MYACT_OVERCURRENT
 *                 (0x0010) and stops the loop, refused (no torque) until
 *                 the shutdown; the watchdog as MIT.
 *   "cia402"      CANopen node first_id + j: NMT (boot-up heartbeat at power
 *                 on, pre-operational, operational on NMT start, stopped,
 *                 reset), heartbeat every heartbeat_us, the default PDO
 *                 mapping of mdyn_can_cia402.h: RPDO1 taken in operational
 *                 and acted on at the next SYNC (controlword through the
 *                 power state machine of mdyn_cia402_simulate, target torque
 *                 in per mille of rated_torque, torque only in operation
 *                 enabled and mode 4 or 10), TPDO1 and TPDO2 after every
 *                 SYNC (and every tpdo_us when set); a drive fault: fault state (0x0208) and EMCY 0x2310
 *                 (cleared by a fault reset, EMCY 0x0000); the watchdog as
 *                 MIT (zero torque) when RPDOs stop.
 *   "odrive"      CANSimple axis first_id + j: heartbeat every heartbeat_us
 *                 (axis error, axis state: idle until Set_Axis_Requested_State
 *                 closed loop, refused while an error is set),
 *                 Set_Controller_Mode (torque mode needed for torque),
 *                 Set_Input_Torque, Get_Encoder_Estimates every feedback_us
 *                 and on request (RTR), Clear_Errors. Every frame addressed
 *                 to the axis feeds its watchdog: after watchdog_us without
 *                 one in closed loop the axis sets WATCHDOG_TIMER_EXPIRED
 *                 (0x800) and goes idle, as ODrive firmware does; a drive
 *                 fault sets MOTOR_FAILED (0x40) and goes idle.
 * A drive that is not enabled applies no torque. Positions are reported as
 * the arm's angle plus the joint's encoder offset (mdyn_vdrive_joint);
 * gear ratio 1 and direction +1 everywhere; MIT, Damiao and Robstride values
 * over the joint's range (the simarm's, unless set otherwise), ODrive in
 * turns, CiA 402 in counts_per_turn increments (velocity in increments/s),
 * MyActuator in degrees and degrees/s.
 *
 * Host code (doubles at the unit conversions); no heap, no printing. Not
 * reentrant per object.
 */
#ifndef MDYN_VDRIVE_H
#define MDYN_VDRIVE_H

#include <stddef.h>
#include <stdint.h>

#include "mdyn/mdyn_programs_config.h"
#include "mdyn/mdyn_can_cia402.h"
#include "mdyn/mdyn_can_odrive.h"
#include "mdyn/mdyn_can_robstride.h"
#include "mdyn/mdyn_can_myactuator.h"
#include "mdyn/mdyn_can_damiao.h"
#include "mdyn/mdyn_simarm.h"

/* Link-time configuration guard: the symbols carry the settings (mdyn_config.h). */
#define mdyn_vdrive_protocols MDYN_PROGRAMS_API(mdyn_vdrive_protocols)
#define mdyn_vdrive_find MDYN_PROGRAMS_API(mdyn_vdrive_find)
#define mdyn_vdrive_config_default MDYN_PROGRAMS_API(mdyn_vdrive_config_default)
#define mdyn_vdrive_init MDYN_PROGRAMS_API(mdyn_vdrive_init)
#define mdyn_vdrive_handle_frame MDYN_PROGRAMS_API(mdyn_vdrive_handle_frame)
#define mdyn_vdrive_tick MDYN_PROGRAMS_API(mdyn_vdrive_tick)
#define mdyn_vdrive_set_power MDYN_PROGRAMS_API(mdyn_vdrive_set_power)
#define mdyn_vdrive_drive_fault MDYN_PROGRAMS_API(mdyn_vdrive_drive_fault)
#define mdyn_vdrive_set_damiao_range MDYN_PROGRAMS_API(mdyn_vdrive_set_damiao_range)

/* Damiao state nibble values used here. */
#define MDYN_VDRIVE_DAMIAO_DISABLED 0u
#define MDYN_VDRIVE_DAMIAO_ENABLED 1u
#define MDYN_VDRIVE_DAMIAO_OVERCURRENT 0xAu
/* ODrive axis errors used here (ODrive 0.5 AxisError bits). */
#define MDYN_VDRIVE_ODRIVE_MOTOR_FAILED 0x40u
#define MDYN_VDRIVE_ODRIVE_WATCHDOG 0x800u
/* CiA 402 EMCY of a drive fault: continuous overcurrent, current bit of 0x1001. */
#define MDYN_VDRIVE_CIA402_EMCY_FAULT 0x2310u
/* MyActuator status 1 error flag of a drive fault: over current (MyActuator
 * V3 protocol, 0x9A; 2b-t/myactuator_rmd actuator_state/error_code.hpp). */
#define MDYN_VDRIVE_MYACT_OVERCURRENT 0x0010u
/* Robstride: the fault word of the type 21 report, bit 0 = motor
 * over-temperature (CyberGear manual 4.1.10, as test_can_robstride) */
#define MDYN_VDRIVE_RS_FAULT_WORD 0x00000001u

typedef struct mdyn_vdrive mdyn_vdrive;

/* A sink for the frames the drives send: 0 when sent, negative otherwise. */
typedef int (*mdyn_vdrive_send_fn)(void *ctx, const mdyn_can_frame *f);

/* One protocol: its name and its two functions (see the top). */
typedef struct mdyn_vdrive_protocol {
    const char *name;
    void (*frame)(mdyn_vdrive *d, const mdyn_can_frame *f, uint64_t now_us);
    void (*tick)(mdyn_vdrive *d, uint64_t now_us);
} mdyn_vdrive_protocol;

typedef struct mdyn_vdrive_config {
    uint32_t first_id;     /* motor / node ID of joint 0 (default 1) */
    uint32_t master_id;    /* MIT: the reply ID; Damiao: joint 0's (joint j: + j); Robstride: the
                            * host ID its feedback goes to (default 0) */
    uint32_t watchdog_us;  /* ODrive watchdog (MIT, Damiao, CiA 402: the simarm's) (default 25000) */
    uint32_t heartbeat_us; /* CiA 402 and ODrive heartbeat period (default 100000) */
    uint32_t feedback_us;  /* ODrive encoder estimates period (default 10000) */
    uint32_t tpdo_us;      /* CiA 402: TPDOs also every tpdo_us when operational (the event
                            * timer of transmission type 254), 0 = after SYNC only (default 0) */
    double counts_per_turn; /* CiA 402 increments per turn (default 65536) */
    double rated_torque;    /* CiA 402: Nm of 1000 per mille; MyActuator: Nm per A (default 1) */
    uint8_t fd;             /* Damiao: 1 = take CAN FD frames too, answer in kind (default 0) */
} mdyn_vdrive_config;

/* One drive's state. Read it; change it only through the functions below,
 * except encoder_offset, temperature and reply_id (set them any time). */
typedef struct mdyn_vdrive_joint {
    uint8_t powered;        /* 0: silent, applies nothing */
    uint8_t enabled;        /* MIT motor mode, Damiao enabled, CiA 402 operation enabled, ODrive closed loop */
    uint8_t fault;          /* a drive fault not cleared yet */
    uint8_t nmt;            /* CiA 402 NMT state (MDYN_CANOPEN_HB_*) */
    uint16_t statusword;    /* CiA 402 */
    uint16_t last_cw;       /* CiA 402: the controlword acted on last */
    uint8_t rpdo_pending;   /* CiA 402: an RPDO arrived since the last SYNC */
    uint8_t torque_mode;    /* ODrive: Set_Controller_Mode asked for torque control */
    uint8_t axis_state;     /* ODrive */
    uint8_t temperature;    /* Damiao MOSFET and rotor, degrees C (default 30) */
    uint32_t axis_error;    /* ODrive */
    uint32_t reply_id;      /* MIT/Damiao: the reply's ID; Robstride: the host ID replies go to;
                             * CiA 402 / ODrive / MyActuator: the node / motor ID it answers as */
    uint16_t myact_errors;  /* MyActuator status 1 error flags */
    mdyn_mit_range range;   /* MIT, Damiao, Robstride: the drive's own ranges (registers PMAX, VMAX, TMAX) */
    mdyn_cia402_command rpdo; /* CiA 402: the last RPDO */
    double encoder_offset;  /* rad added to the reported position */
    uint64_t last_rx_us;    /* ODrive watchdog */
    uint64_t next_heartbeat_us;
    uint64_t next_feedback_us;
} mdyn_vdrive_joint;

struct mdyn_vdrive {
    const mdyn_vdrive_protocol *proto;
    mdyn_simarm *sim;
    mdyn_vdrive_config cfg;
    int n;
    int duplicate; /* a second motor answers on this joint's ID too (-1: none) */
    double duplicate_q; /* ... standing at this angle, rad */
    mdyn_vdrive_joint joint[MDYN_MAX_DOF];
    mdyn_vdrive_send_fn send;
    void *send_ctx;
    /* while the sink runs: the drive whose frame it is (-1: not known), so
     * that a sink serving several interfaces sends it on that drive's */
    int tx_joint;
    uint32_t tx_frames;   /* frames sent */
    uint32_t tx_failures; /* the sink refused */
};

/* The protocol table; returns its size and sets *table. O(1). */
size_t mdyn_vdrive_protocols(const mdyn_vdrive_protocol **table);
/* The protocol of that name, or NULL. O(table). */
const mdyn_vdrive_protocol *mdyn_vdrive_find(const char *name);

/* The defaults above. void. */
void mdyn_vdrive_config_default(mdyn_vdrive_config *cfg);

/*
 * Binds n = sim->model->n drives of protocol proto to sim, sending through
 * send(send_ctx, frame). Every drive starts powered, not enabled, without a
 * fault (CiA 402: boot-up heartbeat at the first tick, then
 * pre-operational). MDYN_OK; MDYN_ERR_NULL; MDYN_ERR_BAD_ARG (IDs out of
 * the protocol's range: MIT/Damiao motor and reply IDs above 0x7FF, CiA 402
 * nodes outside 1..127, ODrive nodes above 63; a period 0; counts or rated
 * torque not positive). O(n).
 */
int mdyn_vdrive_init(mdyn_vdrive *d, const mdyn_vdrive_protocol *proto, mdyn_simarm *sim,
                     const mdyn_vdrive_config *cfg, mdyn_vdrive_send_fn send, void *send_ctx);

/* A received frame (advance the simulation to now_us first). O(n). */
void mdyn_vdrive_handle_frame(mdyn_vdrive *d, const mdyn_can_frame *f, uint64_t now_us);
/* What the drives do by themselves up to now_us (heartbeats, cyclic
 * feedback, watchdogs). Call it often (every physics step). O(n). */
void mdyn_vdrive_tick(mdyn_vdrive *d, uint64_t now_us);

/*
 * Drive j (or every drive for j = -1) loses power (on 0: silent, applies
 * nothing, forgets its enable state) or gets it back (on 1: answers again,
 * not enabled, no fault; CiA 402 boots). MDYN_OK; MDYN_ERR_NULL;
 * MDYN_ERR_BAD_INDEX. O(n).
 */
int mdyn_vdrive_set_power(mdyn_vdrive *d, int j, int on, uint64_t now_us);

/*
 * Drive j faults now: it stops applying torque and reports the fault its
 * protocol has (see the top; MIT original has no fault report: the motor
 * leaves motor mode, FC is its clear) until the fault is cleared and the
 * drive enabled again. MDYN_OK; MDYN_ERR_NULL; MDYN_ERR_BAD_INDEX. O(1).
 */
int mdyn_vdrive_drive_fault(mdyn_vdrive *d, int j, uint64_t now_us);

/*
 * Damiao drive j is configured with other ranges than the simarm's: its
 * registers PMAX, VMAX, TMAX read pmax, vmax, tmax, and it maps its
 * commands and replies over +-pmax, +-vmax, +-tmax (KP, KD as before), as
 * such a drive does, so a host that encodes with another table gets other
 * torques than it meant. MDYN_OK; MDYN_ERR_NULL; MDYN_ERR_BAD_INDEX;
 * MDYN_ERR_BAD_ARG (a value not finite or not above 0). O(1).
 */
int mdyn_vdrive_set_damiao_range(mdyn_vdrive *d, int j, double pmax, double vmax, double tmax);

#endif /* MDYN_VDRIVE_H */
