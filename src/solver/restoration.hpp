#pragma once
// Constants of the solver's restoration phase (src/solver/restoration.cpp), shared with the main loop.

namespace kido::internal {

// ρ of the elastic rows, the fraction of the entry infeasibility θ_R the phase must reach (Ipopt's
// κ_resto), and how many times a solve may enter it.
constexpr double kRestorationPenalty = 1e3;
constexpr double kRestorationProgress = 0.9;
constexpr int kMaxRestorations = 5;
// The phase's barrier starts at the main phase's violation |c|∞ (Ipopt's μ_R), at most this.
constexpr double kMaxRestorationBarrier = 1e2;
// The main phase also enters it when it stalls: kStallWindow steps in a row shorter than kStallStep (the
// fraction to the boundary or the line search cuts them) that leave the primal residual within 1%.
constexpr int kStallWindow = 5;
constexpr double kStallStep = 1e-2;

}  // namespace kido::internal
