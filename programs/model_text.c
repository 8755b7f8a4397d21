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

static int read_joint(reader *r, mdyn_model *m, int index)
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
    return MDYN_OK;
}

int mdyn_model_text_read(FILE *in, const char *name, mdyn_model *m, char *err, size_t errlen)
{
    reader r;
    mdyn_real g[3];
    int rc, n, i, nframes;
    if (in == NULL || m == NULL || err == NULL || errlen == 0) return MDYN_ERR_NULL;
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
    if ((rc = expect_numbers(&r, "gravity", 3, g, 0))) return rc;
    rc = mdyn_model_set_gravity(m, g);
    if (rc != MDYN_OK) return fail(&r, rc, "gravity: %s", mdyn_strerror(rc));
    rc = next_line(&r);
    if (rc < 0) return rc;
    if (rc == 0 || strcmp(r.tok[0], "joints") != 0 || r.ntok != 2) return fail(&r, MDYN_ERR_BAD_ARG, "expected 'joints N'");
    if (parse_int(&r, r.tok[1], 1, 1000, &n)) return MDYN_ERR_BAD_ARG;
    if (n > MDYN_MAX_DOF) return fail(&r, MDYN_ERR_TOO_MANY_JOINTS, "%d joints, this build holds at most MDYN_MAX_DOF = %d", n, MDYN_MAX_DOF);
    for (i = 0; i < n; ++i) {
        rc = read_joint(&r, m, i);
        if (rc != MDYN_OK) return rc;
    }
    /* Tip frames: checked for form, not used by the dynamics. */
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
        if ((rc = expect_numbers(&r, "rot", 9, R, 0)) || (rc = expect_numbers(&r, "pos", 3, p, 0))) return rc;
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

int mdyn_model_text_load(const char *path, mdyn_model *m, char *err, size_t errlen)
{
    FILE *in;
    int rc;
    if (path == NULL || m == NULL || err == NULL || errlen == 0) return MDYN_ERR_NULL;
    in = fopen(path, "r");
    if (in == NULL) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return MDYN_ERR_BAD_ARG;
    }
    rc = mdyn_model_text_read(in, path, m, err, errlen);
    fclose(in);
    return rc;
}
