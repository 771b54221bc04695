// Development tool (not built by CMake): an LD_PRELOAD library that moves the results of the
// float libm calls of a native egomap binary by one ulp, to find where the method magnifies
// last-bit differences such as those between glibc (native) and musl (WebAssembly).
// docs/egocentric-coordinates.md "Cost", round 5, found the limb IK's mid circle radius with it.
//
//   gcc -O2 -shared -fPIC tools/libm_ulp_shim.c -o /tmp/ulp.so -ldl
//   ULP_FUNCTIONS=all LD_PRELOAD=/tmp/ulp.so build/bin/egomap retarget ... --report p.json
//   ULP_FUNCTIONS=sinf,expf ...     only these functions (exact names, comma separated)
//   ULP_LOG_SITES=1 ...             print every call site (offset in the executable) and its count
//   ULP_SITE=95a35 ...              only the calls from this site (see the addresses with
//   addr2line)
// Then compare the report's positionsWorld with an unperturbed run. Each result moves up or down
// by a hash of its argument, so a run is deterministic.
#define _GNU_SOURCE
#include <dlfcn.h>
#include <link.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char* functions = NULL;
static long site = -1;
static int logSites = 0;
static uintptr_t base = 0;
static int initialised = 0;

enum { kMaxSites = 4096 };
static uintptr_t sites[kMaxSites];
static long counts[kMaxSites];
static const char* names[kMaxSites];
static int siteCount = 0;

static void PrintSites(void) {
  for (int i = 0; i < siteCount; ++i)
    fprintf(stderr, "SITE %s %lx %ld\n", names[i], (unsigned long)(sites[i] - base), counts[i]);
}

static void Initialise(void) {
  if (initialised) return;
  initialised = 1;
  functions = getenv("ULP_FUNCTIONS");
  const char* s = getenv("ULP_SITE");
  if (s != NULL) site = strtol(s, NULL, 16);
  logSites = getenv("ULP_LOG_SITES") != NULL;
  base = (uintptr_t)_r_debug.r_map->l_addr;  // the executable's load address
  if (logSites) atexit(PrintSites);
}

static int NameSelected(const char* name) {
  if (functions == NULL) return 0;
  if (strcmp(functions, "all") == 0) return 1;
  const size_t n = strlen(name);
  for (const char* p = functions; *p != '\0';) {
    const char* end = strchr(p, ',');
    const size_t length = end != NULL ? (size_t)(end - p) : strlen(p);
    if (length == n && strncmp(p, name, n) == 0) return 1;
    if (end == NULL) break;
    p = end + 1;
  }
  return 0;
}

// Whether this call's result is moved; records the call site when logging.
static int Selected(const char* name, void* returnAddress) {
  Initialise();
  const uintptr_t address = (uintptr_t)returnAddress;
  if (logSites) {
    int i = 0;
    while (i < siteCount && sites[i] != address) ++i;
    if (i == siteCount && siteCount < kMaxSites) {
      sites[i] = address;
      names[i] = name;
      counts[i] = 0;
      ++siteCount;
    }
    if (i < siteCount) ++counts[i];
  }
  if (site >= 0) return (long)(address - base) == site;
  return NameSelected(name);
}

static float MoveOneUlp(float result, float argument) {
  if (!isfinite(result)) return result;
  uint32_t bits;
  memcpy(&bits, &argument, sizeof(bits));
  bits ^= bits >> 13;
  bits *= 0x5bd1e995u;
  bits ^= bits >> 15;
  return (bits & 1u) ? nextafterf(result, INFINITY) : nextafterf(result, -INFINITY);
}

#define UNARY(name)                                                             \
  float name(float x) {                                                         \
    static float (*real)(float) = NULL;                                         \
    if (real == NULL) real = (float (*)(float))dlsym(RTLD_NEXT, #name);         \
    const float r = real(x);                                                    \
    return Selected(#name, __builtin_return_address(0)) ? MoveOneUlp(r, x) : r; \
  }
#define BINARY(name)                                                                \
  float name(float x, float y) {                                                    \
    static float (*real)(float, float) = NULL;                                      \
    if (real == NULL) real = (float (*)(float, float))dlsym(RTLD_NEXT, #name);      \
    const float r = real(x, y);                                                     \
    return Selected(#name, __builtin_return_address(0)) ? MoveOneUlp(r, x + y) : r; \
  }

UNARY(sinf)
UNARY(cosf)
UNARY(tanf)
UNARY(asinf)
UNARY(acosf)
UNARY(atanf)
UNARY(expf)
UNARY(exp2f)
UNARY(logf)
BINARY(atan2f)
BINARY(hypotf)
BINARY(powf)

// GCC merges sinf and cosf of one argument into sincosf.
void sincosf(float x, float* s, float* c) {
  static void (*real)(float, float*, float*) = NULL;
  if (real == NULL) real = (void (*)(float, float*, float*))dlsym(RTLD_NEXT, "sincosf");
  real(x, s, c);
  if (Selected("sincosf", __builtin_return_address(0))) {
    *s = MoveOneUlp(*s, x);
    *c = MoveOneUlp(*c, x + 1.0f);
  }
}
