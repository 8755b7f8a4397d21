/*
 * mdyn_model2c - writes a bundled model or a model text file (docs/models.md,
 * tools/urdf2mdyn --format text) as a ready `const mdyn_model` in C
 * (mdyn_model_c.h): firmware then needs no model building on the target.
 *   mdyn_model2c --robot panda --name panda_model > panda_model.c
 *   mdyn_model2c --model arm.txt --name arm_model > arm_model.c
 */
#include <stdio.h>
#include <string.h>

#include "mdyn/mdyn.h"
#include "mdyn/mdyn_model_c.h"
#include "mdyn/mdyn_options.h"

#define PROG "mdyn_model2c"

static void usage(FILE *out)
{
    fprintf(out, "usage: " PROG " (--robot NAME | --model FILE) [--name C_IDENTIFIER]\n"
                 "       " PROG " --list-robots\n"
                 "Writes the model as `const mdyn_model NAME = {...};` on standard output.\n"
                 "Bundled robots:\n");
    (void)mdyn_options_list_robots(out);
}

int main(int argc, char **argv)
{
    static mdyn_model m;
    const char *robot = NULL;
    const char *file = NULL;
    const char *name = "mdyn_model_table";
    int i;
    int rc;
    for (i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(argv[i], "--list-robots")) {
            return mdyn_options_list_robots(stdout);
        } else if (i + 1 < argc && !strcmp(argv[i], "--robot")) {
            robot = argv[++i];
        } else if (i + 1 < argc && !strcmp(argv[i], "--model")) {
            file = argv[++i];
        } else if (i + 1 < argc && !strcmp(argv[i], "--name")) {
            name = argv[++i];
        } else {
            fprintf(stderr, PROG ": unknown or incomplete option '%s'\n", argv[i]);
            usage(stderr);
            return 2;
        }
    }
    if ((robot == NULL) == (file == NULL)) {
        fprintf(stderr, PROG ": give exactly one of --robot and --model\n");
        return 2;
    }
    if (mdyn_options_load_model(PROG, robot, file, NULL, -1, &m) != 0) return 1;
    rc = mdyn_model_write_c(stdout, &m, name, (file != NULL) ? file : robot);
    if (rc != MDYN_OK) {
        fprintf(stderr, PROG ": cannot write '%s': %s\n", name,
                (rc == MDYN_ERR_BAD_ARG) ? "not a C identifier" : mdyn_strerror(rc));
        return 1;
    }
    return 0;
}
