// FDDP and DDP through CrocArm, behind the CrocRunner interface.
#include "croc_runner.hpp"

#include <stdexcept>

namespace bench {

namespace {

using Eigen::VectorXd;

class CrocForwardRunner : public CrocRunner {
 public:
  CrocForwardRunner(const pinocchio::Model& model, const VectorXd& q_ref, const VectorXd& u_ref,
                    const CrocOptions& options)
      : arm_(model, q_ref, u_ref, options) {}
  void setInitialState(const VectorXd& q0, const VectorXd& v0) override { arm_.setInitialState(q0, v0); }
  CrocSolveResult solve() override { return arm_.solve(); }
  std::size_t threads() const override { return arm_.threads(); }
  double stopThreshold() const override { return arm_.stopThreshold(); }
  double trajectoryCost(const std::vector<VectorXd>& q, const std::vector<VectorXd>& v,
                        const std::vector<VectorXd>&, const std::vector<VectorXd>& u) override {
    std::vector<VectorXd> xs(q.size());
    for (std::size_t i = 0; i < q.size(); ++i) {
      xs[i].resize(q[i].size() + v[i].size());
      xs[i] << q[i], v[i];
    }
    return arm_.trajectoryCost(xs, u);
  }

 private:
  CrocArm arm_;
};

}  // namespace

std::unique_ptr<CrocRunner> makeCrocRunner(CrocMethod method, const pinocchio::Model& model,
                                           const VectorXd& q_ref, const VectorXd& u_ref,
                                           const CrocOptions& options) {
  CrocOptions o = options;
  switch (method) {
    case CrocMethod::FDDP:
      o.solver = CrocSolver::FDDP;
      return std::make_unique<CrocForwardRunner>(model, q_ref, u_ref, o);
    case CrocMethod::DDP:
      o.solver = CrocSolver::DDP;
      return std::make_unique<CrocForwardRunner>(model, q_ref, u_ref, o);
    case CrocMethod::IntroInvDyn:
      return makeCrocIntroInvDyn(model, q_ref, u_ref, o);
  }
  throw std::logic_error("makeCrocRunner: unknown method");
}

}  // namespace bench
