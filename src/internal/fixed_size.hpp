#pragma once
// Compile-time sizes for the per-stage linear algebra. The solver stores everything in dynamic Eigen
// matrices; the hot kernels view that storage through Eigen::Map with nv fixed at compile time when nv is
// one of a few common sizes (arms, dual arms), so Eigen unrolls and vectorises the small products instead
// of paying its run-time-size overheads (callgrind: they dominated the condensing and the Riccati step).
// Other sizes run the same code with Eigen::Dynamic. Not installed: an implementation detail of src/.

#include <Eigen/Core>
#include <type_traits>

namespace kido::internal {

constexpr int times(int k, int nv) { return nv == Eigen::Dynamic ? Eigen::Dynamic : k * nv; }

/// Doubles per SIMD register in this build: 4 with AVX (KIDO_SIMD=auto/avx2), 2 with SSE2.
#ifdef __AVX__
constexpr int kPacketDoubles = 4;
#else
constexpr int kPacketDoubles = 2;
#endif

/// The block stride of the padded stage layout for a compile-time nv: nv rounded up to whole packets, so
/// every column of an n x n block is whole packets (AVX: 7 -> 8, 14 -> 16; SSE2: 7 -> 8, 14 stays). With
/// 7 rows Eigen can only use 2-wide packets plus a scalar remainder; with 8 it uses 4-wide ones. Run-time
/// sizes are not padded: their products go through Eigen's blocked kernels, which handle any size.
constexpr int padded(int nv) {
  return nv == Eigen::Dynamic ? Eigen::Dynamic : (nv + kPacketDoubles - 1) / kPacketDoubles * kPacketDoubles;
}

template <int R, int C>
using MapMatrix = Eigen::Map<Eigen::Matrix<double, R, C>>;
template <int R, int C>
using ConstMapMatrix = Eigen::Map<const Eigen::Matrix<double, R, C>>;
/// A block of a column-major matrix with `stride` rows, e.g. one block of a stage Hessian.
template <int R, int C>
using ConstMapBlock = Eigen::Map<const Eigen::Matrix<double, R, C>, 0, Eigen::OuterStride<>>;

/// a * b for the stage kernels. At compile-time sizes a coefficient-wise (lazy) product: Eigen's default
/// would pack the operands for its blocked GEMM kernel once rows + cols + depth > 20, which at these sizes
/// costs more than the product itself (callgrind: 40% of the Riccati step at nv = 7). At run-time sizes
/// (large robots) the blocked kernel pays.
template <int NV, typename A, typename B>
auto product(const A& a, const B& b) {
  if constexpr (NV == Eigen::Dynamic)
    return a * b;
  else
    return a.lazyProduct(b);
}

/// Calls f(std::integral_constant<int, NV>{}) with NV = nv for the instantiated sizes, else Eigen::Dynamic.
template <typename F>
decltype(auto) dispatchNv(int nv, F&& f) {
  switch (nv) {
    case 6:
      return f(std::integral_constant<int, 6>{});
    case 7:
      return f(std::integral_constant<int, 7>{});
    case 12:
      return f(std::integral_constant<int, 12>{});
    case 14:
      return f(std::integral_constant<int, 14>{});
    default:
      return f(std::integral_constant<int, Eigen::Dynamic>{});
  }
}

/// padded(nv) at run time: the block stride np of the LQ stages and Riccati factors for this nv.
inline int paddedDimension(int nv) {
  return dispatchNv(nv, [nv](auto c) {
    constexpr int NP = padded(decltype(c)::value);
    return NP == Eigen::Dynamic ? nv : NP;
  });
}

}  // namespace kido::internal
