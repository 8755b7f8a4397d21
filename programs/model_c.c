/*
 * model_c.c - a model as C source (mdyn_model_c.h).
 */
#include <ctype.h>
#include <stdio.h>
#include <string.h>

#include "mdyn/mdyn_can.h"
#include "mdyn/mdyn_model_c.h"

/* One value as MDYN_REAL_C(literal): 17 digits, always with a '.' or an
 * exponent so that the float build's F suffix makes a float literal. */
static void put_real(FILE *out, mdyn_real x, int limit)
{
    char buf[40];
    if (limit && !mdyn_lt(x, MDYN_NO_LIMIT)) {
        fputs("MDYN_NO_LIMIT", out);
        return;
    }
    if (limit && !mdyn_gt(x, MDYN_NO_LOWER_LIMIT)) {
        fputs("MDYN_NO_LOWER_LIMIT", out);
        return;
    }
    snprintf(buf, sizeof buf, "%.17g", mdyn_real_to_double(x));
    if (strpbrk(buf, ".eEn") == NULL) {
        strcat(buf, ".0");
    }
    fprintf(out, "MDYN_REAL_C(%s)", buf);
}

static void put_reals(FILE *out, const mdyn_real *x, int n)
{
    int k;
    fputc('{', out);
    for (k = 0; k < n; ++k) {
        if (k > 0) {
            fputs(", ", out);
        }
        put_real(out, x[k], 0);
    }
    fputc('}', out);
}

static void put_inertia(FILE *out, const mdyn_inertia *in)
{
    fputc('{', out);
    put_real(out, in->mass, 0);
    fputs(", ", out);
    put_reals(out, in->com, 3);
    fputs(", ", out);
    put_reals(out, in->inertia, 6);
    fputc('}', out);
}

static const char *type_name(mdyn_joint_type t)
{
    return (t == MDYN_JOINT_PRISMATIC) ? "MDYN_JOINT_PRISMATIC" : "MDYN_JOINT_REVOLUTE";
}

static const char *axis_name(mdyn_axis_code c)
{
    static const char *const names[] = {"MDYN_AXIS_X",     "MDYN_AXIS_Y",     "MDYN_AXIS_Z",      "MDYN_AXIS_NEG_X",
                                        "MDYN_AXIS_NEG_Y", "MDYN_AXIS_NEG_Z", "MDYN_AXIS_GENERAL"};
    return ((int)c >= 0 && (int)c <= (int)MDYN_AXIS_GENERAL) ? names[c] : "MDYN_AXIS_GENERAL";
}

static int is_identifier(const char *s)
{
    size_t k;
    if (!isalpha((unsigned char)s[0]) && s[0] != '_') return 0;
    for (k = 1; s[k] != '\0'; ++k) {
        if (!isalnum((unsigned char)s[k]) && s[k] != '_') return 0;
    }
    return 1;
}

int mdyn_model_write_c(FILE *out, const mdyn_model *m, const char *name, const char *source)
{
    int rc;
    int i;
    if (out == NULL || m == NULL || name == NULL) return MDYN_ERR_NULL;
    if (!is_identifier(name)) return MDYN_ERR_BAD_ARG;
    rc = mdyn_model_check(m);
    if (rc != MDYN_OK) return rc;
    fprintf(out,
            "/* %s: %d joints, written by mdyn_model_write_c from %s in the %s build.\n"
            " * Exact in double, rounded to the type by the compiler of a float or\n"
            " * fixed-point build; needs MDYN_MAX_DOF >= %d. */\n",
            name, m->n, (source != NULL) ? source : "a model", MDYN_SCALAR_IS_DOUBLE ? "double" :
            (MDYN_SCALAR_IS_FLOAT ? "float" : "fixed"), m->n);
    fprintf(out, "const mdyn_model %s = {\n    %d,\n    ", name, m->n);
    put_reals(out, m->gravity, 3);
    fputs(",\n    {\n", out);
    for (i = 0; i < m->n; ++i) {
        const mdyn_joint *jt = &m->joint[i];
        fprintf(out, "        /* joint %d */\n        {%d, %s, %s,\n         ", i, jt->parent, type_name(jt->type),
                axis_name(jt->axis_code));
        put_reals(out, jt->rot, 9);
        fputs(",\n         ", out);
        put_reals(out, jt->pos, 3);
        fputs(", ", out);
        put_reals(out, jt->axis, 3);
        fputs(",\n         {", out);
        put_real(out, jt->body.mass, 0);
        fputs(", ", out);
        put_reals(out, jt->body.h, 3);
        fputs(", ", out);
        put_reals(out, jt->body.inertia_o, 6);
        fputs("},\n         ", out);
        put_real(out, jt->armature, 0);
        fputs(",\n         ", out);
        put_inertia(out, &jt->link);
        fputs(",\n         ", out);
        put_inertia(out, &jt->payload);
        fputs(",\n         ", out);
        put_real(out, jt->viscous, 0);
        fputs(", ", out);
        put_real(out, jt->coulomb, 0);
        fputs(", ", out);
        put_real(out, jt->coulomb_rate, 0);
        fputs(", ", out);
        put_real(out, jt->q_min, 1);
        fputs(", ", out);
        put_real(out, jt->q_max, 1);
        fputs(", ", out);
        put_real(out, jt->qd_max, 1);
        fputs(", ", out);
        put_real(out, jt->tau_max, 1);
        fputs("},\n", out);
    }
    fputs("    }\n};\n", out);
    return ferror(out) ? MDYN_ERR_CAN_OS : MDYN_OK;
}
