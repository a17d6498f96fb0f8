#pragma once
// The constrained arm problem of issue 4: the sweep's Panda (7 DOF, fingers locked), the paper's costs
// (28)/(29), T = 1 s, N = 50, with torque limits tight enough that the unconstrained optimum violates them,
// velocity limits and the URDF's position limits. This file fixes the instance (initial states, limits) and
// builds kido's problems on it; crocoddyl's is in constrained_croc.hpp.

#include <Eigen/Core>
#include <kido/kido.hpp>
#include <memory>
#include <string>
#include <vector>

namespace bench {

/// Which inequalities kido's problem carries.
enum class ConstraintSet {
  None,        ///< the unconstrained problem (calibration of the torque limits only)
  TorqueOnly,  ///< running torque limits: what crocoddyl's BoxFDDP can express
  All,         ///< running torque, velocity and position limits, terminal position limits
};
const char* toString(ConstraintSet set);

struct ConstrainedSettings {
  int num_stages = 50;
  double horizon = 1.0;
  int states = 5;  ///< initial states solved (the first ones of the seed's sequence)
  int calibration_states =
      5;  ///< the limits come from this many, whatever `states` (same instance in quick mode)
  unsigned seed = 20210530;
  double v_scale = 1.0;           ///< v̄ ~ U[-v_scale, v_scale]
  double position_margin = 0.05;  ///< q̄ clipped into [lower + margin, upper - margin] (rad)
  double torque_fraction = 0.5;   ///< torque limit = this fraction of the unconstrained peak torque ...
  double gravity_margin = 1.2;    ///< ... but at least this multiple of the largest gravity torque
  int gravity_samples = 2000;  ///< random configurations (within the limits) for that largest gravity torque
  double velocity_fraction = 0.6;  ///< velocity limit = this fraction of the unconstrained peak velocity ...
  double velocity_margin = 1.25;   ///< ... but at least this multiple of v_scale (so v̄ is strictly inside),
                                   ///< and at most the URDF's
};

struct InitialStateQV {
  Eigen::VectorXd q0, v0;
};

/// Symmetric bounds [-limit, limit].
struct Limits {
  Eigen::VectorXd torque, velocity;
  Eigen::VectorXd position_lower, position_upper;  ///< the URDF's
  Eigen::VectorXd unconstrained_peak_torque;       ///< max over states and stages of |u_j|, unconstrained
  Eigen::VectorXd gravity_peak;                    ///< max |g_j(q)| over the sampled configurations
  Eigen::VectorXd unconstrained_peak_velocity;     ///< max over states and stages of |v_j|, unconstrained
};

struct ConstrainedInstance {
  ConstrainedSettings settings;
  std::string urdf;
  std::shared_ptr<kido::Robot> robot;
  Eigen::VectorXd q_ref, u_ref;
  std::vector<InitialStateQV> states;
  Limits limits;
};

/// Robot, references and initial states; the limits are filled by calibrateLimits().
ConstrainedInstance makeInstance(const std::string& erd_robots_dir, const ConstrainedSettings& settings);

/// kido's problem for `set` on the instance (initial state set later by the caller).
std::shared_ptr<kido::Problem> makeKidoProblem(const ConstrainedInstance& instance, ConstraintSet set);

/// Solves the unconstrained problem with kido from the first calibration_states initial states of the seed
/// and sets the limits from the settings' rule. Throws std::runtime_error if an unconstrained solve fails or
/// a v̄ is outside the limits.
void calibrateLimits(ConstrainedInstance& instance);

}  // namespace bench
