# Which instruction set the host code is compiled for (docs/kernels.md, "SIMD lanes"): the host kernels
# evaluate as many contacts (and, with four or more, particles) at a time as a register holds doubles:
# two with x86-64's baseline SSE2, four with AVX2.
#   auto       x86-64-v3 where the compiler targets x86-64, the machine that builds has AVX2, FMA and
#              BMI2, and Kokkos has no GPU backend (there the host code is not the hot path); else generic
#   generic    the compiler's default: runs on every CPU of its architecture
#   x86-64-v3  AVX2, FMA, BMI2 (Intel since 2013, AMD since 2015)
#   native     the building machine's own CPU (-march=native)
# Every choice but generic also keeps multiply-adds uncontracted (-ffp-contract=off), so that every
# engine still rounds alike. A program built for more than x86-64 stops at its start, naming what the CPU
# lacks, where it would otherwise die of an illegal instruction (apps/dustagg/cpu_check.cpp).
# Sets DUSTAGG_CPU_TARGET to the choice made.
set(DUSTAGG_CPU auto CACHE STRING "Instruction set of the host code: auto, generic, x86-64-v3 or native")
set(dustagg_cpu_choices auto generic x86-64-v3 native)
set_property(CACHE DUSTAGG_CPU PROPERTY STRINGS ${dustagg_cpu_choices})
if(NOT DUSTAGG_CPU IN_LIST dustagg_cpu_choices)
  message(FATAL_ERROR "dustagg: DUSTAGG_CPU is '${DUSTAGG_CPU}'; it must be auto, generic, x86-64-v3 or native")
endif()

set(DUSTAGG_CPU_TARGET ${DUSTAGG_CPU})
if(DUSTAGG_CPU STREQUAL "auto")
  set(DUSTAGG_CPU_TARGET generic)
  if(NOT "CUDA" IN_LIST Kokkos_DEVICES AND NOT "HIP" IN_LIST Kokkos_DEVICES)
    include(CheckCXXSourceRuns)
    set(CMAKE_REQUIRED_FLAGS -march=x86-64-v3)
    check_cxx_source_runs([[
      int main() {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2") ? 0 : 1;
      }]] DUSTAGG_BUILD_MACHINE_HAS_X86_64_V3)
    unset(CMAKE_REQUIRED_FLAGS)
    if(DUSTAGG_BUILD_MACHINE_HAS_X86_64_V3)
      set(DUSTAGG_CPU_TARGET x86-64-v3)
    endif()
  endif()
endif()

if(NOT DUSTAGG_CPU_TARGET STREQUAL "generic")
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-march=${DUSTAGG_CPU_TARGET}> $<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>)
endif()
message(STATUS "dustagg: host code for ${DUSTAGG_CPU_TARGET} (DUSTAGG_CPU=${DUSTAGG_CPU})")
