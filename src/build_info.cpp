#include "kido/build_info.hpp"

namespace kido {

const char* simdInstructionSet() { return KIDO_SIMD_ISA; }

const char* version() { return KIDO_VERSION; }

}  // namespace kido
