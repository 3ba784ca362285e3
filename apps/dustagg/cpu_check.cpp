// A dustagg built for more than the x86-64 baseline (backends/cpu_target.cmake: x86-64-v3 or native) stops
// at its start on a CPU that lacks part of it, naming what is missing, where it would otherwise die of an
// illegal instruction with no word of why (a login node newer than the compute nodes, say). The check
// runs before the program's other constructors and is compiled for the baseline itself (the target
// attribute); it calls only the C library, since a helper of this file would be compiled for the build's
// target. The features it asks for are those the compiler was told it may use (its predefined macros),
// from SSSE3 to AVX-512; rarer extensions that -march=native may also enable are not asked for.
#if defined(__x86_64__) && defined(__GNUC__)
#include <cstdio>
#include <cstring>
#include <unistd.h>

#include "version.hpp"

namespace {

#define DUSTAGG_REQUIRE_CPU(feature) \
  if (!__builtin_cpu_supports(feature)) std::strcat(missing, " " feature)

[[gnu::constructor(101), gnu::target("arch=x86-64")]] void require_the_cpu_built_for() {
  __builtin_cpu_init();
  char missing[256] = "";
#if defined(__SSSE3__)
  DUSTAGG_REQUIRE_CPU("ssse3");
#endif
#if defined(__SSE4_1__)
  DUSTAGG_REQUIRE_CPU("sse4.1");
#endif
#if defined(__SSE4_2__)
  DUSTAGG_REQUIRE_CPU("sse4.2");
#endif
#if defined(__POPCNT__)
  DUSTAGG_REQUIRE_CPU("popcnt");
#endif
#if defined(__AVX__)
  DUSTAGG_REQUIRE_CPU("avx");
#endif
#if defined(__AVX2__)
  DUSTAGG_REQUIRE_CPU("avx2");
#endif
#if defined(__FMA__)
  DUSTAGG_REQUIRE_CPU("fma");
#endif
#if defined(__F16C__)
  DUSTAGG_REQUIRE_CPU("f16c");
#endif
#if defined(__BMI__)
  DUSTAGG_REQUIRE_CPU("bmi");
#endif
#if defined(__BMI2__)
  DUSTAGG_REQUIRE_CPU("bmi2");
#endif
#if defined(__AVX512F__)
  DUSTAGG_REQUIRE_CPU("avx512f");
#endif
#if defined(__AVX512VL__)
  DUSTAGG_REQUIRE_CPU("avx512vl");
#endif
#if defined(__AVX512BW__)
  DUSTAGG_REQUIRE_CPU("avx512bw");
#endif
#if defined(__AVX512DQ__)
  DUSTAGG_REQUIRE_CPU("avx512dq");
#endif
  if (missing[0] == '\0') return;
  std::fprintf(stderr,
               "dustagg: error: this program was built for %s CPUs, and this CPU lacks:%s. Build dustagg on a machine like "
               "this one, or with -DDUSTAGG_CPU=generic for any x86-64 (backends/cpu_target.cmake).\n",
               dustagg::cpu_target, missing);
  _exit(1);
}

#undef DUSTAGG_REQUIRE_CPU

}  // namespace
#endif
