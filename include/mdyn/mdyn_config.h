/*
 * mdyn_config.h - compile-time configuration of mdyn.
 *
 * Every setting can be overridden on the compiler command line (-DNAME=VALUE)
 * or from a user configuration header named by MDYN_CONFIG_HEADER, e.g.
 *   -DMDYN_CONFIG_HEADER='"my_mdyn_config.h"'
 * which is included first. The whole program (library and users) must be
 * compiled with the same settings: the sizes of mdyn_model and the workspaces
 * depend on them.
 */
#ifndef MDYN_CONFIG_H
#define MDYN_CONFIG_H

#if !defined(__STDC_VERSION__) || (__STDC_VERSION__ < 199901L)
#error "mdyn requires a C99 (or newer) compiler"
#endif

#ifdef MDYN_CONFIG_HEADER
#include MDYN_CONFIG_HEADER
#endif

/*
 * MDYN_MAX_DOF: the largest number of moving joints a model can hold. Model
 * and workspace sizes scale linearly with it (the mass matrix quadratically).
 */
#ifndef MDYN_MAX_DOF
#define MDYN_MAX_DOF 8
#endif
#if (MDYN_MAX_DOF < 1) || (MDYN_MAX_DOF > 64)
#error "MDYN_MAX_DOF must be between 1 and 64"
#endif

/*
 * MDYN_SCALAR: the number type of every computation: `double` (default),
 * `float`, or `fixed` (Q16.16 in an int32_t, see mdyn_scalar.h). Written as a
 * bare word: -DMDYN_SCALAR=fixed. The selection is resolved by token pasting
 * so that a misspelt value is a compile error rather than a silent default.
 */
/* MISRA deviation D3 (rule 2.5, docs/MISRA.md): used only through MDYN_PASTE. */
/* cppcheck-suppress misra-c2012-2.5 */
#define MDYN_SCALAR_KIND_double 1
/* cppcheck-suppress misra-c2012-2.5 */
#define MDYN_SCALAR_KIND_float 2
/* cppcheck-suppress misra-c2012-2.5 */
#define MDYN_SCALAR_KIND_fixed 3
/* MISRA deviation D2 (rule 20.10, docs/MISRA.md): token pasting selects the
 * scalar type from a bare word; there is no other way in the preprocessor. */
/* cppcheck-suppress misra-c2012-20.10 */
#define MDYN_PASTE_(a, b) a##b
#define MDYN_PASTE(a, b) MDYN_PASTE_(a, b)

#ifndef MDYN_SCALAR
#define MDYN_SCALAR double
#endif

#if MDYN_PASTE(MDYN_SCALAR_KIND_, MDYN_SCALAR) == 1
#define MDYN_SCALAR_IS_DOUBLE 1
/* MISRA deviation D3 (rule 2.5): public; the other builds use them. */
/* cppcheck-suppress misra-c2012-2.5 */
#define MDYN_SCALAR_IS_FLOAT 0
/* cppcheck-suppress misra-c2012-2.5 */
#define MDYN_SCALAR_IS_FIXED 0
#elif MDYN_PASTE(MDYN_SCALAR_KIND_, MDYN_SCALAR) == 2
/* MISRA deviation D3 (rule 2.5): public; the other builds use them. */
/* cppcheck-suppress misra-c2012-2.5 */
#define MDYN_SCALAR_IS_DOUBLE 0
#define MDYN_SCALAR_IS_FLOAT 1
/* cppcheck-suppress misra-c2012-2.5 */
#define MDYN_SCALAR_IS_FIXED 0
#elif MDYN_PASTE(MDYN_SCALAR_KIND_, MDYN_SCALAR) == 3
/* MISRA deviation D3 (rule 2.5): public; the other builds use them. */
/* cppcheck-suppress misra-c2012-2.5 */
#define MDYN_SCALAR_IS_DOUBLE 0
/* cppcheck-suppress misra-c2012-2.5 */
#define MDYN_SCALAR_IS_FLOAT 0
#define MDYN_SCALAR_IS_FIXED 1
#else
#error "MDYN_SCALAR must be double, float or fixed"
#endif

/* MDYN_SCALAR_IS_FLOATING: double or float (IEEE arithmetic, NaN exists). */
#define MDYN_SCALAR_IS_FLOATING (!MDYN_SCALAR_IS_FIXED)

/*
 * Link-time configuration guard. The sizes of mdyn_model and the workspaces
 * follow MDYN_MAX_DOF and the number type follows MDYN_SCALAR, so a program
 * compiled with other settings than its library would read and write past
 * the library's structs. To make that a link error instead, every public
 * function of the core is declared under a name that carries the settings:
 *   #define mdyn_gravity MDYN_CORE_API(mdyn_gravity)
 * makes the symbol mdyn_gravity_SCALAR_double_MAX_DOF_8 in the default
 * build, and a program built with -DMDYN_MAX_DOF=12 fails to link with
 *   undefined reference to `mdyn_gravity_SCALAR_double_MAX_DOF_12'
 * (the setting is named in the message). Source code, debuggers' argument
 * lists and the documentation keep the plain names; the symbol tables show
 * the long ones. The CAN layer, the controllers, the simulator and the
 * programs' helpers do the same with their own settings (MDYN_CAN_API in
 * mdyn_can_config.h, MDYN_CONTROL_API, MDYN_SIM_API, MDYN_PROGRAMS_API).
 * MDYN_MAX_DOF must be written as a plain decimal number for this.
 */
/* MISRA deviation D2 (rule 20.10, docs/MISRA.md): the symbol names are made
 * by token pasting. */
/* cppcheck-suppress misra-c2012-20.10 */
#define MDYN_PASTE3_(a, b, c) a##b##c
#define MDYN_PASTE3(a, b, c) MDYN_PASTE3_(a, b, c)
#define MDYN_CORE_ABI_TAG MDYN_PASTE(MDYN_PASTE3(_SCALAR_, MDYN_SCALAR, _MAX_DOF_), MDYN_MAX_DOF)
#define MDYN_CORE_API(name) MDYN_PASTE(name, MDYN_CORE_ABI_TAG)

/*
 * MDYN_ASSERT(x): internal consistency checks (never input validation, which
 * always returns an error code). Defaults to nothing so that the library
 * needs no assert.h; define it, e.g. to assert(x), in a debug build.
 */
#ifndef MDYN_ASSERT
#define MDYN_ASSERT(x) ((void)0)
#endif

#endif /* MDYN_CONFIG_H */
