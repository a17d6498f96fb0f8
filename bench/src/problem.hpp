#pragma once
// The optimal-control problem of every experiment, one description built twice: by kidoProblem() and by the
// crocoddyl adapter (croc.cpp). Also the robots, initial states, kido's runner, and the replay of a
// trajectory through pinocchio's own dynamics.
#include <random>

#include "harness.hpp"

namespace bench {

/// A problem, T = 1 s: running dt (0.5|q - q_ref|^2_Wq + 0.5|v|^2_Wv + 0.5|a|^2_Wa + 0.5|u - u_ref|^2_Wu
/// + per contact 0.5|f - f_ref|^2_Wf), terminal 0.5|q_N - q_ref|^2_WqN + 0.5|v_N|^2_WvN, each W diagonal
/// (the w_ vectors). Contacts: point feet held where they are at q_contact (kido's Baumgarte gains for N), in
/// friction cones of coefficient mu (crocoddyl: quadratic-barrier costs); joint_limits: kido's URDF limits on
/// q, v and u (crocoddyl has none).
struct ProblemSpec {
  std::string name, urdf, missing;  ///< missing: why there is no URDF (then no robot)
  std::vector<std::string> locked_joints;
  std::shared_ptr<kido::Robot> robot;
  VectorXd q_ref, u_ref, w_q, w_v, w_a, w_u, w_q_terminal, w_v_terminal;  ///< w_a empty: no a cost
  std::vector<std::string> contacts;
  VectorXd q_contact, f_ref, w_f;  ///< f_ref, w_f: of each contact's 3 force components
  double mu = 0;
  bool joint_limits = false;
  J json() const;  ///< the arm's record in the JSON
};
/// The arms (the paper's costs (28)/(29)): the references q_ref_j = 0 (j even), pi/2 (j odd) clipped into
/// the joint limits, u_ref = g(q_ref); every weight 1 but 1e-3 on u, no a cost, no contacts, no limits. panda
/// (7 DOF), iiwa (7, from `iiwa_urdf`), baxter (14), talos (32): example-robot-data's URDFs in `robots_dir`
/// (or `urdf`), fixed base, joints locked at the neutral configuration. anymal: the paper's Fig. 3 posture
/// problem (problem.cpp).
ProblemSpec makeSpec(const std::string& name, const std::string& robots_dir,
                     const std::string& iiwa_urdf = "", const std::string& urdf = "");
/// kido's problem: costs in the order above (running and terminal apart), then the contacts' friction cones
/// and the joint limits.
std::shared_ptr<kido::Problem> kidoProblem(const ProblemSpec& spec, int num_stages);
/// Uniform draws from mt19937(seed), in the order of the calls.
struct Random {
  explicit Random(unsigned seed) : rng(seed) {}
  VectorXd uniform(int size, double scale);  ///< entries in [-scale, scale]
  /// Within the finite joint limits; coordinates without them in [-unbounded_scale, unbounded_scale].
  VectorXd configuration(const pinocchio::Model& model, double unbounded_scale);
  std::mt19937 rng;
  std::uniform_real_distribution<double> unit{-1.0, 1.0};
};
/// `count` states from mt19937(seed), each nv draws of q uniform in [-1, 1] clipped into the limits shrunk by
/// `margin` (with contacts: q_contact, no draw), then nv of v uniform in [-v_scale, v_scale].
std::vector<State> drawStates(const ProblemSpec& spec, int count, unsigned seed, double v_scale,
                              double margin = 0);

/// kido::Solver, initialised as in the paper (q_i = q0, v_i = v0, a_i = u_i = 0, multipliers 0).
class KidoRunner : public Runner {
 public:
  KidoRunner(const std::string& name, std::shared_ptr<kido::Problem> problem,
             const kido::SolverOptions& options);
  Solve solve(const State& x) override;
  kido::Solution trajectory() const override { return solver_.solution(); }
  double cost(const kido::Solution& trajectory) override;

 private:
  std::shared_ptr<kido::Problem> problem_;
  kido::Solver solver_;
};

/// crocoddyl 3.2.1: FDDP, DDP, BoxFDDP on the forward dynamics (DifferentialActionModelFreeFwdDynamics, or
/// ContactFwdDynamics with contacts: controls the actuated torques); Intro on the inverse dynamics
/// (FreeInvDynamics or ContactInvDynamics: controls a, and the contact forces; the torque cost by
/// ResidualModelJointEffort). Initial guess x_i = (q0, v0), u_i = problem.quasiStatic; semi-implicit Euler.
enum class CrocMethod { FDDP, DDP, BoxFDDP, Intro };
struct CrocSpec {
  const ProblemSpec* problem = nullptr;
  int num_stages = 50;
  int threads = 1;  ///< crocoddyl's default is 2 whatever the machine: always set
  int max_iterations = 100;
  bool record = false;      ///< a callback records every iteration, and the initial guess's cost
  VectorXd torque_limit{};  ///< BoxFDDP: the box [-limit, limit] on every running node
  double th_stop = 0;       ///< > 0: set; otherwise crocoddyl's default
};
std::unique_ptr<Runner> makeCroc(const std::string& name, CrocMethod method, const CrocSpec& spec);
/// Largest |a_crocoddyl - pinocchio::aba| over random (q, v, u): far above 1e-9, libcrocoddyl (compiled
/// against its own pinocchio) and the pinocchio headers disagree on the Model layout.
double crocAbaMismatch(const ProblemSpec& arm, int samples, unsigned seed);

/// A trajectory against pinocchio::aba driven by its torques with kido's explicit Euler q+ = q (+) dt v,
/// v+ = v + dt aba(q, v, u) (inf-norms over q and v, maxima over the stages).
struct Replay {
  double rollout = 0;   ///< one open-loop simulation from (q_0, v_0)
  double one_step = 0;  ///< one step from each (q_i, v_i, u_i) against (q_i+1, v_i+1)
  /// max_i one-step defect / ((1 + |M(q_i)^-1|_2) kkt + 1e-12): at most 1 when the trajectory satisfies the
  /// dynamics to within the KKT error, since defect_i <= |(4)| + |M^-1| |dt (ID - u)|.
  double ratio = 0;
};
Replay replay(const pinocchio::Model& model, const kido::Solution& s, double kkt);
/// The replay check. The rollout amplifies the ~1e-14 one-step defects through N steps of unstable dynamics
/// (~2e-6 on Talos at N = 100): it catches gross errors only.
constexpr double kOneStepTolerance = 1e-8, kRolloutTolerance = 1e-4;
inline bool replayPasses(const Replay& r) {
  return r.one_step <= kOneStepTolerance && r.rollout <= kRolloutTolerance;
}
/// Largest amount outside [lower, upper] over ys[0 .. count) (non-finite: infinity).
double outside(const std::vector<VectorXd>& ys, std::size_t count, const VectorXd& lower,
               const VectorXd& upper);
/// A smooth, deliberately infeasible trajectory: q from q0 to q_ref, random v and a, u = ID(q, v, a).
kido::Solution commonTrajectory(const ProblemSpec& arm, const VectorXd& q0, int num_stages, unsigned seed);

}  // namespace bench
