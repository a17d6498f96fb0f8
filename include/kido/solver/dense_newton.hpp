#pragma once
// Reference solver for tests: the full, uncondensed Newton system (13)–(20) of the current linearisation,
// in all of (q, v, a, u) and all multipliers (λ, γ, β), assembled densely and solved by LU. Checks the
// condensing (19)–(24), the Riccati recursion and the expansion against a method that uses none of them.

#include "kido/solver/solver.hpp"

namespace kido {

/// Solves the dense Newton system at the solver's last evaluate(). O((nN)^3): small problems only.
Direction solveDenseNewtonSystem(const Solver& solver);

}  // namespace kido
