/*
 * acc_variant.c - compiled once per scalar build (-DMDYN_SCALAR=float or
 * fixed) with that build's flags, linked with that build's libmdyn.a; the
 * const model tables (acc_tables.c, written by mdyn_model2c from the double
 * build) are compiled alongside in the same build.
 */
#include <stddef.h>

#include "mdyn/mdyn.h"
#include "acc_variant.h"

#define FN(name) ACC_N(name)

/* acc_tables.c: one const table per bundled robot, in mdyn_model_name order. */
extern const mdyn_model *const ACC_N(acc_tables)[];
extern const int ACC_N(acc_table_count);
#define acc_tables ACC_N(acc_tables)
#define acc_table_count ACC_N(acc_table_count)

static mdyn_model model;
static mdyn_data data;

int FN(acc_select)(int robot, int from_table)
{
    if (robot < 0 || robot >= acc_table_count) {
        return MDYN_ERR_BAD_INDEX;
    }
    if (from_table) {
        model = *acc_tables[robot];
        return mdyn_model_check(&model);
    }
    return mdyn_model_by_name(mdyn_model_name(robot), &model);
}

static void to_real(const double *x, mdyn_real *y, int n)
{
    int k;
    for (k = 0; k < n; ++k) y[k] = mdyn_real_from_double(x[k]);
}

static void to_double(const mdyn_real *y, double *x, int n)
{
    int k;
    for (k = 0; k < n; ++k) x[k] = mdyn_real_to_double(y[k]);
}

int FN(acc_gravity)(const double *q, double *tau)
{
    mdyn_real qr[MDYN_MAX_DOF];
    mdyn_real t[MDYN_MAX_DOF];
    int rc;
    to_real(q, qr, model.n);
    rc = mdyn_gravity(&model, &data, qr, t);
    to_double(t, tau, model.n);
    return rc;
}

int FN(acc_rnea)(const double *q, const double *qd, const double *qdd, double *tau)
{
    mdyn_real qr[MDYN_MAX_DOF];
    mdyn_real qdr[MDYN_MAX_DOF];
    mdyn_real qddr[MDYN_MAX_DOF];
    mdyn_real t[MDYN_MAX_DOF];
    int rc;
    to_real(q, qr, model.n);
    to_real(qd, qdr, model.n);
    to_real(qdd, qddr, model.n);
    rc = mdyn_rnea(&model, &data, qr, qdr, qddr, NULL, t);
    to_double(t, tau, model.n);
    return rc;
}
