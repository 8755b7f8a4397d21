/*
 * mdyn_programs_config.h - the link-time configuration guard of the
 * programs' helpers (bus configuration files, candump logs, text models,
 * option parsing): their structs hold joint tables and models, so their
 * functions' symbols carry MDYN_SCALAR, MDYN_MAX_DOF and
 * MDYN_JOINTBUS_MAX_JOINTS (see the guard in mdyn_config.h).
 */
#ifndef MDYN_PROGRAMS_CONFIG_H
#define MDYN_PROGRAMS_CONFIG_H

#include "mdyn/mdyn_config.h"
#include "mdyn/mdyn_can_config.h"

#define MDYN_PROGRAMS_API(name) MDYN_PASTE(MDYN_PASTE(name, MDYN_CORE_ABI_TAG), \
                                           MDYN_PASTE(_MAX_JOINTS_, MDYN_JOINTBUS_MAX_JOINTS))

#endif /* MDYN_PROGRAMS_CONFIG_H */
