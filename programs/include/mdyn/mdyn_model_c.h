/*
 * mdyn_model_c.h - writing a model as C source: a ready `const mdyn_model`
 * for firmware, in whatever scalar type the firmware is built with.
 *
 * The values are written as MDYN_REAL_C(literal) with 17 significant
 * digits, so the table is exact in the double build and correctly rounded
 * to float or Q16.16 by the compiler of the other builds: a model built
 * (and checked) on the host in double becomes a fixed-point model with no
 * model building, RPY or DH arithmetic on the target. Limits that are not
 * set are written as MDYN_NO_LIMIT / MDYN_NO_LOWER_LIMIT. Host code: stdio.
 */
#ifndef MDYN_MODEL_C_H
#define MDYN_MODEL_C_H

#include <stdio.h>

#include "mdyn/mdyn_programs_config.h"
#include "mdyn/mdyn.h"

/* Link-time configuration guard: the symbols carry the settings (mdyn_config.h). */
#define mdyn_model_write_c MDYN_PROGRAMS_API(mdyn_model_write_c)

/*
 * Writes `const mdyn_model NAME = {...};` (preceded by a comment naming the
 * source and the MDYN_MAX_DOF the table was written for) to out. The
 * reader's MDYN_MAX_DOF must be at least m->n; its table then has the
 * remaining slots zero (which mdyn_model_check accepts as unused).
 * Returns MDYN_OK; MDYN_ERR_NULL; MDYN_ERR_BAD_ARG if name is not a C
 * identifier; the code of mdyn_model_check if m is invalid;
 * MDYN_ERR_CAN_OS (errno kept) if writing failed.
 */
int mdyn_model_write_c(FILE *out, const mdyn_model *m, const char *name, const char *source);

#endif /* MDYN_MODEL_C_H */
