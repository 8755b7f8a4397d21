/*
 * mdyn_host.h - host-side helpers of the command-line programs (gravcomp,
 * virtual_arm): loading a model written by tools/urdf2mdyn --format text
 * (docs/models.md), choosing a bundled model by name, and parsing option
 * values with messages that name the option. Host code: uses stdio.
 */
#ifndef MDYN_HOST_H
#define MDYN_HOST_H

#include <stddef.h>
#include <stdio.h>

#include "mdyn/mdyn.h"

/*
 * Loads a model in the mdyn model text format from `path` into *m (reset
 * first). On failure returns a negative code and writes "PATH:LINE: what"
 * into err (errlen bytes, always NUL-terminated): MDYN_ERR_NULL;
 * MDYN_ERR_BAD_ARG (cannot open, syntax: unknown keyword, missing or extra
 * numbers, wrong order or count, unsupported version); or the code of the
 * mdyn_model_* function that rejected a value (the message names the joint).
 */
int mdyn_host_load_model_text(const char *path, mdyn_model *m, char *err, size_t errlen);

/* The same from an open stream; `name` is used in the messages. */
int mdyn_host_read_model_text(FILE *in, const char *name, mdyn_model *m, char *err, size_t errlen);

/* Which model a program uses: a bundled one by name, or a text file. */
typedef struct mdyn_host_model_args {
    const char *robot;      /* bundled model name */
    const char *model_file; /* text model, overrides robot */
    int list_only;          /* --list-robots was given */
} mdyn_host_model_args;

void mdyn_host_model_args_init(mdyn_host_model_args *a, const char *default_robot);
/*
 * Takes --robot NAME, --model FILE, --list-robots: returns how many argv
 * entries it consumed (1 or 2), 0 when `opt` is none of them, -1 (message
 * printed) when a value is missing.
 */
int mdyn_host_model_arg(mdyn_host_model_args *a, const char *opt, const char *value);
/* Loads the chosen model; 0 on success, else prints "PROG: ..." and returns -1. */
int mdyn_host_load_model(const mdyn_host_model_args *a, mdyn_model *m, const char *prog);
/* Prints the bundled models' names, one a line; returns 0. */
int mdyn_host_list_robots(FILE *out);

/* Parses a finite number; 0 on success, else prints "OPT: ..." and returns -1. */
int mdyn_host_parse_double(const char *s, double *out, const char *opt);
/* Parses up to max numbers separated by sep; returns the count or -1 (printed). */
int mdyn_host_parse_list(const char *s, double *out, int max, char sep, const char *opt);

/* A point payload: link, mass and centre of mass in the link frame. */
typedef struct mdyn_host_payload {
    int link; /* -1: none */
    double mass;
    double com[3];
} mdyn_host_payload;
/* Parses L:M or L:M:X,Y,Z; 0 on success, else prints and returns -1. */
int mdyn_host_parse_payload(const char *s, mdyn_host_payload *p, const char *opt);

#endif /* MDYN_HOST_H */
