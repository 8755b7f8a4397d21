#!/bin/sh
# check_nm.sh - the core library must not allocate, print or use libm beyond
# sine and cosine. Lists the undefined symbols of every object in
# BUILD_DIR/libmdyn.a and fails (exit 1) on any symbol that is not defined
# by the library itself and not in the allowed set:
#   libm: sin cos sincos (double build), sinf cosf sincosf (float build),
#   none (fixed point);
#   compiler, sanitizer and coverage runtime: __asan_* __ubsan_*
#   __sanitizer_* __gcov_* (instrumented builds only),
#   __stack_chk_*, memset memcpy memmove (emitted for struct copies and
#   clears), _GLOBAL_OFFSET_TABLE_, and libgcc soft-float helpers.
# Heap (malloc, calloc, realloc, free, ...) and stdio symbols get their own
# diagnosis. Usage: sh tests/build/check_nm.sh [BUILD_DIR] [SCALAR]
build=${1:-build}
scalar=${2:-double}
lib="$build/lib/libmdyn.a"
# The portable CAN layer is held to the same rules; both archives are listed
# together so that its references into the core count as defined.
canlib="$build/lib/libmdyn_can.a"
NM=${NM:-nm}

case "$scalar" in
double) libm="sin cos sincos"; other="sinf cosf sincosf" ;;
float) libm="sinf cosf sincosf"; other="sin cos sincos" ;;
# fixed point reduces every angle itself: no libm at all
fixed) libm=""; other="sin cos sincos sinf cosf sincosf" ;;
*) echo "check_nm: FAIL: unknown scalar '$scalar' (double, float or fixed)"; exit 1 ;;
esac

if [ ! -f "$lib" ]; then
    echo "check_nm: FAIL: $lib not found (build it first)"
    exit 1
fi
if ! command -v "$NM" >/dev/null 2>&1; then
    echo "check_nm: FAIL: '$NM' not found"
    exit 1
fi

# POSIX output format: "archive[object]: name type [value size]".
libs="$lib"
[ -f "$canlib" ] && libs="$lib $canlib"
# shellcheck disable=SC2086
if ! listing=$("$NM" -P -A -g $libs 2>&1); then
    echo "check_nm: FAIL: $NM failed on $lib:"
    echo "$listing"
    exit 1
fi

printf '%s\n' "$listing" | awk -v libm="$libm" -v other="$other" -v lib="$libs" -v scalar="$scalar" '
BEGIN {
    split(libm, t, " "); for (i in t) ok_libm[t[i]] = 1
    split(other, t, " "); for (i in t) other_libm[t[i]] = 1
    split("malloc calloc realloc free aligned_alloc posix_memalign memalign valloc " \
          "pvalloc reallocarray strdup strndup alloca __libc_malloc", t, " ")
    for (i in t) heap[t[i]] = 1
    split("printf fprintf sprintf snprintf dprintf vprintf vfprintf vsprintf " \
          "vsnprintf vdprintf puts putchar putc fputc fputs putw fopen fdopen " \
          "freopen fclose fflush fwrite fread fgetc fgets getc getchar gets " \
          "ungetc fscanf scanf sscanf vfscanf vscanf vsscanf fseek ftell rewind " \
          "fgetpos fsetpos setvbuf setbuf perror remove rename tmpfile tmpnam " \
          "stdin stdout stderr _IO_putc _IO_getc _IO_2_1_stdout_ _IO_2_1_stderr_ " \
          "__printf_chk __fprintf_chk __sprintf_chk __snprintf_chk __vprintf_chk " \
          "__vfprintf_chk __vsprintf_chk __vsnprintf_chk __dprintf_chk " \
          "__isoc99_scanf __isoc99_sscanf __isoc99_fscanf __stdoutp __stderrp " \
          "__swbuf __srget _impure_ptr", t, " ")
    for (i in t) stdio[t[i]] = 1
    split("memset memcpy memmove _GLOBAL_OFFSET_TABLE_", t, " ")
    for (i in t) runtime[t[i]] = 1
    nobj = 0; nund = 0
}
{
    obj = $1
    sub(/:$/, "", obj)
    if (match(obj, /\[[^]]*\]$/)) obj = substr(obj, RSTART + 1, RLENGTH - 2)
    if (!(obj in seen)) { seen[obj] = 1; nobj++ }
    sym = $2; type = $3
    if (type == "U" || type == "w" || type == "v") {
        und_obj[nund] = obj; und_sym[nund] = sym; nund++
    } else if (type != "") {
        defined[sym] = 1
    }
}
function runtime_sym(s) {
    if (s in runtime) return 1
    if (s ~ /^__(asan|ubsan|sanitizer|stack_chk|gcov)_/) return 1
    if (s ~ /^__aeabi_/) return 1
    # libgcc / compiler-rt soft-float and integer helpers, e.g. __muldf3.
    if (s ~ /^__(add|sub|mul|div|neg|cmp|eq|ne|lt|le|gt|ge|un|unord|fix|fixuns|float|floatun|extend|trunc|powi|mod|umod|udiv|udivmod|divmod|ashl|ashr|lshr|clz|ctz)[a-z]*[0-9]$/) return 1
    return 0
}
END {
    bad = 0; found = ""
    for (i = 0; i < nund; i++) {
        s = und_sym[i]; o = und_obj[i]
        if (s in defined) continue          # a reference between library objects
        if (!((s) in listed)) { listed[s] = 1; found = found " " s }
        why = ""
        if (s in heap) why = "heap allocation"
        else if (s in stdio) why = "stdio"
        else if (s in ok_libm) continue
        else if (s in other_libm) why = "libm function of the wrong scalar type for a " scalar " build"
        else if (runtime_sym(s)) continue
        else why = "not in the allowed set"
        printf "check_nm: %s: undefined symbol %s (%s)\n", o, s, why
        bad++
    }
    if (found == "") found = " (none)"
    if (nobj == 0) {
        printf "check_nm: FAIL: no objects in %s\n", lib
        exit 1
    }
    if (bad > 0) {
        printf "check_nm: FAIL: %d forbidden undefined symbol reference(s) in %s; external symbols:%s\n", bad, lib, found
        exit 1
    }
    printf "check_nm: OK: %d objects in %s, external symbols:%s\n", nobj, lib, found
}'
