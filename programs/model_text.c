/*
 * model_text.c - the loader of the mdyn model text format (docs/models.md),
 * as tools/urdf2mdyn --format text writes it.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "mdyn/mdyn_model_text.h"

#define LINE_MAX_LEN 1024
#define MAX_TOKENS 16

typedef struct reader {
    FILE *in;
    const char *name;
    int line;
    char buf[LINE_MAX_LEN];
    char *tok[MAX_TOKENS];
    int ntok;
    int pushed; /* the tokens of the last line are read again by next_line */
    char *err;
    size_t errlen;
} reader;

static int fail(reader *r, int code, const char *fmt, ...)
{
    va_list ap;
    int k = snprintf(r->err, r->errlen, "%s:%d: ", r->name, r->line);
    va_start(ap, fmt);
    if (k >= 0 && (size_t)k < r->errlen) vsnprintf(r->err + k, r->errlen - (size_t)k, fmt, ap);
    va_end(ap);
    return code;
}

/* Reads the next line that is not blank or a comment into tokens; 1, 0 at EOF, <0 error. */
static int next_line(reader *r)
{
    if (r->pushed) {
        r->pushed = 0;
        return 1;
    }
    while (fgets(r->buf, sizeof r->buf, r->in) != NULL) {
        char *p, *save = NULL;
        size_t len = strlen(r->buf);
        r->line++;
        if (len > 0 && r->buf[len - 1] != '\n' && !feof(r->in))
            return fail(r, MDYN_ERR_BAD_ARG, "line longer than %d characters", LINE_MAX_LEN - 2);
        p = strchr(r->buf, '#');
        if (p != NULL) *p = '\0';
        r->ntok = 0;
        for (p = strtok_r(r->buf, " \t\r\n", &save); p != NULL; p = strtok_r(NULL, " \t\r\n", &save)) {
            if (r->ntok == MAX_TOKENS) return fail(r, MDYN_ERR_BAD_ARG, "too many fields");
            r->tok[r->ntok++] = p;
        }
        if (r->ntok > 0) return 1;
    }
    if (ferror(r->in)) return fail(r, MDYN_ERR_BAD_ARG, "read error: %s", strerror(errno));
    return 0;
}

static int parse_num(reader *r, const char *s, double *out, int allow_inf)
{
    char *end;
    double v;
    if (allow_inf && (!strcmp(s, "inf") || !strcmp(s, "+inf"))) { *out = HUGE_VAL; return 0; }
    if (allow_inf && !strcmp(s, "-inf")) { *out = -HUGE_VAL; return 0; }
    errno = 0;
    v = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v))
        return fail(r, MDYN_ERR_BAD_ARG, "'%s' is not a finite number", s);
    *out = v;
    return 0;
}

/* Expects `keyword n1 .. nk` on the next line. */
static int expect_numbers(reader *r, const char *keyword, int k, mdyn_real *out, int allow_inf)
{
    int rc = next_line(r), i;
    if (rc < 0) return rc;
    if (rc == 0) return fail(r, MDYN_ERR_BAD_ARG, "unexpected end of file, expected '%s'", keyword);
    if (strcmp(r->tok[0], keyword) != 0) return fail(r, MDYN_ERR_BAD_ARG, "expected '%s', found '%s'", keyword, r->tok[0]);
    if (r->ntok != k + 1) return fail(r, MDYN_ERR_BAD_ARG, "'%s' takes %d numbers, found %d", keyword, k, r->ntok - 1);
    for (i = 0; i < k; ++i) {
        double v;
        if (parse_num(r, r->tok[i + 1], &v, allow_inf)) return MDYN_ERR_BAD_ARG;
        out[i] = mdyn_real_from_double(v);
    }
    return MDYN_OK;
}

static int parse_int(reader *r, const char *s, int lo, int hi, int *out)
{
    double v;
    if (parse_num(r, s, &v, 0)) return MDYN_ERR_BAD_ARG;
    if (v != floor(v) || v < lo || v > hi) return fail(r, MDYN_ERR_BAD_ARG, "'%s' is not an integer in [%d, %d]", s, lo, hi);
    *out = (int)v;
    return 0;
}

static mdyn_real limit_value(mdyn_real v)
{
    /* inf (or, in the fixed-point build, anything beyond its range) */
    if (!mdyn_isfinite(v)) return mdyn_gt(v, MDYN_REAL_C(0.0)) ? MDYN_NO_LIMIT : MDYN_NO_LOWER_LIMIT;
    return v;
}

/* The optional torque lines after a joint's limits (torque_scale S,
 * torque_offset NM, each at most once, either order); the next line is
 * left for the caller. */
static int read_torque(reader *r, int index, const char *jname, mdyn_model_text_torque *t)
{
    int have_scale = 0, have_offset = 0;
    for (;;) {
        double v;
        int rc = next_line(r), scale;
        if (rc <= 0) return rc; /* an error, or the end: the caller's to report */
        scale = !strcmp(r->tok[0], "torque_scale");
        if (!scale && strcmp(r->tok[0], "torque_offset") != 0) {
            r->pushed = 1;
            return MDYN_OK;
        }
        if (scale ? have_scale : have_offset)
            return fail(r, MDYN_ERR_BAD_ARG, "joint %d '%s': '%s' given twice", index, jname, r->tok[0]);
        if (r->ntok != 2) return fail(r, MDYN_ERR_BAD_ARG, "'%s' takes 1 number, found %d", r->tok[0], r->ntok - 1);
        if (parse_num(r, r->tok[1], &v, 0)) return MDYN_ERR_BAD_ARG;
        if (scale && !(v >= 0.1 && v <= 10.0))
            return fail(r, MDYN_ERR_BAD_ARG, "joint %d '%s': torque_scale %g must be 0.1..10 (joint torque = "
                        "torque_scale x the motor's torque + torque_offset)", index, jname, v);
        if (!scale && fabs(v) > 1000.0)
            return fail(r, MDYN_ERR_BAD_ARG, "joint %d '%s': torque_offset %g N m is beyond +-1000", index, jname, v);
        if (scale) {
            have_scale = 1;
            if (t != NULL) { t->scale[index] = v; t->scale_line[index] = r->line; }
        } else {
            have_offset = 1;
            if (t != NULL) { t->offset[index] = v; t->offset_line[index] = r->line; }
        }
        if (t != NULL) t->any = 1;
    }
}

/* A name token into dst (MDYN_MODEL_TEXT_NAME_MAX + 1 bytes; NULL: only
 * checked); longer ones are refused, not cut. */
static int take_name(reader *r, const char *what, const char *tok, char *dst)
{
    const size_t len = strlen(tok);
    if (len > MDYN_MODEL_TEXT_NAME_MAX)
        return fail(r, MDYN_ERR_BAD_ARG, "%s name of %u characters, at most %d", what, (unsigned)len,
                    MDYN_MODEL_TEXT_NAME_MAX);
    if (dst != NULL) memcpy(dst, tok, len + 1);
    return MDYN_OK;
}

static int read_joint(reader *r, mdyn_model *m, int index, mdyn_model_text_torque *t, mdyn_model_text_names *names)
{
    mdyn_real R[9], p[3], axis[3], mass, com[3], inertia[6], arm, fr[3], lim[4];
    int parent, rc, idx;
    char jname[64];
    mdyn_joint_type type;
    rc = next_line(r);
    if (rc < 0) return rc;
    if (rc == 0 || strcmp(r->tok[0], "joint") != 0 || r->ntok != 7 || strcmp(r->tok[3], "parent") != 0 ||
        strcmp(r->tok[5], "type") != 0)
        return fail(r, MDYN_ERR_BAD_ARG, "expected 'joint %d NAME parent P type revolute|prismatic'", index);
    if (parse_int(r, r->tok[1], index, index, &idx)) return MDYN_ERR_BAD_ARG;
    if (parse_int(r, r->tok[4], -1, index - 1, &parent)) return MDYN_ERR_BAD_ARG;
    if (!strcmp(r->tok[6], "revolute")) type = MDYN_JOINT_REVOLUTE;
    else if (!strcmp(r->tok[6], "prismatic")) type = MDYN_JOINT_PRISMATIC;
    else return fail(r, MDYN_ERR_BAD_ARG, "joint type '%s' is neither revolute nor prismatic", r->tok[6]);
    if (take_name(r, "joint", r->tok[2], (names != NULL) ? names->joint[index] : NULL)) return MDYN_ERR_BAD_ARG;
    snprintf(jname, sizeof jname, "%s", r->tok[2]);
    if ((rc = expect_numbers(r, "rot", 9, R, 0)) || (rc = expect_numbers(r, "pos", 3, p, 0)) ||
        (rc = expect_numbers(r, "axis", 3, axis, 0)) || (rc = expect_numbers(r, "mass", 1, &mass, 0)) ||
        (rc = expect_numbers(r, "com", 3, com, 0)) || (rc = expect_numbers(r, "inertia", 6, inertia, 0)) ||
        (rc = expect_numbers(r, "armature", 1, &arm, 0)) || (rc = expect_numbers(r, "friction", 3, fr, 0)) ||
        (rc = expect_numbers(r, "limits", 4, lim, 1)))
        return rc;
    rc = mdyn_model_add_joint(m, parent, type, R, p, axis);
    if (rc < 0) return fail(r, rc, "joint %d '%s': %s", index, jname, mdyn_strerror(rc));
    rc = mdyn_model_set_link_inertia(m, index, mass, com, inertia);
    if (rc == MDYN_OK) rc = mdyn_model_set_armature(m, index, arm);
    if (rc == MDYN_OK) rc = mdyn_model_set_friction(m, index, fr[0], fr[1], fr[2]);
    if (rc == MDYN_OK)
        rc = mdyn_model_set_limits(m, index, limit_value(lim[0]), limit_value(lim[1]), limit_value(lim[2]),
                                   limit_value(lim[3]));
    if (rc != MDYN_OK) return fail(r, rc, "joint %d '%s': %s", index, jname, mdyn_strerror(rc));
    rc = read_torque(r, index, jname, t);
    return (rc < 0) ? rc : MDYN_OK;
}

int mdyn_model_text_read_torque(FILE *in, const char *name, mdyn_model *m, mdyn_model_text_torque *t, char *err,
                                size_t errlen)
{
    return mdyn_model_text_read_named(in, name, m, t, NULL, err, errlen);
}

int mdyn_model_text_read_named(FILE *in, const char *name, mdyn_model *m, mdyn_model_text_torque *t,
                               mdyn_model_text_names *names, char *err, size_t errlen)
{
    reader r;
    mdyn_real g[3];
    int rc, n, i, nframes;
    if (in == NULL || m == NULL || err == NULL || errlen == 0) return MDYN_ERR_NULL;
    if (t != NULL) {
        memset(t, 0, sizeof *t);
        for (i = 0; i < MDYN_MAX_DOF; ++i) t->scale[i] = 1.0;
    }
    if (names != NULL) memset(names, 0, sizeof *names);
    memset(&r, 0, sizeof r);
    r.in = in;
    r.name = (name != NULL) ? name : "(model)";
    r.err = err;
    r.errlen = errlen;
    err[0] = '\0';
    mdyn_model_init(m);
    rc = next_line(&r);
    if (rc < 0) return rc;
    if (rc == 0 || strcmp(r.tok[0], "mdyn-model") != 0 || r.ntok != 2)
        return fail(&r, MDYN_ERR_BAD_ARG, "not an mdyn model text file (expected 'mdyn-model 1')");
    if (strcmp(r.tok[1], "1") != 0) return fail(&r, MDYN_ERR_BAD_ARG, "unsupported format version %s", r.tok[1]);
    rc = next_line(&r);
    if (rc < 0) return rc;
    if (rc == 0 || strcmp(r.tok[0], "name") != 0 || r.ntok != 2) return fail(&r, MDYN_ERR_BAD_ARG, "expected 'name NAME'");
    if (take_name(&r, "model", r.tok[1], (names != NULL) ? names->model : NULL)) return MDYN_ERR_BAD_ARG;
    if ((rc = expect_numbers(&r, "gravity", 3, g, 0))) return rc;
    rc = mdyn_model_set_gravity(m, g);
    if (rc != MDYN_OK) return fail(&r, rc, "gravity: %s", mdyn_strerror(rc));
    rc = next_line(&r);
    if (rc < 0) return rc;
    if (rc == 0 || strcmp(r.tok[0], "joints") != 0 || r.ntok != 2) return fail(&r, MDYN_ERR_BAD_ARG, "expected 'joints N'");
    if (parse_int(&r, r.tok[1], 1, 1000, &n)) return MDYN_ERR_BAD_ARG;
    if (n > MDYN_MAX_DOF) return fail(&r, MDYN_ERR_TOO_MANY_JOINTS, "%d joints, this build holds at most MDYN_MAX_DOF = %d", n, MDYN_MAX_DOF);
    for (i = 0; i < n; ++i) {
        rc = read_joint(&r, m, i, t, names);
        if (rc != MDYN_OK) return rc;
    }
    /* Tip frames: checked for form, not used by the dynamics; kept with the
     * names when they are asked for (a calibration writes them back). */
    rc = next_line(&r);
    if (rc < 0) return rc;
    if (rc == 0 || strcmp(r.tok[0], "frames") != 0 || r.ntok != 2) return fail(&r, MDYN_ERR_BAD_ARG, "expected 'frames K'");
    if (parse_int(&r, r.tok[1], 0, 1000, &nframes)) return MDYN_ERR_BAD_ARG;
    for (i = 0; i < nframes; ++i) {
        mdyn_real R[9], p[3];
        int own;
        rc = next_line(&r);
        if (rc < 0) return rc;
        if (rc == 0 || strcmp(r.tok[0], "frame") != 0 || r.ntok != 5 || strcmp(r.tok[3], "joint") != 0)
            return fail(&r, MDYN_ERR_BAD_ARG, "expected 'frame %d NAME joint J'", i);
        if (parse_int(&r, r.tok[4], 0, n - 1, &own)) return MDYN_ERR_BAD_ARG;
        if (names != NULL) {
            mdyn_model_text_frame *fr = &names->frame[i];
            if (i >= MDYN_MODEL_TEXT_FRAMES_MAX)
                return fail(&r, MDYN_ERR_BAD_ARG, "frame %d: %d frames, at most %d are kept", i, nframes,
                            MDYN_MODEL_TEXT_FRAMES_MAX);
            if (take_name(&r, "frame", r.tok[2], fr->name)) return MDYN_ERR_BAD_ARG;
            fr->joint = own;
        }
        if ((rc = expect_numbers(&r, "rot", 9, R, 0)) || (rc = expect_numbers(&r, "pos", 3, p, 0))) return rc;
        if (names != NULL) {
            memcpy(names->frame[i].rot, R, sizeof R);
            memcpy(names->frame[i].pos, p, sizeof p);
            names->n_frames = i + 1;
        }
    }
    rc = next_line(&r);
    if (rc < 0) return rc;
    if (rc == 0 || strcmp(r.tok[0], "end") != 0 || r.ntok != 1) return fail(&r, MDYN_ERR_BAD_ARG, "expected 'end'");
    rc = next_line(&r);
    if (rc < 0) return rc;
    if (rc != 0) return fail(&r, MDYN_ERR_BAD_ARG, "text after 'end'");
    rc = mdyn_model_check(m);
    if (rc != MDYN_OK) return fail(&r, rc, "model: %s", mdyn_strerror(rc));
    return MDYN_OK;
}

int mdyn_model_text_read(FILE *in, const char *name, mdyn_model *m, char *err, size_t errlen)
{
    return mdyn_model_text_read_torque(in, name, m, NULL, err, errlen);
}

int mdyn_model_text_load(const char *path, mdyn_model *m, char *err, size_t errlen)
{
    return mdyn_model_text_load_torque(path, m, NULL, err, errlen);
}

int mdyn_model_text_load_torque(const char *path, mdyn_model *m, mdyn_model_text_torque *t, char *err, size_t errlen)
{
    return mdyn_model_text_load_named(path, m, t, NULL, err, errlen);
}

int mdyn_model_text_load_named(const char *path, mdyn_model *m, mdyn_model_text_torque *t,
                               mdyn_model_text_names *names, char *err, size_t errlen)
{
    FILE *in;
    int rc;
    if (path == NULL || m == NULL || err == NULL || errlen == 0) return MDYN_ERR_NULL;
    in = fopen(path, "r");
    if (in == NULL) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return MDYN_ERR_BAD_ARG;
    }
    rc = mdyn_model_text_read_named(in, path, m, t, names, err, errlen);
    fclose(in);
    return rc;
}

/* ---- the writer ---------------------------------------------------------- */

/* The neighbour of x one step of its type towards dir (+1 or -1). */
static mdyn_real real_step(mdyn_real x, int dir)
{
#if MDYN_SCALAR_IS_FIXED
    return mdyn_add(x, (dir > 0) ? MDYN_REAL_EPS : mdyn_neg(MDYN_REAL_EPS));
#elif MDYN_SCALAR_IS_FLOAT
    return nextafterf(x, (dir > 0) ? HUGE_VALF : -HUGE_VALF);
#else
    return nextafter(x, (dir > 0) ? HUGE_VAL : -HUGE_VAL);
#endif
}

static int same_real(mdyn_real a, mdyn_real b) { return memcmp(&a, &b, sizeof a) == 0; }

/* Steps tried on each side of a derived value's first guess (see below). */
#define WRITE_SEARCH_STEPS 4

/* Scales and per-component steps tried for the axis (see axis_to_write). */
#define AXIS_SEARCH_SCALES 8

/*
 * The axis to write for joint jt: one that mdyn_model_add_joint (as the
 * reader calls it) turns into exactly the stored axis. The stored axis
 * itself usually is; the renormalisation of a vector that is unit to
 * rounding can still move a component by a step, so the search tries
 * the stored axis scaled by 1 + k eps (k = 0, 1, -1, ..., +-8) with each
 * component moved by -1, 0 or +1 step of its type: at most 17 x 27
 * builder calls, in that order (the first found is taken). 0 if found.
 */
/* 1 when mdyn_model_add_joint turns cand into exactly jt's stored axis. */
static int axis_reads_back(const mdyn_joint *jt, mdyn_model *scratch, const mdyn_real cand[3])
{
    mdyn_model_init(scratch);
    if (mdyn_model_add_joint(scratch, -1, jt->type, jt->rot, jt->pos, cand) < 0) return 0;
    return same_real(scratch->joint[0].axis[0], jt->axis[0]) && same_real(scratch->joint[0].axis[1], jt->axis[1]) &&
           same_real(scratch->joint[0].axis[2], jt->axis[2]);
}

static int axis_to_write(const mdyn_joint *jt, mdyn_model *scratch, mdyn_real out[3])
{
    int ks, k;
    for (ks = 0; ks <= 2 * AXIS_SEARCH_SCALES; ++ks) {
        const int steps = (ks + 1) / 2;
        mdyn_real scale = MDYN_REAL_C(1.0), base[3];
        int s;
        for (s = 0; s < steps; ++s) scale = (ks % 2 == 1) ? mdyn_add(scale, MDYN_REAL_EPS) : mdyn_sub(scale, MDYN_REAL_EPS);
        for (s = 0; s < 3; ++s) base[s] = mdyn_mul(jt->axis[s], scale);
        for (k = 0; k < 27; ++k) {
            /* index 13 is no step on any component: tried first (k = 0 and 13 swap) */
            const int idx = (k == 0) ? 13 : ((k == 13) ? 0 : k);
            const int step[3] = {(idx % 3) - 1, ((idx / 3) % 3) - 1, (idx / 9) - 1};
            mdyn_real cand[3];
            for (s = 0; s < 3; ++s) cand[s] = (step[s] == 0) ? base[s] : real_step(base[s], step[s]);
            if (axis_reads_back(jt, scratch, cand)) {
                memcpy(out, cand, sizeof cand);
                return 0;
            }
        }
    }
    return -1;
}

/*
 * The model keeps 1 / coulomb_velocity (mdyn_model_set_friction); the
 * velocity to write is one whose reciprocal is exactly the stored rate:
 * 1 / rate, or one of its nearest neighbours in the type. 0 if found.
 */
static int coulomb_velocity_to_write(const mdyn_joint *jt, mdyn_model *scratch, mdyn_real *out)
{
    static const mdyn_real R[9] = {MDYN_REAL_C(1.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0),
                                   MDYN_REAL_C(0.0), MDYN_REAL_C(1.0), MDYN_REAL_C(0.0),
                                   MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(1.0)};
    static const mdyn_real p[3] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
    static const mdyn_real z[3] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(1.0)};
    const mdyn_real guess = mdyn_real_from_double(1.0 / mdyn_real_to_double(jt->coulomb_rate));
    int k;
    mdyn_model_init(scratch);
    if (mdyn_model_add_joint(scratch, -1, MDYN_JOINT_REVOLUTE, R, p, z) < 0) return -1;
    for (k = 0; k <= 2 * WRITE_SEARCH_STEPS; ++k) {
        /* 0, +1, -1, +2, -2, ... steps from the guess */
        const int steps = (k + 1) / 2, dir = (k % 2 == 1) ? 1 : -1;
        mdyn_real cand = guess;
        int s;
        for (s = 0; s < steps; ++s) cand = real_step(cand, dir);
        if (!mdyn_gt(cand, MDYN_REAL_C(0.0))) continue;
        if (mdyn_model_set_friction(scratch, 0, jt->viscous, jt->coulomb, cand) != MDYN_OK) continue;
        if (same_real(scratch->joint[0].coulomb_rate, jt->coulomb_rate)) {
            *out = cand;
            return 0;
        }
    }
    return -1;
}

static void put_reals(FILE *out, const char *keyword, const mdyn_real *v, int k)
{
    int i;
    fprintf(out, "  %s", keyword);
    for (i = 0; i < k; ++i) fprintf(out, " %.17g", mdyn_real_to_double(v[i]));
    fputc('\n', out);
}

/* 1 when the frames of *names are writable: a count in range, each with a
 * name the reader takes back, a joint of the model and finite numbers. */
static int frames_ok(const mdyn_model_text_names *names, int n)
{
    int i, k;
    if (names->n_frames < 0 || names->n_frames > MDYN_MODEL_TEXT_FRAMES_MAX) return 0;
    for (i = 0; i < names->n_frames; ++i) {
        const mdyn_model_text_frame *fr = &names->frame[i];
        if (fr->name[0] == '\0' || !mdyn_model_text_name_ok(fr->name) || fr->joint < 0 || fr->joint >= n) return 0;
        for (k = 0; k < 9; ++k) {
            if (!mdyn_isfinite(fr->rot[k])) return 0;
        }
        for (k = 0; k < 3; ++k) {
            if (!mdyn_isfinite(fr->pos[k])) return 0;
        }
    }
    return 1;
}

static void put_limit(FILE *out, mdyn_real v)
{
    if (same_real(v, MDYN_NO_LIMIT)) fputs(" inf", out);
    else if (same_real(v, MDYN_NO_LOWER_LIMIT)) fputs(" -inf", out);
    else fprintf(out, " %.17g", mdyn_real_to_double(v));
}

static int torque_ok(const mdyn_model_text_torque *t, int n)
{
    int i;
    if (t == NULL) return 1;
    for (i = 0; i < n; ++i) {
        if (!(t->scale[i] >= 0.1 && t->scale[i] <= 10.0)) return 0;
        if (!(fabs(t->offset[i]) <= 1000.0)) return 0;
    }
    return 1;
}

static void put_comment(FILE *out, const char *comment)
{
    const char *p = comment;
    while (p != NULL && *p != '\0') {
        const char *nl = strchr(p, '\n');
        const size_t len = (nl != NULL) ? (size_t)(nl - p) : strlen(p);
        fprintf(out, "# %.*s\n", (int)len, p);
        p = (nl != NULL) ? nl + 1 : NULL;
    }
}

int mdyn_model_text_name_ok(const char *name)
{
    size_t i;
    for (i = 0; name[i] != '\0'; ++i) {
        if (i >= MDYN_MODEL_TEXT_NAME_MAX || name[i] == '#' || strchr(" \t\r\n\v\f", name[i]) != NULL) return 0;
    }
    return 1;
}

int mdyn_model_text_write(FILE *out, const mdyn_model *m, const mdyn_model_text_torque *t, const char *comment)
{
    return mdyn_model_text_write_named(out, m, t, NULL, comment);
}

int mdyn_model_text_write_named(FILE *out, const mdyn_model *m, const mdyn_model_text_torque *t,
                                const mdyn_model_text_names *names, const char *comment)
{
    mdyn_model scratch; /* the reader's builder calls, to pick values that read back exactly */
    mdyn_real axis[MDYN_MAX_DOF][3], vc[MDYN_MAX_DOF];
    int i, rc;
    if (out == NULL || m == NULL) return MDYN_ERR_NULL;
    rc = mdyn_model_check(m);
    if (rc != MDYN_OK) return rc;
    if (!torque_ok(t, m->n)) return MDYN_ERR_BAD_ARG;
    if (names != NULL) {
        if (!mdyn_model_text_name_ok(names->model)) return MDYN_ERR_BAD_ARG;
        for (i = 0; i < m->n; ++i) {
            if (!mdyn_model_text_name_ok(names->joint[i])) return MDYN_ERR_BAD_ARG;
        }
        if (!frames_ok(names, m->n)) return MDYN_ERR_BAD_ARG;
    }
    /* Everything that can refuse is decided before the first byte. */
    for (i = 0; i < m->n; ++i) {
        const mdyn_joint *jt = &m->joint[i];
        if (mdyn_gt(jt->payload.mass, MDYN_REAL_C(0.0))) return MDYN_ERR_BAD_ARG;
        if (axis_to_write(jt, &scratch, axis[i]) != 0 || coulomb_velocity_to_write(jt, &scratch, &vc[i]) != 0)
            return MDYN_ERR_UNSUPPORTED;
    }
    put_comment(out, comment);
    fprintf(out, "mdyn-model 1\nname %s\n",
            (names != NULL && names->model[0] != '\0') ? names->model : MDYN_MODEL_TEXT_WRITE_NAME);
    fprintf(out, "gravity %.17g %.17g %.17g\n", mdyn_real_to_double(m->gravity[0]),
            mdyn_real_to_double(m->gravity[1]), mdyn_real_to_double(m->gravity[2]));
    fprintf(out, "joints %d\n", m->n);
    for (i = 0; i < m->n; ++i) {
        const mdyn_joint *jt = &m->joint[i];
        const mdyn_real fr[3] = {jt->viscous, jt->coulomb, vc[i]};
        if (names != NULL && names->joint[i][0] != '\0') {
            fprintf(out, "joint %d %s parent %d type %s\n", i, names->joint[i], jt->parent,
                    (jt->type == MDYN_JOINT_PRISMATIC) ? "prismatic" : "revolute");
        } else {
            fprintf(out, "joint %d " MDYN_MODEL_TEXT_WRITE_JOINT "%d parent %d type %s\n", i, i, jt->parent,
                    (jt->type == MDYN_JOINT_PRISMATIC) ? "prismatic" : "revolute");
        }
        put_reals(out, "rot", jt->rot, 9);
        put_reals(out, "pos", jt->pos, 3);
        put_reals(out, "axis", axis[i], 3);
        put_reals(out, "mass", &jt->link.mass, 1);
        put_reals(out, "com", jt->link.com, 3);
        put_reals(out, "inertia", jt->link.inertia, 6);
        put_reals(out, "armature", &jt->armature, 1);
        put_reals(out, "friction", fr, 3);
        fputs("  limits", out);
        put_limit(out, jt->q_min);
        put_limit(out, jt->q_max);
        put_limit(out, jt->qd_max);
        put_limit(out, jt->tau_max);
        fputc('\n', out);
        if (t != NULL && (t->scale_line[i] != 0 || t->scale[i] != 1.0))
            fprintf(out, "  torque_scale %.17g\n", t->scale[i]);
        if (t != NULL && (t->offset_line[i] != 0 || t->offset[i] != 0.0))
            fprintf(out, "  torque_offset %.17g\n", t->offset[i]);
    }
    fprintf(out, "frames %d\n", (names != NULL) ? names->n_frames : 0);
    for (i = 0; (names != NULL) && (i < names->n_frames); ++i) {
        const mdyn_model_text_frame *fr = &names->frame[i];
        fprintf(out, "frame %d %s joint %d\n", i, fr->name, fr->joint);
        put_reals(out, "rot", fr->rot, 9);
        put_reals(out, "pos", fr->pos, 3);
    }
    fputs("end\n", out);
    if (fflush(out) != 0 || ferror(out)) return MDYN_ERR_BAD_ARG;
    return MDYN_OK;
}
