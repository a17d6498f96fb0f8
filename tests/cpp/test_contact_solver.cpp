// The contact path (floating base, contacts, stage equalities (5)): the Riccati direction against the dense
// Newton system in every variable and multiplier, and converged solutions against pinocchio's dynamics.

#include <Eigen/LU>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include "kido/solver/contact_stage.hpp"
#include "kido/solver/dense_newton.hpp"
#include "kido/solver/stage_kkt.hpp"
#include "legged_common.hpp"

namespace {

using namespace kido_test;
using kido::ContactType;
using kido::Direction;
using kido::Solver;

/// A random iterate near standing (configurations on the manifold, forces near the weight split).
kido::Solution randomLeggedIterate(const Solver& solver, Rng& rng) {
  const kido::Problem& p = solver.problem();
  const kido::Robot& robot = p.robot();
  kido::Solution s = solver.solution();
  const int n = robot.nv();
  for (int i = 0; i <= p.numStages(); ++i) {
    s.q[i] = integrate(robot, standing(robot), uniform(rng, n, -0.05, 0.05));
    s.v[i] = uniform(rng, n, -0.3, 0.3);
    s.lambda[i] = uniform(rng, n, -1, 1);
    s.gamma[i] = uniform(rng, n, -1, 1);
    if (i == p.numStages()) break;
    s.a[i] = uniform(rng, n, -1, 1);
    s.u[i] = uniform(rng, n, -5, 5);
    s.beta[i] = uniform(rng, n, -1, 1);
    s.f[i] = uniform(rng, static_cast<int>(s.f[i].size()), 20, 80);
    s.mu[i] = uniform(rng, static_cast<int>(s.mu[i].size()), -1, 1);
  }
  return s;
}

struct LeggedCase {
  std::string label;
  std::shared_ptr<const kido::Robot> robot;
  std::vector<std::string> feet;
  ContactType type;
  LeggedSpec spec;
};

std::vector<LeggedCase> leggedCases() {
  std::vector<LeggedCase> out;
  LeggedSpec spec;
  out.push_back(
      {"anymal, 4 point contacts", anymalStanding(), anymalFootNames(), ContactType::Point3D, spec});
  spec.inactive_contact = 1;
  out.push_back({"anymal, RF_FOOT inactive on stages 1..N/2", anymalStanding(), anymalFootNames(),
                 ContactType::Point3D, spec});
  spec.inactive_contact = -1;
  out.push_back({"talos legs, two 6D soles",
                 talosLegs(),
                 {"left_sole_link", "right_sole_link"},
                 ContactType::Surface6D,
                 spec});
  spec.friction = spec.limits = spec.force_cost = false;
  out.push_back({"anymal, equalities only", anymalStanding(), anymalFootNames(), ContactType::Point3D, spec});
  return out;
}

// The direction of the condensing + constrained Riccati recursion + expansion equals the dense LU solve of
// the full Newton system (q, v, a, u, f, λ, γ, β, μ, s, ν), which uses none of them.
TEST(ContactNewtonDirection, RiccatiMatchesDenseNewtonSystem) {
  unsigned seed = 4100;
  for (const LeggedCase& c : leggedCases()) {
    SCOPED_TRACE(c.label);
    Rng rng(++seed);
    const auto problem = makeLeggedProblem(c.robot, c.feet, c.type, c.spec, Vector::Zero(3));
    kido::SolverOptions options;
    options.contact_regularization = 0;  // the exact Newton step (δ > 0 perturbs it by δ|μ|)
    Solver solver(problem, options);
    ASSERT_TRUE(solver.usesContactPath());
    solver.setInitialGuess(randomLeggedIterate(solver, rng));
    const double kkt = solver.evaluate();
    ASSERT_TRUE(std::isfinite(kkt));
    ASSERT_GT(kkt, 1.0);
    ASSERT_TRUE(solver.computeDirection()) << solver.reason();
    expectDirectionsNear(solver.direction(), kido::solveDenseNewtonSystem(solver), 1e-8, true);
  }
}

// The barrier update without a new linearisation (friction cones, CoP limits, joint limits).
TEST(ContactNewtonDirection, BarrierUpdateMatchesAFreshEvaluation) {
  unsigned seed = 4200;
  for (const LeggedCase& c : leggedCases()) {
    if (!c.spec.friction) continue;
    SCOPED_TRACE(c.label);
    Rng rng(++seed);
    Solver solver(makeLeggedProblem(c.robot, c.feet, c.type, c.spec, Vector::Zero(3)));
    solver.setInitialGuess(randomLeggedIterate(solver, rng));
    expectBarrierShiftMatchesFreshEvaluation(solver, 0.1, 0.004);
  }
}

/// Contact forces as pinocchio external forces (joint LOCAL frames), built here from the conventions.
pinocchio::container::aligned_vector<pinocchio::Force> externalForces(const kido::Robot& robot,
                                                                      pinocchio::Data& data,
                                                                      const kido::Problem& p, int i,
                                                                      const Vector& f) {
  const auto& model = robot.model();
  pinocchio::container::aligned_vector<pinocchio::Force> fext(model.njoints, pinocchio::Force::Zero());
  for (int k : p.contacts().activeContacts(i)) {
    const auto& c = p.contacts().contact(k);
    const int o = p.contacts().forceOffset(i, k);
    const auto& frame = model.frames[c.frame];
    pinocchio::Force f_local;
    if (c.type == ContactType::Point3D)  // world axes at the frame origin -> frame axes
      f_local = pinocchio::Force(data.oMf[c.frame].rotation().transpose() * f.segment<3>(o),
                                 Eigen::Vector3d::Zero());
    else
      f_local = pinocchio::Force(f.segment<3>(o), f.segment<3>(o + 3));
    fext[frame.parentJoint] += frame.placement.act(f_local);
  }
  return fext;
}

// A converged solution is physically consistent with pinocchio: RNEA with kido's forces as external forces
// returns kido's torques (zero on the base), and pinocchio's contact dynamics (KKT of M a - J_cᵀ f = u - h,
// J_c a = -(J̇_c v + k_v J_c v + k_p e)), given (q, v, u), returns kido's a and f.
TEST(ContactSolver, ConvergedPostureIsConsistentWithPinocchio) {
  for (const LeggedCase& c : leggedCases()) {
    if (c.spec.inactive_contact >= 0) continue;
    SCOPED_TRACE(c.label);
    LeggedSpec spec = c.spec;
    spec.N = 20;
    spec.T = 1.0;
    Vector shift(3);
    shift << 0.04, -0.02, -0.03;
    const auto problem = makeLeggedProblem(c.robot, c.feet, c.type, spec, shift);
    kido::SolverOptions options;
    options.verbose = std::getenv("KIDO_TEST_VERBOSE") != nullptr;
    Solver solver(problem, options);
    const kido::SolverResult r = solver.solve();
    ASSERT_TRUE(r.converged()) << r.reason << " after " << r.iterations << " iterations, KKT " << r.kkt_error;
    EXPECT_LE(r.kkt_error, 1e-8);
    const kido::Robot& robot = *c.robot;
    const auto& model = robot.model();
    pinocchio::Data data(model);
    const kido::Solution& s = solver.solution();
    const kido::BaumgarteGains& gains = problem->baumgarteGains();
    for (int i = 0; i < spec.N; ++i) {
      SCOPED_TRACE("stage " + std::to_string(i));
      EXPECT_LE(s.u[i].head<6>().lpNorm<Eigen::Infinity>(), 1e-8) << "passive torques";
      pinocchio::framesForwardKinematics(model, data, s.q[i]);
      const auto fext = externalForces(robot, data, *problem, i, s.f[i]);
      const Vector tau = pinocchio::rnea(model, data, s.q[i], s.v[i], s.a[i], fext);
      EXPECT_LE((tau - s.u[i]).lpNorm<Eigen::Infinity>(),
                1e-6 * std::max(1.0, s.u[i].lpNorm<Eigen::Infinity>()));
      // Contact dynamics by hand, in each contact's force frame.
      const int nf = problem->contacts().numForces(i);
      Matrix Jc = Matrix::Zero(nf, robot.nv());
      Vector drift = Vector::Zero(nf);
      pinocchio::computeJointJacobians(model, data, s.q[i]);
      pinocchio::forwardKinematics(model, data, s.q[i], s.v[i], Vector::Zero(robot.nv()));
      pinocchio::updateFramePlacements(model, data);
      for (int k : problem->contacts().activeContacts(i)) {
        const auto& ct = problem->contacts().contact(k);
        const int o = problem->contacts().forceOffset(i, k);
        Matrix J6 = Matrix::Zero(6, robot.nv());
        if (ct.type == ContactType::Point3D) {
          pinocchio::getFrameJacobian(model, data, ct.frame, pinocchio::LOCAL_WORLD_ALIGNED, J6);
          const auto vel = pinocchio::getFrameVelocity(model, data, ct.frame, pinocchio::LOCAL_WORLD_ALIGNED);
          const auto acc =
              pinocchio::getFrameClassicalAcceleration(model, data, ct.frame, pinocchio::LOCAL_WORLD_ALIGNED);
          Jc.middleRows(o, 3) = J6.topRows(3);
          drift.segment<3>(o) = acc.linear() + gains.k_v * vel.linear() +
                                gains.k_p * (data.oMf[ct.frame].translation() - ct.reference.translation());
        } else {
          pinocchio::getFrameJacobian(model, data, ct.frame, pinocchio::LOCAL, J6);
          const auto vel = pinocchio::getFrameVelocity(model, data, ct.frame, pinocchio::LOCAL);
          const auto acc = pinocchio::getFrameAcceleration(model, data, ct.frame, pinocchio::LOCAL);
          Jc.middleRows(o, 6) = J6;
          drift.segment<6>(o) =
              acc.toVector() + gains.k_v * vel.toVector() +
              gains.k_p * pinocchio::log6(ct.reference.actInv(data.oMf[ct.frame])).toVector();
        }
      }
      pinocchio::crba(model, data, s.q[i]);
      data.M.triangularView<Eigen::StrictlyLower>() =
          data.M.transpose().triangularView<Eigen::StrictlyLower>();
      const Vector h = pinocchio::rnea(model, data, s.q[i], s.v[i], Vector::Zero(robot.nv()));
      const int n = robot.nv();
      Matrix K = Matrix::Zero(n + nf, n + nf);
      K.topLeftCorner(n, n) = data.M;
      K.topRightCorner(n, nf) = -Jc.transpose();
      K.bottomLeftCorner(nf, n) = Jc;
      Vector rhs(n + nf);
      rhs << s.u[i] - h, -drift;
      const Vector sol = K.partialPivLu().solve(rhs);
      EXPECT_LE((sol.head(n) - s.a[i]).lpNorm<Eigen::Infinity>(),
                1e-6 * std::max(1.0, s.a[i].lpNorm<Eigen::Infinity>()))
          << "a";
      EXPECT_LE((sol.tail(nf) - s.f[i]).lpNorm<Eigen::Infinity>(),
                1e-6 * std::max(1.0, s.f[i].lpNorm<Eigen::Infinity>()))
          << "f";
    }
    EXPECT_LE(r.max_violation, 1e-8) << "friction cones, limits";
  }
}

TEST(ContactProblem, BadInputIsRefused) {
  auto problem = std::make_shared<kido::Problem>(anymalStanding(), 1.0, 10);
  const Vector q = standing(*anymalStanding());
  EXPECT_THROW(problem->addContact("NO_SUCH_FOOT", ContactType::Point3D, q), std::invalid_argument);
  problem->addContact("LF_FOOT", ContactType::Point3D, q);
  EXPECT_THROW(problem->addContact("LF_FOOT", ContactType::Point3D, q), std::invalid_argument);
  EXPECT_THROW(problem->setContactStatus(0, {true, false}), std::invalid_argument);
  EXPECT_THROW(problem->setContactStatus(10, {true}), std::invalid_argument);
  EXPECT_THROW(problem->setFrictionCoefficient("LF_FOOT", 0.0), std::invalid_argument);
  EXPECT_THROW(problem->setFrictionCoefficient("LF_FOOT", NAN), std::invalid_argument);
  EXPECT_THROW(problem->setCenterOfPressureLimits("LF_FOOT", 0.1, 0.1),
               std::invalid_argument);  // point contact
  EXPECT_THROW(problem->setBaumgarteTimeConstant(-1), std::invalid_argument);
  Vector q_bad = q;
  q_bad.segment<4>(3) *= 1.1;
  EXPECT_THROW(problem->setInitialState(q_bad, Vector::Zero(anymalStanding()->nv())), std::invalid_argument);
  auto legs = std::make_shared<kido::Problem>(talosLegs(), 1.0, 10);
  legs->addContact("left_sole_link", ContactType::Surface6D, standing(*talosLegs()));
  legs->setFrictionCoefficient("left_sole_link", 0.7);
  EXPECT_THROW(legs->setCenterOfPressureLimits("left_sole_link", -0.1, 0.05), std::invalid_argument);
}

}  // namespace
