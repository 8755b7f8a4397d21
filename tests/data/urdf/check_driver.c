/*
 * check_driver.c - built by tests/integration/check_urdf2mdyn.sh against a model that
 * tools/urdf2mdyn just generated: includes the generated header
 * (MODEL_HEADER), builds the model with MODEL_FN (or, with MODEL_TABLE_FILE,
 * takes the const table MODEL_TABLE of --format table), checks it and compares
 * it with the committed Pinocchio reference REF (in REF_HEADER). Exit 0 if
 * every quantity is within tolerance (tests/data/ref_compare.h).
 */
#include <stdio.h>

#include "mdyn/mdyn.h"
#include "mdyn/mdyn_models.h"

#ifdef MODEL_TABLE_FILE
#include MODEL_TABLE_FILE /* tools/urdf2mdyn --format table: const mdyn_model MODEL_TABLE */
#else
#include MODEL_HEADER
#endif
#include "data/ref_compare.h"
#include REF_HEADER

int main(void)
{
    static mdyn_model m;
    ref_errors e;
#ifdef MODEL_TABLE_FILE
    int rc = MDYN_OK;
    m = MODEL_TABLE;
#else
    int rc = MODEL_FN(&m);
#endif
    if (rc != MDYN_OK) {
        printf("  %s: building the model failed: %s\n", REF.name, mdyn_strerror(rc));
        return 1;
    }
    rc = mdyn_model_check(&m);
    if (rc != MDYN_OK) {
        printf("  %s: mdyn_model_check: %s\n", REF.name, mdyn_strerror(rc));
        return 1;
    }
    ref_compare(&m, &REF, &e);
    return ref_report(REF.name, &e) ? 0 : 1;
}
