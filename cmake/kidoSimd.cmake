# KIDO_SIMD: the vector instruction set kido is compiled for.
#   auto (default)  AVX2 + FMA if the build machine's CPU and compiler have them, else the compiler default
#   avx2            AVX2 + FMA, unconditionally (the binaries then need a CPU with both: Haswell, Zen or later)
#   off             the compiler default (SSE2 on x86-64), the same instruction set as the pin/crocoddyl wheels
# kido is built from source where it is installed (pip builds it on the user's machine), so "auto" targets
# the CPU it will run on. Build with off for a binary meant for other machines.
#
# Why it pays: the stage matrices are small and fixed-size (2n x 2n for n = 7 ... 32), and with SSE2 Eigen
# works on 2 doubles at a time without fused multiply-add. AVX2 + FMA does 4 per instruction and fuses them.
# The pinocchio algorithms kido calls are header templates, so they get the same flags.
#
# The flags are PUBLIC: code that links kido (tests, bench, the Python module, users) is compiled for the
# same CPU, so kido's dynamics floor in bench/ is measured with the flags kido runs with. Eigen's alignment
# is pinned to 16 bytes in every case, because the pinocchio wheel's compiled code and kido share Eigen
# objects (pinocchio::Model, Data) and the wheel is built with 16-byte alignment: with AVX and the default
# 32, the two would disagree on those objects' layout and crash.
set(KIDO_SIMD "auto" CACHE STRING "Vector instruction set: auto, avx2 or off")
set_property(CACHE KIDO_SIMD PROPERTY STRINGS auto avx2 off)

function(kido_configure_simd target)
  target_compile_definitions(${target} PUBLIC EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=1)
  set(avx2_flags -mavx2 -mfma)
  if(KIDO_SIMD STREQUAL "off")
    set(use_avx2 OFF)
  elseif(KIDO_SIMD STREQUAL "avx2")
    set(use_avx2 ON)
  elseif(KIDO_SIMD STREQUAL "auto")
    include(CheckCXXSourceRuns)
    set(CMAKE_REQUIRED_FLAGS "-mavx2 -mfma")
    check_cxx_source_runs([[
      #include <immintrin.h>
      int main() {
        if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return 1;
        volatile double x = 1.5;
        __m256d a = _mm256_set1_pd(x);
        a = _mm256_fmadd_pd(a, a, a);
        double out[4];
        _mm256_storeu_pd(out, a);
        return out[3] == 3.75 ? 0 : 1;
      }]] KIDO_HOST_HAS_AVX2_FMA)
    unset(CMAKE_REQUIRED_FLAGS)
    set(use_avx2 ${KIDO_HOST_HAS_AVX2_FMA})
  else()
    message(FATAL_ERROR "KIDO_SIMD must be auto, avx2 or off (got '${KIDO_SIMD}')")
  endif()
  if(use_avx2)
    target_compile_options(${target} PUBLIC ${avx2_flags})
    set(KIDO_SIMD_ISA "avx2-fma" PARENT_SCOPE)
  else()
    set(KIDO_SIMD_ISA "default" PARENT_SCOPE)
  endif()
endfunction()
