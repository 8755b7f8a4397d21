/* dh_util.c - see dh_util.h. */
#include "dh_util.h"

#include <stddef.h>

int mdyni_models_build_dh(mdyn_model *m, mdyn_dh_convention conv, const mdyn_dh_link links[], int count)
{
    mdyn_dh_row rows[MDYN_MAX_DOF];
    int rc = MDYN_OK;
    int i;
    if ((m == NULL) || (links == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((count < 1) || (count > MDYN_MAX_DOF)) {
        return MDYN_ERR_TOO_MANY_JOINTS;
    }
    mdyn_model_init(m);
    for (i = 0; i < count; ++i) {
        rows[i] = links[i].row;
    }
    rc = mdyn_model_add_dh_chain(m, conv, -1, rows, count);
    if (rc > 0) {
        rc = MDYN_OK; /* index of the first joint: 0 */
    }
    for (i = 0; (i < count) && (rc == MDYN_OK); ++i) {
        mdyn_real R[9];
        mdyn_real p[3];
        rc = mdyn_dh_link_frame(conv, &links[i].row, R, p);
        if (rc == MDYN_OK) {
            rc = mdyn_model_set_link_inertia_in_frame(m, i, R, p, links[i].mass, links[i].com,
                                                      links[i].inertia);
        }
    }
    if (rc != MDYN_OK) {
        mdyn_model_init(m);
    }
    return rc;
}
