/*
 * test_util.h - shared helpers of the mdyn tests: a deterministic random
 * generator, random valid models and states, the lecture's 2-link arms, and
 * norm-wise relative comparisons.
 */
#ifndef MDYN_TEST_UTIL_H
#define MDYN_TEST_UTIL_H

#include <stddef.h>
#include <stdint.h>
#include "mdyn/mdyn.h"
#include "test_real.h"

/* Default tolerances of the test suites, per scalar type. TU_TOL_TIGHT is
 * for algebraic identities between algorithms (rounding only). Fixed point
 * (Q16.16): one step is 1.5e-5 absolute, so relative errors of quantities
 * of order 1 are a few 1e-5, and an identity that chains several
 * algorithms loses a few steps more. */
#if MDYN_SCALAR_IS_DOUBLE
#define TU_TOL_TIGHT 1e-12
#define TU_TOL_LOOSE 1e-9
#elif MDYN_SCALAR_IS_FLOAT
#define TU_TOL_TIGHT 2e-4
#define TU_TOL_LOOSE 2e-3
#else
#define TU_TOL_TIGHT 2e-3
#define TU_TOL_LOOSE 1e-2
#endif


/* Seeds the generator (splitmix64); every suite seeds explicitly. */
void tu_seed(uint64_t seed);
/* Uniform in [lo, hi). */
double tu_uniform(double lo, double hi);
/* Uniform integer in [0, n). */
int tu_randint(int n);

/* Random rotation matrix (row-major) from random roll-pitch-yaw. */
void tu_random_rotation(mdyn_real R[9]);
/* Random valid inertial parameters: mass in [0.2, 3), com within 0.3 m,
 * inertia about com positive definite satisfying the triangle inequality. */
void tu_random_inertia(mdyn_real *mass, mdyn_real com[3], mdyn_real inertia[6]);

/*
 * Random model with n joints: parents random among earlier joints (a chain
 * when branched == 0), a mix of revolute and prismatic joints (every joint
 * revolute when prismatic == 0), axes a mix of +-x, +-y, +-z and general unit
 * vectors, random placements, random inertias and armatures in [0, 0.1).
 * Gravity (0, 0, -9.81) unless the caller changes it. Aborts on any error.
 */
void tu_random_model(mdyn_model *m, int n, int branched, int prismatic);
/* Random joint vector with entries uniform in [-scale, scale). */
void tu_random_vector(mdyn_real *x, int n, double scale);

/*
 * The lecture's 2-link planar arm (section 1.1): joints about +z, gravity
 * (0, -g, 0), q = 0 hangs straight down (links along -y); point masses m1,
 * m2 at the link ends (zero rotational inertia).
 */
void tu_lecture_point_mass(mdyn_model *m, double m1, double m2, double l1,
                           double l2, double g);
/*
 * The distributed-mass variant (section 1.4): uniform rods, centre of mass
 * at mid-link, I = m l^2 / 12 about the centre (izz; a thin rod), joints
 * about +z, gravity (0, -g, 0), and q = 0 with the links along +x
 * (horizontal), the convention of the lecture's equation (34).
 */
void tu_lecture_distributed(mdyn_model *m, double m1, double m2, double l1,
                            double l2, double g);

/* max_i |a_i - b_i| / max(max_i |b_i|, floor): norm-wise relative error. */
double tu_rel_err(const mdyn_real *a, const mdyn_real *b, size_t n, double floor);
/* The same for a double reference. */
double tu_rel_err_d(const mdyn_real *a, const double *b, size_t n, double floor);

#endif /* MDYN_TEST_UTIL_H */
