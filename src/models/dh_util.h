/*
 * dh_util.h - shared helper of the bundled DH models (internal to
 * src/models/): builds a DH chain with per-link inertias given in DH frame i.
 */
#ifndef MDYN_MODELS_DH_UTIL_H
#define MDYN_MODELS_DH_UTIL_H

#include "mdyn/mdyn_models.h"

/* One link of a DH arm: the DH row, and the link's published inertial
 * parameters in DH frame i (mass, centre of mass, inertia about the centre
 * of mass, ixx ixy ixz iyy iyz izz). */
typedef struct mdyn_dh_link {
    mdyn_dh_row row;
    mdyn_real mass;
    mdyn_real com[3];
    mdyn_real inertia[6];
} mdyn_dh_link;

/*
 * Resets m, adds the chain of `count` links to the base and sets each
 * link's inertia through mdyn_dh_link_frame(). MDYN_OK or the first error
 * (m reset to empty on error). count <= MDYN_MAX_DOF.
 */
#define mdyni_models_build_dh MDYN_CORE_API(mdyni_models_build_dh)
int mdyni_models_build_dh(mdyn_model *m, mdyn_dh_convention conv, const mdyn_dh_link links[], int count);

#endif /* MDYN_MODELS_DH_UTIL_H */
