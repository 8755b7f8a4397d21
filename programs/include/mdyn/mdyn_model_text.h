/*
 * mdyn_model_text.h - loading a model written in the mdyn model text format
 * (docs/models.md), as tools/urdf2mdyn --format text writes it, with
 * messages that name the file, the line and the joint. Host code: uses stdio.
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

#endif /* MDYN_MODEL_TEXT_H */
