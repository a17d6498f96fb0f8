#include "kido/solver/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "kido/solver/contact_stage.hpp"
#include "kido/solver/iteration_log.hpp"
#include "restoration.hpp"

#ifdef _OPENMP
#include <omp.h>
#else
inline int omp_get_thread_num() { return 0; }
#endif

namespace kido {

using namespace internal;  // the restoration phase's constants (restoration.hpp)

namespace {
// f(i, thread) for i = 0, ..., count - 1, on `threads` OpenMP threads; thread in [0, threads) is the
// OpenMP thread number (it picks the thread's workspace). One thread runs a plain loop: an OpenMP region
// with a false if() clause still builds a team, and libgomp heap-allocates it on every such region.
template <class F>
void forEachStage(int count, int threads, F&& f) {
  if (threads > 1) {
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int i = 0; i < count; ++i) f(i, omp_get_thread_num());
  } else {
    for (int i = 0; i < count; ++i) f(i, 0);
  }
}
}  // namespace

const char* toString(SolverStatus status) {
  switch (status) {
    case SolverStatus::Converged:
      return "converged";
    case SolverStatus::MaxIterations:
      return "max_iterations";
    case SolverStatus::LineSearchFailed:
      return "line_search_failed";
    case SolverStatus::NumericalFailure:
      return "numerical_failure";
    case SolverStatus::Infeasible:
      return "infeasible";
  }
  return "unknown";
}

const char* toString(BarrierUpdate update) {
  switch (update) {
    case BarrierUpdate::Monotone:
      return "monotone";
    case BarrierUpdate::Fixed:
      return "fixed";
    case BarrierUpdate::Adaptive:
      return "adaptive";
  }
  return "unknown";
}

const char* toString(LineSearchMethod method) {
  return method == LineSearchMethod::Filter ? "filter" : "merit";
}

void SolverOptions::check() const {
  auto fail = [](const std::string& msg) { throw std::invalid_argument("kido.SolverOptions: " + msg); };
  if (max_iterations < 0) fail("max_iterations must be >= 0");
  if (!(kkt_tolerance > 0) || !std::isfinite(kkt_tolerance)) fail("kkt_tolerance must be finite and > 0");
  if (threads < 1 || threads > kMaxThreads)
    fail("threads must be >= 1 and <= " + std::to_string(kMaxThreads) + " (SolverOptions.max_threads), got " +
         std::to_string(threads));
  if (!(armijo > 0 && armijo < 0.5)) fail("armijo must be in (0, 0.5)");
  if (!(backtracking > 0 && backtracking < 1)) fail("backtracking must be in (0, 1)");
  if (!(min_step > 0 && min_step < 1)) fail("min_step must be in (0, 1)");
  if (!(slow_contraction > 0 && slow_contraction < 1)) fail("slow_contraction must be in (0, 1)");
  if (!(barrier_init > 0) || !std::isfinite(barrier_init)) fail("barrier_init must be finite and > 0");
  if (!(barrier_kkt_factor > 0) || !std::isfinite(barrier_kkt_factor)) fail("barrier_kkt_factor must be > 0");
  if (!(barrier_decrease > 0 && barrier_decrease < 1)) fail("barrier_decrease must be in (0, 1)");
  if (!(barrier_superlinear > 1 && barrier_superlinear < 2)) fail("barrier_superlinear must be in (1, 2)");
  if (!(fraction_to_boundary > 0 && fraction_to_boundary < 1)) fail("fraction_to_boundary must be in (0, 1)");
  if (!(contact_regularization >= 0) || !std::isfinite(contact_regularization))
    fail("contact_regularization must be finite and >= 0");
}

Solver::Solver(std::shared_ptr<const Problem> problem, SolverOptions options)
    : problem_(std::move(problem)),
      options_(options),
      riccati_(problem_ ? problem_->robot().nv() : 0, problem_ ? problem_->numStages() : 1,
               problem_ ? problem_->timeStep() : 1.0) {
  if (!problem_) throw std::invalid_argument("kido.Solver: problem is null");
  options_.check();
  const Robot& robot = problem_->robot();
  if (!robot.hasEuclideanTangent() && !robot.hasFloatingBase())
    throw std::invalid_argument(
        "kido.Solver: the robot has joints whose configuration space is not a vector space (spherical or "
        "planar joints) below its root; supported are revolute, prismatic and continuous joints on a fixed "
        "base or under a free-flyer root");
  contact_path_ = problem_->hasStageEqualities();
  const int n = robot.nv(), N = problem_->numStages();
  solution_ = Solution(robot.nq(), n, N);
  trial_ = solution_;
  direction_ = Direction(n, N);
  initial_residual_ = Vector::Zero(2 * n);
  initial_x0_ = Vector::Zero(2 * n);
  scratch_ = Vector::Zero(n);
  reserveRobotData();
  reason_.reserve(400);  // every reason fits: setting it never allocates
  barrier_ = options_.barrier_init;
  initializeFromInitialState();  // builds the workspaces first
}

void Solver::reserveRobotData() {
  while (static_cast<int>(robot_data_.size()) < options_.threads)
    robot_data_.emplace_back(problem_->robot().model());  // in place: see robot_data_
}

void Solver::rebuildIfProblemChanged() {
  if (!stages_.empty() && structure_version_ == problem_->structureVersion()) return;
  evaluated_ = false;
  // A contact declared since the last build switches a fixed-base problem to the contact path.
  contact_path_ = problem_->hasStageEqualities();
  const int N = problem_->numStages();
  stages_.clear();
  for (int i = 0; i < N; ++i)
    stages_.push_back(std::make_unique<StageKKTData>(problem_->robot(), problem_->runningCosts(i),
                                                     problem_->runningConstraints(i), false,
                                                     problem_->contacts().numForces(i)));
  stages_.push_back(std::make_unique<StageKKTData>(problem_->robot(), problem_->terminalCosts(),
                                                   problem_->terminalConstraints(), true));
  if (contact_path_) rebuildContactPath();
  for (int i = 0; i <= N; ++i) {
    const int m = stages_[i]->ineq.m;
    direction_.ds[i] = Vector::Zero(m);
    direction_.dnu[i] = Vector::Zero(m);
    trial_.s[i] = trial_.nu[i] = Vector::Zero(m);
    solution_.p[i] = trial_.p[i] = direction_.dp[i] = Vector::Zero(m);
  }
  restoration_ = false;
  structure_version_ = problem_->structureVersion();
  if (!slacksValid()) initializeSlacks();
  restoration_reference_ = solution_;  // sized here: entering the restoration phase then allocates nothing
}

void Solver::rebuildContactPath() {
  const int N = problem_->numStages(), n = problem_->robot().nv();
  std::vector<ConstrainedStageSize> sizes;
  for (int i = 0; i <= N; ++i) {
    stages_[i]->contact = std::make_unique<ContactStageData>(*problem_, i);
    if (i < N) sizes.push_back({problem_->contacts().numForces(i), problem_->numEqualities(i)});
  }
  const int nb = problem_->robot().hasFloatingBase() ? 6 : 0;
  contact_riccati_ = std::make_unique<ConstrainedRiccati>(n, nb, problem_->timeStep(), sizes);
  resizeContactVariables(solution_);
  resizeContactVariables(trial_);
  for (int i = 0; i < N; ++i) {
    direction_.df[i] = Vector::Zero(problem_->contacts().numForces(i));
    direction_.mu[i] = Vector::Zero(problem_->numEqualities(i));
  }
}

double Solver::unscaledPrimalResidual() const {
  // The KKT error weighs (2) and (5) by Δτ, as they enter the Lagrangian: for Δτ << 1 it is small at
  // iterates whose torques are far from ID(q, v, a). Convergence needs them small by themselves too.
  double squared = 0;
  for (const auto& st : stages_) {
    squared += st->id_residual.squaredNorm();
    if (st->contact) squared += st->contact->equality.squaredNorm();
  }
  return std::sqrt(squared);
}

void Solver::initializeContactForces() {
  // The weight split evenly over the active contacts, along each contact's normal: a start inside the
  // friction cones (f = 0 would sit on their apex), and close to the solution of a standing robot.
  const pinocchio::Model& model = problem_->robot().model();
  double mass = 0;
  for (const auto& inertia : model.inertias) mass += inertia.mass();
  const double g = model.gravity.linear().norm();
  const ContactSchedule& contacts = problem_->contacts();
  for (int i = 0; i < problem_->numStages(); ++i) {
    const auto& active = contacts.activeContacts(i);
    if (active.empty()) continue;
    const double share = mass * g / static_cast<double>(active.size());
    for (int k : active) {
      const ContactDeclaration& c = contacts.contact(k);
      const int o = contacts.forceOffset(i, k);
      if (c.type == ContactType::Point3D)
        solution_.f[i].segment<3>(o) = share * c.reference.rotation().col(2);
      else
        solution_.f[i][o + 2] = share;  // the sole's normal is its frame's z axis
    }
  }
}

void Solver::resizeContactVariables(Solution& x) const {
  // Keep a warm start where a stage's sizes did not change; zeros where its contacts did.
  for (int i = 0; i < problem_->numStages(); ++i) {
    const int nf = problem_->contacts().numForces(i), nc = problem_->numEqualities(i);
    if (x.f[i].size() != nf) x.f[i] = Vector::Zero(nf);
    if (x.mu[i].size() != nc) x.mu[i] = Vector::Zero(nc);
  }
}

void Solver::initializeFromInitialState() {
  // The paper's Fig. 2 initialisation: every (q_i, v_i) at the initial state, a_i = 0, u_i = 0 and all
  // multipliers 0. The first Newton step makes u consistent with (2) whatever u was (u enters the
  // condensed system only through ID - u and L_u, whose combination is independent of u).
  rebuildIfProblemChanged();  // the slacks below are sized by the stage workspaces
  evaluated_ = false;
  const int N = problem_->numStages();
  for (int i = 0; i <= N; ++i) {
    solution_.q[i] = problem_->initialConfiguration();
    solution_.v[i] = problem_->initialVelocity();
    solution_.lambda[i].setZero();
    solution_.gamma[i].setZero();
    if (i == N) break;
    solution_.a[i].setZero();
    solution_.u[i].setZero();
    solution_.beta[i].setZero();
    solution_.f[i].setZero();
    solution_.mu[i].setZero();
  }
  if (contact_path_) initializeContactForces();
  initializeSlacks();
}

void Solver::initializeSlacks() {
  const int N = problem_->numStages();
  const Vector empty;
  for (int i = 0; i <= N; ++i) {
    const Solution& x = solution_;
    const StagePoint y =
        i < N ? StagePoint{x.q[i], x.v[i], x.a[i], x.u[i], x.f[i], problem_->contacts().forceOffsets(i)}
              : StagePoint{x.q[i], x.v[i], empty, empty};
    const auto& constraints = i < N ? problem_->runningConstraints(i) : problem_->terminalConstraints();
    kido::initializeSlacks(constraints, problem_->robot(), y, options_.barrier_init, stages_[i]->ineq,
                           solution_.s[i], solution_.nu[i]);
  }
}

bool Solver::slacksValid() const {
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    const int m = stages_[i]->ineq.m;
    if (solution_.s[i].size() != m || solution_.nu[i].size() != m) return false;
    if (m > 0 && !(solution_.s[i].minCoeff() > 0 && solution_.nu[i].minCoeff() > 0)) return false;
  }
  return true;
}

bool Solver::initialStateViolatesFixedRows() {
  // (3) fixes q_0 = q̄ and v_0 = v̄, so a stage-0 inequality of (q, v) alone is a fixed number: if the initial
  // state violates it, no trajectory satisfies it. (Without this test the interior point only finds out by
  // line-search failure: the residual g + s of such a row cannot shrink.)
  const unsigned fixed = variableBit(StageVariable::q) | variableBit(StageVariable::v);
  const auto& constraints = problem_->runningConstraints(0);
  StageInequalityData& d = stages_[0]->ineq;
  const Solution& x = solution_;
  const StagePoint y{problem_->initialConfiguration(),    problem_->initialVelocity(), x.a[0], x.u[0], x.f[0],
                     problem_->contacts().forceOffsets(0)};
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    if ((constraints[k]->hessianVariables() & ~fixed) != 0) continue;
    constraints[k]->calc(*d.data[k], problem_->robot(), y);
    Eigen::Index row = 0;
    const double excess = d.data[k]->g.size() > 0 ? d.data[k]->g.maxCoeff(&row) : 0.0;
    if (!(excess > options_.kkt_tolerance)) continue;  // NaN: left to the KKT error's finiteness test
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "the initial state violates %s at stage 0 by %.3g (its row %d), and (3) fixes q_0, v_0 to "
                  "it: start inside the bounds, or apply them from stage 1 on (addRunningConstraint(c, i))",
                  constraints[k]->name().c_str(), excess, static_cast<int>(row));
    reason_.assign(msg);
    return true;
  }
  return false;
}

void Solver::setBarrier(double barrier) {
  if (!(barrier > 0) || !std::isfinite(barrier))
    throw std::invalid_argument("kido.Solver: barrier must be > 0");
  if (evaluated_)
    shiftBarrier(barrier);
  else
    barrier_ = barrier;
}

void Solver::setInitialGuess(const Solution& guess) {
  checkSolution(guess, problem_->robot(), problem_->numStages());
  rebuildIfProblemChanged();  // slacksValid and initializeSlacks read the stage workspaces
  evaluated_ = false;
  for (int i = 0; i < problem_->numStages(); ++i) {
    const auto bad = [&](const Vector& x, int size) {
      return x.size() != 0 && (x.size() != size || !x.allFinite());
    };
    if (bad(guess.f[i], problem_->contacts().numForces(i)) || bad(guess.mu[i], problem_->numEqualities(i))) {
      std::ostringstream msg;
      msg << "initial guess: f[" << i << "] / mu[" << i << "] must have sizes "
          << problem_->contacts().numForces(i) << " / " << problem_->numEqualities(i)
          << " (the stage's active contacts) and finite entries";
      throw std::invalid_argument(msg.str());
    }
  }
  solution_ = guess;
  resizeContactVariables(solution_);
  solution_.p.resize(stages_.size());  // the restoration phase's elastic slacks are the solver's own
  for (std::size_t i = 0; i < stages_.size(); ++i) solution_.p[i].setZero(stages_[i]->ineq.m);
  for (auto& q : solution_.q) q = problem_->robot().normalize(q);
  if (!slacksValid()) initializeSlacks();  // a guess without (valid) slacks and duals
}

void Solver::evaluateAt(const Solution& s, bool exact_hessian) {
  const int N = problem_->numStages();
  reserveRobotData();  // allocates only if options().threads grew since the last evaluation
  const RestorationTerms* restoration = restoration_ ? &restoration_terms_ : nullptr;
  forEachStage(N + 1, options_.threads, [&](int i, int thread) {
    RobotData& robot_data = robot_data_[thread];
    if (contact_path_) {
      if (i < N)
        evaluateContactStage(*problem_, i, s, robot_data, *stages_[i], contact_riccati_->stage(i), barrier_,
                             restoration);
      else
        evaluateContactTerminal(*problem_, s, robot_data, *stages_[N], contact_riccati_->terminal(), barrier_,
                                restoration);
    } else if (i < N) {
      evaluateStage(*problem_, i, s, robot_data, *stages_[i], riccati_.stage(i), exact_hessian, barrier_,
                    restoration);
    } else {
      evaluateTerminal(*problem_, s, robot_data, *stages_[N], riccati_.terminal(), barrier_, restoration);
    }
  });
  if (contact_path_)
    contactInitialState(*problem_, s, *stages_[0], initial_residual_, initial_x0_);
  else
    initialStateResidual(*problem_, s, initial_residual_);
  sumStageMeasures();
}

void Solver::sumStageMeasures() {
  // Serial reduction in a fixed order, so any thread count gives the same numbers.
  double primal = initial_residual_.squaredNorm(), dual = 0, cost = 0, l1 = initial_residual_.lpNorm<1>();
  double complementarity = 0, barrier_complementarity = 0, barrier_cost = 0, violation = 0;
  for (const auto& st : stages_) {
    primal += st->primal_squared + st->ineq.residual_squared;
    dual += st->dual_squared;
    cost += st->cost;
    l1 += st->constraint_l1 + st->ineq.residual_l1;
    complementarity += st->ineq.complementarity_squared;
    barrier_complementarity += st->ineq.barrier_complementarity_squared;
    barrier_cost += st->ineq.barrier_value;
    violation = std::max(violation, st->ineq.max_violation);
  }
  primal_residual_ = std::sqrt(primal);
  dual_residual_ = std::sqrt(dual);
  // (2)–(4), (7), (8)–(11) and (12): s∘ν of the original problem, s∘ν - ε of the barrier subproblem.
  kkt_error_ = std::sqrt(primal + dual + complementarity);
  barrier_kkt_error_ = std::sqrt(primal + dual + barrier_complementarity);
  cost_ = cost;
  barrier_cost_ = barrier_cost;
  constraint_l1_ = l1;
  max_violation_ = violation;
}

double Solver::evaluate() {
  rebuildIfProblemChanged();
  exact_hessian_active_ = options_.exact_hessian && !contact_path_;  // Gauss-Newton only with contacts
  evaluateAt(solution_, exact_hessian_active_);
  evaluated_ = true;
  return kkt_error_;
}

bool Solver::computeDirection() {
  if (contact_path_) return computeContactDirection();
  const int failed_stage = riccati_.backward();
  if (failed_stage >= 0) {
    // snprintf into reason_'s reserved capacity: with the exact Hessian this failure is a normal event
    // (Gauss-Newton fallback) and must not allocate.
    char msg[160];
    std::snprintf(msg, sizeof msg,
                  "Riccati recursion: Q_ww is not positive definite at stage %d (add a positive torque or "
                  "acceleration cost)",
                  failed_stage);
    reason_.assign(msg);
    return false;
  }
  const int n = problem_->robot().nv(), N = problem_->numStages();
  // (17): Δq_0 = δ(q̄, q_0), Δv_0 = v̄ - v_0 (δ_{q_0} = -I).
  riccati_.forward(initial_residual_, direction_.dq, direction_.dv, direction_.da, direction_.lambda,
                   direction_.gamma);
  // Lines 7–9 are parallel in the paper, but at small nv a stage's expansion (~0.3 us at nv = 7) costs
  // less than an OpenMP fork/join and the cache traffic of handing stages to another core (measured:
  // 2 threads made computeDirection 50% slower at nv = 7, N = 50). Parallel only for large robots.
  constexpr int kParallelExpansionMinNv = 20;
  forEachStage(N, n >= kParallelExpansionMinNv ? options_.threads : 1,
               [&](int i, int) { expandStage(*problem_, i, solution_, *stages_[i], direction_); });
  expandTerminal(*problem_, solution_, *stages_[N], direction_);
  fractionToBoundary();
  return true;
}

bool Solver::computeContactDirection() {
  contact_riccati_->options().dual_regularization = options_.contact_regularization;
  const int failed_stage = contact_riccati_->backward();
  if (failed_stage >= 0) {
    char msg[160];
    std::snprintf(msg, sizeof msg,
                  "Riccati recursion: the stage KKT system is singular at stage %d (add a torque cost on the "
                  "actuated joints, or check the contact Jacobians)",
                  failed_stage);
    reason_.assign(msg);
    return false;
  }
  const int N = problem_->numStages();
  const int n = problem_->robot().nv();
  contact_riccati_->forward(initial_x0_);
  for (int i = 0; i <= N; ++i) {
    const ConstrainedRiccati& r = *contact_riccati_;
    direction_.dq[i] = r.state(i).head(n);
    direction_.dv[i] = r.state(i).tail(n);
    direction_.lambda[i] = r.costate(i).head(n);  // π_q; expandContactStage maps it to λ on the manifold
    direction_.gamma[i] = r.costate(i).tail(n);
    if (i == N) break;
    direction_.da[i] = r.control(i).head(n);
    direction_.df[i] = r.control(i).tail(direction_.df[i].size());
    direction_.mu[i] = r.multiplier(i);  // Δτ μ⁺
  }
  forEachStage(N, options_.threads,
               [&](int i, int) { expandContactStage(*problem_, i, solution_, *stages_[i], direction_); });
  expandContactTerminal(*problem_, solution_, *stages_[N], direction_);
  fractionToBoundary();
  return true;
}

void Solver::fractionToBoundary() {
  max_step_primal_ = max_step_dual_ = 1.0;
  const double tau = options_.fraction_to_boundary;
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    if (stages_[i]->ineq.m == 0) continue;
    max_step_primal_ =
        std::min(max_step_primal_, kido::fractionToBoundary(solution_.s[i], direction_.ds[i], tau));
    max_step_dual_ =
        std::min(max_step_dual_, kido::fractionToBoundary(solution_.nu[i], direction_.dnu[i], tau));
    if (!restoration_) continue;  // elastic rows: p > 0 and ν < ρ (the dual of p is ρ - ν) too
    max_step_primal_ =
        std::min(max_step_primal_, kido::fractionToBoundary(solution_.p[i], direction_.dp[i], tau));
    max_step_dual_ = std::min(max_step_dual_, kido::fractionToUpperBound(solution_.nu[i], direction_.dnu[i],
                                                                         kRestorationPenalty, tau));
  }
}

void Solver::updateBarrier() {
  // Monotone (Fiacco–McCormick) update as in Ipopt: once the barrier subproblem is solved to κ_ε ε,
  // ε ← max(ε_min, min(κ_μ ε, ε^θ)), possibly several times at one iterate. Each decrease updates the
  // stages' ε terms (the condensed gradient depends on ε) without linearising the dynamics again.
  const double barrier_min = options_.kkt_tolerance / 10;
  while (barrier_ > barrier_min && barrier_kkt_error_ <= options_.barrier_kkt_factor * barrier_) {
    shiftBarrier(std::max(barrier_min, std::min(options_.barrier_decrease * barrier_,
                                                std::pow(barrier_, options_.barrier_superlinear))));
  }
}

void Solver::probeBarrier() {
  // Mehrotra's probing: the affine-scaling direction (ε = 0, same linearisation) predicts the average
  // complementarity μ_aff one step could reach; ε = σ μ with σ = (μ_aff / μ)³ centres the step as much as
  // that prediction says is needed. Only the ε terms change between the two directions (shiftBarrier).
  double complementarity = 0;
  int m = 0;
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    complementarity += solution_.s[i].dot(solution_.nu[i]);
    m += stages_[i]->ineq.m;
  }
  if (m == 0) return;
  const double mu = complementarity / m, previous = barrier_;
  shiftBarrier(0.0);
  if (!computeDirection()) return shiftBarrier(previous);
  double alpha_primal = 1, alpha_dual = 1, affine = 0;
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    alpha_primal = std::min(alpha_primal, kido::fractionToBoundary(solution_.s[i], direction_.ds[i], 1.0));
    alpha_dual = std::min(alpha_dual, kido::fractionToBoundary(solution_.nu[i], direction_.dnu[i], 1.0));
  }
  for (std::size_t i = 0; i < stages_.size(); ++i)
    affine += (solution_.s[i] + alpha_primal * direction_.ds[i])
                  .dot(solution_.nu[i] + alpha_dual * direction_.dnu[i]);
  const double sigma = std::pow(std::max(affine / m, 0.0) / mu, 3);
  const double barrier_min = options_.kkt_tolerance / 10, barrier_max = 1e3 * options_.barrier_init;
  shiftBarrier(std::clamp(sigma * mu, barrier_min, barrier_max));
}

void Solver::shiftBarrier(double barrier) {
  // The stages were last evaluated at solution_ with barrier_: only their ε terms change.
  const int N = problem_->numStages();
  const double delta = barrier - barrier_;
  forEachStage(N + 1, options_.threads, [&](int i, int) {
    StageKKTData& data = *stages_[i];
    if (contact_path_ && i < N)
      shiftContactStageBarrier(*problem_, i, solution_, data, contact_riccati_->stage(i), barrier_, delta);
    else if (contact_path_)
      shiftContactTerminalBarrier(*problem_, solution_, data, contact_riccati_->terminal(), barrier_, delta);
    else if (i < N)
      shiftStageBarrier(*problem_, i, solution_, data, riccati_.stage(i), barrier_, delta);
    else
      shiftTerminalBarrier(*problem_, solution_, data, riccati_.terminal(), barrier_, delta);
  });
  barrier_ = barrier;
  sumStageMeasures();
  filter_.clear();  // a new barrier problem (Ipopt resets its filter too)
}

bool Solver::gaussNewtonDirection() {
  evaluateAt(solution_, false);
  return computeDirection();
}

bool Solver::contractsSlowly(const std::vector<IterationStats>& history) const {
  constexpr int kWindow = 5, kFirstCheck = 10;
  const int k = static_cast<int>(history.size());  // the current iterate is number k
  if (k < kFirstCheck) return false;
  const double before = history[k - kWindow].kkt_error;
  return kkt_error_ > std::pow(options_.slow_contraction, kWindow) * before;
}

bool Solver::safeguardDuals() {
  // Ipopt's safeguard (κ_Σ = 1e10): keep each ν within [ε/(κ s), κ ε/s], so the barrier Hessian σ = ν/s stays
  // within a factor κ of the primal one ε/s². A full dual step after a short primal one (a start far
  // outside the limits) could otherwise inflate ν without bound.
  constexpr double kappa = 1e10;
  bool changed = false;
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    Vector& nu = solution_.nu[i];
    const Vector& s = solution_.s[i];
    for (Eigen::Index k = 0; k < nu.size(); ++k) {
      const double clamped = std::clamp(nu[k], barrier_ / (kappa * s[k]), kappa * barrier_ / s[k]);
      changed = changed || clamped != nu[k];
      nu[k] = clamped;
    }
  }
  return changed;
}

bool Solver::describeNonFinite(const char* what) {
  // The first stage whose measures are not finite, and which of them: where a NaN or inf came from.
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    const StageKKTData& st = *stages_[i];
    const char* part = !std::isfinite(st.cost)             ? "cost"
                       : !std::isfinite(st.primal_squared) ? "dynamics residual (2)-(4)"
                       : !std::isfinite(st.dual_squared)   ? "stationarity residual (8)-(11)"
                       : !std::isfinite(st.ineq.residual_squared + st.ineq.barrier_value)
                           ? "inequality residual or barrier term"
                           : nullptr;
    if (!part) continue;
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "%s: stage %d has a non-finite %s (NaN or inf from the model, costs or limits)", what,
                  static_cast<int>(i), part);
    reason_.assign(msg);
    return true;
  }
  if (std::isfinite(kkt_error_) && std::isfinite(barrier_kkt_error_)) return false;
  reason_.assign(what);
  reason_.append(": the initial-state residual (3) is not finite");
  return true;
}

SolverResult Solver::solve() {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto elapsed_ms = [&] { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); };
  options_.check();
  SolverResult result;
  // Reserved so that iterations do not allocate, up to a cap: max_iterations may be huge (a solve that
  // converges in 3 iterations must not reserve gigabytes); beyond it the history grows as needed.
  const long reserved = std::min<long>(options_.max_iterations + 1L, SolverResult::kReservedHistory);
  result.history.reserve(static_cast<std::size_t>(reserved));
  if (options_.verbose) printIterationHeader(*problem_, options_);
  double rho = 0;
  const bool interior_point = problem_->hasInequalities();
  barrier_ = options_.barrier_init;
  rebuildIfProblemChanged();
  restoration_ = false;  // a solve starts in the main phase, whatever the last one ended in
  restorations_ = 0;
  const bool infeasible_start = interior_point && initialStateViolatesFixedRows();
  // The restoration phase is the interior point's fallback (failed line search or Riccati recursion, a
  // stalled main phase), entered from the main phase at most kMaxRestorations times per solve.
  const auto can_restore = [&] {
    return interior_point && !restoration_ && restorations_ < kMaxRestorations;
  };
  evaluate();
  resetFilter();
  for (int k = 0;; ++k) {
    if (restoration_ && restorationSucceeded()) {
      leaveRestoration();
      rho = 0;  // the main phase's merit function from here
    }
    const BarrierUpdate barrier_update = restoration_ ? BarrierUpdate::Monotone : options_.barrier_update;
    if (interior_point && barrier_update == BarrierUpdate::Monotone) updateBarrier();
    // With a fixed barrier the solve targets the barrier subproblem's KKT conditions.
    const bool fixed_barrier = interior_point && barrier_update == BarrierUpdate::Fixed;
    const double kkt = fixed_barrier ? barrier_kkt_error_ : kkt_error_;
    IterationStats stats{k,
                         cost_,
                         kkt,
                         primal_residual_,
                         dual_residual_,
                         0.0,
                         0.0,
                         false,
                         interior_point ? barrier_ : 0.0,
                         0.0,
                         max_violation_,
                         restoration_};
    if (!restoration_ && !exact_hessian_active_ && !contact_path_ && options_.switch_to_exact_hessian &&
        contractsSlowly(result.history)) {
      exact_hessian_active_ = true;
      evaluateAt(solution_, true);  // same iterate and residuals, now with β^T ∇²ID in the Hessian
    }
    stats.exact_hessian = exact_hessian_active_;
    if (interior_point && barrier_update == BarrierUpdate::Adaptive && !infeasible_start &&
        std::isfinite(kkt) && kkt > options_.kkt_tolerance && k < options_.max_iterations) {
      probeBarrier();
      stats.barrier = barrier_;  // the ε of this iteration's step
    }
    bool stop = true;
    if (infeasible_start) {
      result.status = SolverStatus::Infeasible;
      result.reason = reason_;
    } else if (!std::isfinite(kkt) || !std::isfinite(cost_)) {
      result.status = SolverStatus::NumericalFailure;
      describeNonFinite("the iterate");
      result.reason = reason_;
    } else if (restoration_ && kkt <= options_.kkt_tolerance) {
      // The restoration problem is solved and its point still violates the constraints (else it would
      // have returned to the main phase above): a stationary point of the violation.
      result.status = SolverStatus::Infeasible;
      describeInfeasibility();
      result.reason = reason_;
    } else if (kkt <= options_.kkt_tolerance && max_violation_ <= options_.kkt_tolerance &&
               unscaledPrimalResidual() <= options_.kkt_tolerance) {
      result.status = SolverStatus::Converged;
      result.reason = "KKT error below tolerance";
      if (contact_path_)
        contact_riccati_->backward();
      else
        riccati_.backward();  // feedback gain at the solution itself
    } else if (k == options_.max_iterations) {
      result.status = SolverStatus::MaxIterations;
      result.reason = "maximum number of iterations reached";
    } else if (!computeDirection() && !(exact_hessian_active_ && gaussNewtonDirection())) {
      if (can_restore()) {
        // With positive costs the Riccati recursion fails only when the duals have blown up (σ = ν/s
        // beyond what a Cholesky factor resolves): the restoration phase restarts them from 0, as for
        // a failed line search.
        enterRestoration();
        rho = 0;
        stop = false;
      } else {
        result.status = SolverStatus::NumericalFailure;
        result.reason = reason_;
      }
    } else {
      stats.step_size = lineSearch(rho);
      stats.step_size_dual = interior_point && stats.step_size > 0 ? max_step_dual_ : 0.0;
      if (stats.step_size == 0 && nonfinite_trials_only_) {
        result.status = SolverStatus::NumericalFailure;
        result.reason = reason_ + " at every step size down to min_step; the last finite iterate is kept";
      } else if (stats.step_size == 0 && can_restore()) {
        enterRestoration();  // no step: the next iteration is the restoration phase's first
        rho = 0;
        stop = false;
      } else if (stats.step_size == 0) {
        result.status = SolverStatus::LineSearchFailed;
        result.reason = restoration_
                            ? "the restoration phase found no step that reduces the constraint violation"
                            : "no step size above min_step decreases the merit function";
      } else {
        stop = false;
        ++result.iterations;
      }
    }
    stats.time_ms = elapsed_ms();
    result.history.push_back(stats);
    if (!stop && can_restore() && stalls(result.history)) {
      enterRestoration();
      rho = 0;
    }
    if (options_.verbose) printIterationRow(stats);
    if (stop) break;
  }
  if (restoration_) {  // report the problem's own cost and KKT error at the restoration's last iterate
    restoration_ = false;
    barrier_ = main_barrier_;
    evaluateAt(solution_, false);
  }
  result.restorations = restorations_;
  result.kkt_error =
      interior_point && options_.barrier_update == BarrierUpdate::Fixed ? barrier_kkt_error_ : kkt_error_;
  result.cost = cost_;
  result.barrier = interior_point ? barrier_ : 0.0;
  result.max_violation = max_violation_;
  result.primal_residual = primal_residual_;
  result.dual_residual = dual_residual_;
  result.solve_time_ms = elapsed_ms();
  reason_ = result.reason;
  evaluated_ = true;  // every exit leaves the stages evaluated at solution_
  if (options_.verbose) printIterationSummary(result);
  return result;
}

Matrix Solver::accelerationFeedbackGain() const {
  if (!contact_path_) return riccati_.factor(0).K;
  return contact_riccati_->feedbackGainW().topRows(problem_->robot().nv());
}

Matrix Solver::torqueFeedbackGain() const {
  const int n = problem_->robot().nv();
  Matrix K(n, 2 * n);
  torqueFeedbackGain(K);
  return K;
}

}  // namespace kido
