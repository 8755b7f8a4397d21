/*
 * lecture.c - the planar 2-link arms of the dynamics lecture (MECEE 4602,
 * sections 1.1-1.4): the worked-example parameters of section 1.3,
 * m1 = m2 = 1 kg, l1 = l2 = 1 m, g = 9.8 m/s^2.
 */
#include "mdyn/mdyn_models.h"

#include <stddef.h>

#define NL MDYN_NO_LIMIT
#define EYE                                                                                                  \
    {                                                                                                        \
        MDYN_REAL_C(1.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(1.0),            \
            MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(1.0)                           \
    }
#define ZERO3                                                                                                \
    {                                                                                                        \
        MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)                                                 \
    }
#define AXIS_Z                                                                                               \
    {                                                                                                        \
        MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(1.0)                                                 \
    }

/* Lecture section 1.3: gravity along -y, g = 9.8. */
static const mdyn_real lecture_gravity[3] = {MDYN_REAL_C(0.0), MDYN_REAL_C(-9.8), MDYN_REAL_C(0.0)};

int mdyn_model_lecture_point_mass(mdyn_model *m)
{
    /* Section 1.1/1.3: point masses m1 = m2 = 1 kg at the ends of links
     * l1 = l2 = 1 m; q = 0 hangs straight down (links along -y); no
     * rotational inertia about the masses. */
    static const mdyn_joint_desc rows[2] = {
        {"joint1",
         -1,
         MDYN_JOINT_REVOLUTE,
         EYE,
         ZERO3,
         AXIS_Z,
         MDYN_REAL_C(1.0),
         {MDYN_REAL_C(0.0), MDYN_REAL_C(-1.0), MDYN_REAL_C(0.0)},
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0),
          MDYN_REAL_C(0.0)},
         MDYN_REAL_C(0.0),
         MDYN_REAL_C(0.0),
         MDYN_REAL_C(0.0),
         MDYN_REAL_C(0.0),
         MDYN_NO_LOWER_LIMIT,
         NL,
         NL,
         NL},
        {"joint2",
         0,
         MDYN_JOINT_REVOLUTE,
         EYE,
         {MDYN_REAL_C(0.0), MDYN_REAL_C(-1.0), MDYN_REAL_C(0.0)},
         AXIS_Z,
         MDYN_REAL_C(1.0),
         {MDYN_REAL_C(0.0), MDYN_REAL_C(-1.0), MDYN_REAL_C(0.0)},
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0),
          MDYN_REAL_C(0.0)},
         MDYN_REAL_C(0.0),
         MDYN_REAL_C(0.0),
         MDYN_REAL_C(0.0),
         MDYN_REAL_C(0.0),
         MDYN_NO_LOWER_LIMIT,
         NL,
         NL,
         NL},
    };
    return mdyn_model_from_desc(m, lecture_gravity, rows, 2);
}

int mdyn_model_lecture_distributed(mdyn_model *m)
{
    /* Section 1.4: uniform thin rods m1 = m2 = 1 kg, l1 = l2 = 1 m, centre
     * of mass at mid-link, izz = iyy = m l^2 / 12 = 1/12 about it (ixx = 0
     * for a thin rod along x); q = 0 with both links along +x. */
    static const mdyn_joint_desc rows[2] = {
        {"joint1",
         -1,
         MDYN_JOINT_REVOLUTE,
         EYE,
         ZERO3,
         AXIS_Z,
         MDYN_REAL_C(1.0),
         {MDYN_REAL_C(0.5), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.083333333333333333),
          MDYN_REAL_C(0.0), MDYN_REAL_C(0.083333333333333333)},
         MDYN_REAL_C(0.0),
         MDYN_REAL_C(0.0),
         MDYN_REAL_C(0.0),
         MDYN_REAL_C(0.0),
         MDYN_NO_LOWER_LIMIT,
         NL,
         NL,
         NL},
        {"joint2",
         0,
         MDYN_JOINT_REVOLUTE,
         EYE,
         {MDYN_REAL_C(1.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         AXIS_Z,
         MDYN_REAL_C(1.0),
         {MDYN_REAL_C(0.5), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)},
         {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.083333333333333333),
          MDYN_REAL_C(0.0), MDYN_REAL_C(0.083333333333333333)},
         MDYN_REAL_C(0.0),
         MDYN_REAL_C(0.0),
         MDYN_REAL_C(0.0),
         MDYN_REAL_C(0.0),
         MDYN_NO_LOWER_LIMIT,
         NL,
         NL,
         NL},
    };
    return mdyn_model_from_desc(m, lecture_gravity, rows, 2);
}
