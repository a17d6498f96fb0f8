#include "kido/mpc/mpc.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

namespace kido {

void MPCOptions::check() const {
  if (iterations < 1) throw std::invalid_argument("MPCOptions: iterations must be >= 1");
  if (!(barrier > 0) || !std::isfinite(barrier))
    throw std::invalid_argument("MPCOptions: barrier must be finite and > 0");
  if (threads < 1 || threads > SolverOptions::kMaxThreads)
    throw std::invalid_argument("MPCOptions: threads must be in [1, 256]");
  if (init_max_iterations < 1) throw std::invalid_argument("MPCOptions: init_max_iterations must be >= 1");
  if (!(init_kkt_tolerance > 0) || !std::isfinite(init_kkt_tolerance))
    throw std::invalid_argument("MPCOptions: init_kkt_tolerance must be finite and > 0");
}

MPC::MPC(std::shared_ptr<Problem> problem, MPCOptions options)
    : problem_(std::move(problem)), options_(options) {
  if (!problem_) throw std::invalid_argument("kido.MPC: problem is null");
  options_.check();
  SolverOptions so;
  applyInitOptions(so);
  solver_ = std::make_unique<Solver>(problem_, so);
  const int n = problem_->robot().nv();
  gain_ = Matrix::Zero(n, 2 * n);
  x_error_ = Vector::Zero(2 * n);
  tangent_ = Vector::Zero(n);
  q_predicted_ = problem_->initialConfiguration();
  v_predicted_ = Vector::Zero(n);
  target_ = problem_->initialConfiguration();
}

void MPC::applyInitOptions(SolverOptions& so) const {
  so.threads = options_.threads;
  so.barrier_init = options_.barrier;
  so.barrier_update = BarrierUpdate::Fixed;  // update() keeps ε: one Newton step cannot follow a schedule
  so.max_iterations = options_.init_max_iterations;
  so.kkt_tolerance = options_.init_kkt_tolerance;
  so.verbose = options_.verbose_init;
}

void MPC::checkState(const Vector& q, const Vector& v, const char* what) const {
  const Robot& robot = problem_->robot();
  // The message strings (heap) are built only when a check fails: update() must not allocate.
  if (q.size() != robot.nq() || !q.allFinite() ||
      robot.quaternionNormError(q) > Robot::kQuaternionNormTolerance)
    robot.checkConfiguration(q, std::string(what) + ": q");
  if (v.size() != robot.nv() || !v.allFinite()) robot.checkTangent(v, std::string(what) + ": v");
}

SolverResult MPC::init(double t, const Vector& q, const Vector& v) {
  if (!std::isfinite(t)) throw std::invalid_argument("kido.MPC.init: t must be finite");
  checkState(q, v, "kido.MPC.init");
  problem_->setInitialState(q, v);
  applyInitOptions(solver_->options());  // the user's other solver options (e.g. exact_hessian) stay
  if (!posture_costs_.empty()) applySchedule(t);
  solver_->initializeFromInitialState();
  SolverResult result = solver_->solve();
  time_ = t;
  pending_shift_ = 0;
  initialized_ = true;
  storeFeedback();
  stats_ = MPCUpdateStats{t, result.kkt_error, result.solve_time_ms, 1.0, result.converged()};
  return result;
}

const MPCUpdateStats& MPC::update(double t, const Vector& q, const Vector& v) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  if (!initialized_) throw std::invalid_argument("kido.MPC.update: call init() first");
  if (!std::isfinite(t)) throw std::invalid_argument("kido.MPC.update: t must be finite");
  if (t < time_) {
    std::ostringstream msg;
    msg << "kido.MPC.update: t = " << t << " s is before the last update's t = " << time_
        << " s (time must not go backwards)";
    throw std::invalid_argument(msg.str());
  }
  checkState(q, v, "kido.MPC.update");
  shiftWarmStart(t - time_);
  problem_->setInitialState(q, v);
  if (!posture_costs_.empty()) applySchedule(t);
  solver_->setBarrier(options_.barrier);
  time_ = t;
  stats_.time = t;
  stats_.ok = true;
  for (int k = 0; k < options_.iterations; ++k) {
    stats_.kkt_error = solver_->evaluate();
    // A non-finite evaluation (a NaN from the model) or direction never reaches the iterate: the previous
    // solution and feedback stay, so the control stays usable and the next update starts from them.
    if (!std::isfinite(stats_.kkt_error) || !solver_->computeDirection()) {
      stats_.ok = false;
      break;
    }
    const double step = solver_->takeStep();
    if (!(step > 0)) {
      stats_.ok = false;
      break;
    }
    stats_.step_size = step;
    storeFeedback();  // K_u of this linearisation (the last one's is the policy's)
  }
  stats_.kkt_error = solver_->barrierKktError();
  stats_.time_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  return stats_;
}

void MPC::shiftWarmStart(double elapsed) {
  const double dt = problem_->timeStep();
  switch (options_.warm_start) {
    case WarmStart::Interpolate:
      solver_->shiftInTime(elapsed);
      break;
    case WarmStart::WholeStages: {
      pending_shift_ += elapsed;
      // A hair below a whole stage counts as one (the sum of 20 periods of 2.5 ms is 0.04999...).
      const double stages = std::floor(pending_shift_ / dt + 1e-9);
      if (stages >= 1) {
        solver_->shiftInTime(stages * dt);
        pending_shift_ = std::max(0.0, pending_shift_ - stages * dt);
      }
      break;
    }
    case WarmStart::None:
      break;
  }
}

void MPC::storeFeedback() { solver_->torqueFeedbackGain(gain_); }

void MPC::control(double t, const ConstVectorRef& q, const ConstVectorRef& v, VectorRef u) {
  const Robot& robot = problem_->robot();
  const int n = robot.nv();
  if (q.size() != robot.nq() || v.size() != n || u.size() != n) {
    std::ostringstream msg;
    msg << "kido.MPC.control: q, v and u must have sizes nq = " << robot.nq() << ", nv = " << n
        << " and nv, got " << q.size() << ", " << v.size() << " and " << u.size();
    throw std::invalid_argument(msg.str());
  }
  if (!std::isfinite(t) || !q.allFinite() || !v.allFinite())
    throw std::invalid_argument("kido.MPC.control: t, q and v must be finite (no NaN or inf entries)");
  if (!initialized_) throw std::invalid_argument("kido.MPC.control: call init() first");
  const Solution& s = solver_->solution();
  // x̂(t): the prediction between stages 0 and 1 (forward Euler makes it linear in time on the manifold).
  const double theta = std::clamp((t - time_) / problem_->timeStep(), 0.0, 1.0);
  robot.subtract(s.q[1], s.q[0], tangent_);
  tangent_ *= theta;
  robot.integrate(s.q[0], tangent_, q_predicted_);
  v_predicted_ = (1.0 - theta) * s.v[0] + theta * s.v[1];
  auto dq = x_error_.head(n);
  robot.subtract(q, q_predicted_, dq);
  x_error_.tail(n) = v - v_predicted_;
  u = s.u[0];
  u.noalias() += gain_ * x_error_;
}

void MPC::setConfigurationSchedule(ConfigurationSchedule schedule) {
  if (schedule.empty()) throw std::invalid_argument("kido.MPC: the configuration schedule is empty");
  for (const Vector& q : schedule.targets()) problem_->robot().checkConfiguration(q, "schedule target");
  findConfigurationCosts();
  schedule_ = std::move(schedule);
  target_function_ = nullptr;
}

void MPC::setConfigurationSchedule(std::function<void(double, VectorRef)> target) {
  if (!target) throw std::invalid_argument("kido.MPC: the configuration target function is empty");
  findConfigurationCosts();
  target_function_ = std::move(target);
  schedule_ = ConfigurationSchedule();
}

void MPC::findConfigurationCosts() {
  const int N = problem_->numStages();
  std::vector<std::shared_ptr<ConfigurationCost>> found(N + 1);
  std::unordered_set<const CostTerm*> seen;
  for (int i = 0; i <= N; ++i) {
    const auto& costs = i < N ? problem_->runningCosts(i) : problem_->terminalCosts();
    for (const CostPtr& c : costs) {
      auto cost = std::dynamic_pointer_cast<const ConfigurationCost>(c);
      if (!cost) continue;
      std::ostringstream msg;
      if (found[i])
        msg << "kido.MPC: stage " << i
            << " has more than one ConfigurationCost; a schedule needs exactly one";
      else if (!seen.insert(cost.get()).second)
        msg << "kido.MPC: stage " << i
            << " shares its ConfigurationCost with another stage; a schedule needs "
            << "one cost object per stage (add_running_cost(cost, i) with a new cost for each i)";
      if (!msg.str().empty()) throw std::invalid_argument(msg.str());
      // The problem holds costs as const (it never changes them); the schedule changes only references.
      found[i] = std::const_pointer_cast<ConfigurationCost>(cost);
    }
  }
  if (seen.empty())
    throw std::invalid_argument(
        "kido.MPC: a configuration schedule needs ConfigurationCost terms in the problem");
  posture_costs_ = std::move(found);
}

void MPC::applySchedule(double t) {
  const double dt = problem_->timeStep();
  for (std::size_t i = 0; i < posture_costs_.size(); ++i) {
    if (!posture_costs_[i]) continue;
    const double ti = t + static_cast<double>(i) * dt;
    if (target_function_) {
      target_function_(ti, target_);
      posture_costs_[i]->setReference(target_);
    } else {
      posture_costs_[i]->setReference(schedule_.at(ti));
    }
  }
}

}  // namespace kido
