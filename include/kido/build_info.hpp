#pragma once
// How this kido library was built: benchmarks and bug reports name it next to the figures.

namespace kido {

/// The vector instruction set the library was compiled for: "avx2-fma" or "default" (the compiler's
/// baseline, SSE2 on x86-64). Chosen at configure time by the CMake option KIDO_SIMD.
const char* simdInstructionSet();

/// The library version, e.g. "0.1.0".
const char* version();

}  // namespace kido
