/*
 * mdyn_model_text.h - loading a model written in the mdyn model text format
 * (docs/models.md), as tools/urdf2mdyn --format text writes it, with
 * messages that name the file, the line and the joint; and writing a model
 * in the same format. Host code: uses stdio.
 */
#ifndef MDYN_MODEL_TEXT_H
#define MDYN_MODEL_TEXT_H

#include <stddef.h>
#include <stdio.h>

#include "mdyn/mdyn_programs_config.h"
#include "mdyn/mdyn.h"

/* Link-time configuration guard: the symbols carry the settings (mdyn_config.h). */
#define mdyn_model_text_load MDYN_PROGRAMS_API(mdyn_model_text_load)
#define mdyn_model_text_read MDYN_PROGRAMS_API(mdyn_model_text_read)
#define mdyn_model_text_load_torque MDYN_PROGRAMS_API(mdyn_model_text_load_torque)
#define mdyn_model_text_read_torque MDYN_PROGRAMS_API(mdyn_model_text_read_torque)
#define mdyn_model_text_write MDYN_PROGRAMS_API(mdyn_model_text_write)
#define mdyn_model_text_load_named MDYN_PROGRAMS_API(mdyn_model_text_load_named)
#define mdyn_model_text_read_named MDYN_PROGRAMS_API(mdyn_model_text_read_named)
#define mdyn_model_text_write_named MDYN_PROGRAMS_API(mdyn_model_text_write_named)
#define mdyn_model_text_name_ok MDYN_PROGRAMS_API(mdyn_model_text_name_ok)

/*
 * Loads a model in the mdyn model text format from `path` into *m (reset
 * first). On failure returns a negative code and writes "PATH:LINE: what"
 * into err (errlen bytes, always NUL-terminated): MDYN_ERR_NULL;
 * MDYN_ERR_BAD_ARG (cannot open, syntax: unknown keyword, missing or extra
 * numbers, wrong order or count, unsupported version); or the code of the
 * mdyn_model_* function that rejected a value (the message names the joint).
 */
int mdyn_model_text_load(const char *path, mdyn_model *m, char *err, size_t errlen);

/* The same from an open stream; `name` is used in the messages. */
int mdyn_model_text_read(FILE *in, const char *name, mdyn_model *m, char *err, size_t errlen);

/*
 * Each joint's actuator torque correction as a model file may carry it
 * (docs/models.md: the optional lines `torque_scale S` and `torque_offset
 * NM` after a joint's limits, as a calibration writes them): the joint
 * torque the actuator produces = scale x the torque it is told or reports
 * + offset (mdyn_can_joint.h). Not part of mdyn_model: the dynamics do not
 * use it, the joint bus does (gravcomp copies it into the joints'
 * mdyn_can_joint_config; its precedence over the bus file is gravcomp's).
 */
typedef struct mdyn_model_text_torque {
    double scale[MDYN_MAX_DOF];   /* 0.1..10; 1 where not given */
    double offset[MDYN_MAX_DOF];  /* N m, |offset| <= 1000; 0 where not given */
    int scale_line[MDYN_MAX_DOF]; /* the line it was given on; 0: not given */
    int offset_line[MDYN_MAX_DOF];
    int any;                      /* 1 when any joint gave either */
} mdyn_model_text_torque;

/*
 * mdyn_model_text_load / _read that also return the torque lines in *t
 * (may be NULL: the lines are checked and dropped, which is what the two
 * functions above do). Errors as above; a torque line given twice for one
 * joint, without exactly one number, not finite, a scale outside 0.1..10
 * or an offset beyond +-1000 N m is MDYN_ERR_BAD_ARG naming the line and
 * the joint.
 */
int mdyn_model_text_load_torque(const char *path, mdyn_model *m, mdyn_model_text_torque *t, char *err, size_t errlen);
int mdyn_model_text_read_torque(FILE *in, const char *name, mdyn_model *m, mdyn_model_text_torque *t, char *err,
                                size_t errlen);

/* The names mdyn_model_text_write gives (mdyn_model holds none): the model
 * "mdyn_model", joint i "joint<i>"; mdyn_model_text_write_named takes
 * them from an mdyn_model_text_names. */
#define MDYN_MODEL_TEXT_WRITE_NAME "mdyn_model"
#define MDYN_MODEL_TEXT_WRITE_JOINT "joint"

/*
 * Writes *m to `out` in the mdyn model text format, so that
 * mdyn_model_text_read gives back the same mdyn_model, bit for bit, in every
 * number type (every field: n, gravity, and each joint's parent, type, axis
 * code, placement, axis, link, payload (none), derived body inertia,
 * armature, friction and coulomb_rate, limits). Each number is printed with
 * %.17g of its value as a double, which strtod reads back exactly, so that
 * in the float and fixed builds the file holds the exact value of the
 * float or Q16.16 number (not the decimal the model was first read from).
 * Two stored values are derived by the model's builders, and the writer
 * picks what to print so that the builders give them back: the axis
 * (renormalised by mdyn_model_add_joint; the stored axis, else the stored
 * axis scaled by 1 + k eps, |k| <= 8, with each component moved by at most
 * one step of its type) and the Coulomb
 * velocity (the model keeps its reciprocal; 1 / coulomb_rate or one of
 * its 4 nearest neighbours on each side).
 * Limits at MDYN_NO_LIMIT / MDYN_NO_LOWER_LIMIT are written "inf" / "-inf".
 * Names: the model has none; the file gets MDYN_MODEL_TEXT_WRITE_NAME and
 * joint names joint0, joint1, ...; no frames ("frames 0"; those of a
 * model read with its names: mdyn_model_text_write_named).
 * t (may be NULL): each joint's torque_scale line is written when its
 * scale is not 1 or scale_line is set, torque_offset likewise (not 0 or
 * offset_line set); %.17g, so the double reads back exactly.
 * comment (may be NULL): written first, each of its lines after "# ".
 * Returns MDYN_OK; MDYN_ERR_NULL (out or m); the code of mdyn_model_check
 * for an invalid model; MDYN_ERR_BAD_ARG for a joint with a payload (the
 * format has none: merge it into the link first), a torque scale outside
 * 0.1..10 or an offset beyond +-1000 N m (the reader would refuse them),
 * or a write error of the stream; MDYN_ERR_UNSUPPORTED when no printable
 * axis or Coulomb velocity reads back exactly (not met on any bundled or
 * test model; tests/integration/test_model_text.c). Nothing is written
 * unless every check before the first byte passes (a write error may leave
 * a partial file). Cost O(n): per joint one add_joint call, up to 17 x 27 where the axis
 * needs the search, and up to 9 set_friction calls; stack
 * about sizeof(mdyn_model) (a scratch model) + 4 reals per joint.
 * Not for interrupt context (stdio).
 */
int mdyn_model_text_write(FILE *out, const mdyn_model *m, const mdyn_model_text_torque *t, const char *comment);

/* Longest name (model or joint) the format takes, in bytes without the
 * NUL: a longer one is refused (MDYN_ERR_BAD_ARG, the line named), never
 * cut short. */
#define MDYN_MODEL_TEXT_NAME_MAX 127

/*
 * The names a model file gives (mdyn_model holds none): the model's (its
 * `name` line) and each joint's (its `joint I NAME ...` line), for a
 * program that writes the model back (a calibration) or names the joints
 * in its messages. An empty name is "not given".
 */
/* Frames kept with the names (a model file may list more, up to 1000:
 * read into an mdyn_model_text_names, more than this many is refused,
 * naming the line, rather than dropped). */
#define MDYN_MODEL_TEXT_FRAMES_MAX 32

/* A named frame fixed to a joint's frame (`frame K NAME joint J`, its `rot`
 * and `pos`): a tool or sensor frame. The dynamics do not use it; a program
 * that writes the model back keeps it. */
typedef struct mdyn_model_text_frame {
    char name[MDYN_MODEL_TEXT_NAME_MAX + 1];
    int joint;
    mdyn_real rot[9]; /* row-major, frame -> joint frame */
    mdyn_real pos[3]; /* origin in the joint frame, m */
} mdyn_model_text_frame;

typedef struct mdyn_model_text_names {
    char model[MDYN_MODEL_TEXT_NAME_MAX + 1];
    char joint[MDYN_MAX_DOF][MDYN_MODEL_TEXT_NAME_MAX + 1];
    int n_frames; /* 0..MDYN_MODEL_TEXT_FRAMES_MAX */
    mdyn_model_text_frame frame[MDYN_MODEL_TEXT_FRAMES_MAX];
} mdyn_model_text_names;

/*
 * mdyn_model_text_load_torque / _read_torque that also return the names in
 * *names (may be NULL), and the file's frames with them. Errors as there;
 * with names given, a file of more than MDYN_MODEL_TEXT_FRAMES_MAX frames
 * or a frame name longer than MDYN_MODEL_TEXT_NAME_MAX is MDYN_ERR_BAD_ARG
 * naming the line.
 */
int mdyn_model_text_load_named(const char *path, mdyn_model *m, mdyn_model_text_torque *t,
                               mdyn_model_text_names *names, char *err, size_t errlen);
int mdyn_model_text_read_named(FILE *in, const char *name, mdyn_model *m, mdyn_model_text_torque *t,
                               mdyn_model_text_names *names, char *err, size_t errlen);

/*
 * 1 when mdyn_model_text_write_named takes `name` (the reader takes it back
 * as one token): empty (not given), or at most MDYN_MODEL_TEXT_NAME_MAX
 * characters, none of them blank or '#'; else 0. Reads at most
 * MDYN_MODEL_TEXT_NAME_MAX + 1 bytes of it.
 */
int mdyn_model_text_name_ok(const char *name);

/*
 * mdyn_model_text_write with the names of *names (may be NULL): each name
 * given (not empty) is written in place of MDYN_MODEL_TEXT_WRITE_NAME or
 * joint<i>, and names->frame[0..n_frames-1] as the file's frames (%.17g,
 * as the joints), so that a model read with its names is written back
 * with them and its frames. A name that the reader would not take back as
 * one token (empty is fine, except for a frame; whitespace, '#', or longer
 * than MDYN_MODEL_TEXT_NAME_MAX), n_frames outside
 * 0..MDYN_MODEL_TEXT_FRAMES_MAX, a frame on a joint the model does not
 * have or a non-finite frame number is MDYN_ERR_BAD_ARG before the first
 * byte. Otherwise as mdyn_model_text_write.
 */
int mdyn_model_text_write_named(FILE *out, const mdyn_model *m, const mdyn_model_text_torque *t,
                                const mdyn_model_text_names *names, const char *comment);

#endif /* MDYN_MODEL_TEXT_H */
