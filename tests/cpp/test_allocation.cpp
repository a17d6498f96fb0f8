// Heap allocations of the solver after set-up. This executable replaces malloc, calloc, realloc,
// memalign, aligned_alloc, posix_memalign and the global operator new/delete (ELF interposition: every
// shared library of the process, libstdc++, libgomp and libpinocchio included, calls these). While
// a counting window is open, every allocation from any thread is counted and its size recorded. Under
// AddressSanitizer (scripts/sanitize.sh) ASan's allocator counts them instead, through its malloc hook.
//
// What is covered:
//  - Solver::evaluate() + Solver::computeDirection(), from the first call after construction (1 thread)
//    and after a warm-up of the OpenMP team (2 threads): zero allocations.
//  - Solver::solve() (verbose = false), with and without line search, cold (several iterations) and
//    warm-started (0 iterations): the only allocations are the two buffers owned by the returned
//    SolverResult (its history, reserved once with min(max_iterations + 1, kReservedHistory) entries, and
//    its reason string).
//    The count does not depend on the number of iterations, so no iteration allocates.
//  - An MPC loop (Problem::setInitialState + solve() with max_iterations = 1 per control period): the same
//    two result buffers per period, nothing else; setInitialState + evaluate + computeDirection: zero.
//  - ConstrainedRiccati::backward() + forward() (floating base, contacts switching), from the first call
//    after construction, by either factorisation, and when a stage fails: zero.
//  - The robot-level contact algorithms a contact stage calls per iteration (inverse dynamics with contact
//    forces and its derivatives, the Baumgarte residual and its Jacobians, the free-flyer's manifold
//    operations and base blocks, the CoM Jacobian), on ANYmal, Talos and the Panda: zero.

#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <limits>
#include <new>

#include "constrained_lq_testing.hpp"
#include "kido/mpc/mpc.hpp"
#include "kido/ocp/constraint.hpp"
#include "legged_common.hpp"
#include "legged_test_robots.hpp"
#include "test_common.hpp"

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* ptr, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void __libc_free(void* ptr);
}

// Called for every counted allocation: `break kido_test_counted_allocation` in gdb shows where it comes from.
extern "C" __attribute__((noinline)) void kido_test_counted_allocation(size_t size) {
  asm volatile("" ::"r"(size));
}

namespace alloc_count {
std::atomic<bool> active{false};
std::atomic<long> count{0};
constexpr int kRecorded = 256;
std::atomic<size_t> sizes[kRecorded];

inline void record(size_t size) {
  if (!active.load(std::memory_order_relaxed)) return;
  const long k = count.fetch_add(1, std::memory_order_relaxed);
  if (k < kRecorded) sizes[k].store(size, std::memory_order_relaxed);
  kido_test_counted_allocation(size);
}
}  // namespace alloc_count

// AddressSanitizer must own the allocation functions (its allocator adds the redzones and shadow state):
// with the replacements below glibc's heap and ASan's are mixed (a block of one is freed or reallocated by
// the other, from ASan's own initialisation on) and the process crashes at start-up. Under ASan nothing is
// replaced; ASan's allocator calls a malloc hook for every allocation it serves (malloc, calloc, realloc,
// the aligned ones, operator new), each once, as the replacements count them.
#if defined(__SANITIZE_ADDRESS__)
#define KIDO_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define KIDO_TEST_ASAN 1
#endif
#endif

#ifdef KIDO_TEST_ASAN
// From <sanitizer/allocator_interface.h>, which GCC does not install. Returns 0 if not installed.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                                         void (*free_hook)(const volatile void*));
namespace alloc_count {
void asanMallocHook(const volatile void*, size_t size) { record(size); }
void asanFreeHook(const volatile void*) {}  // required: ASan refuses a null free hook
const bool hook_installed = __sanitizer_install_malloc_and_free_hooks(asanMallocHook, asanFreeHook) != 0;
}  // namespace alloc_count
#else
extern "C" {
void* malloc(size_t size) noexcept {
  alloc_count::record(size);
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) noexcept {
  alloc_count::record(count * size);
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, size_t size) noexcept {
  alloc_count::record(size);
  return __libc_realloc(ptr, size);
}
void* memalign(size_t alignment, size_t size) noexcept {
  alloc_count::record(size);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) noexcept {
  alloc_count::record(size);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) noexcept {
  alloc_count::record(size);
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : ENOMEM;
}
void free(void* ptr) noexcept { __libc_free(ptr); }
}

// Global operator new/delete (counted once, through malloc above).
namespace {
void* newImpl(size_t size) {
  if (void* p = malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* newAlignedImpl(size_t size, std::align_val_t alignment) {
  if (void* p = aligned_alloc(static_cast<size_t>(alignment), size ? size : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace
void* operator new(size_t size) { return newImpl(size); }
void* operator new[](size_t size) { return newImpl(size); }
void* operator new(size_t size, const std::nothrow_t&) noexcept { return malloc(size ? size : 1); }
void* operator new[](size_t size, const std::nothrow_t&) noexcept { return malloc(size ? size : 1); }
void* operator new(size_t size, std::align_val_t alignment) { return newAlignedImpl(size, alignment); }
void* operator new[](size_t size, std::align_val_t alignment) { return newAlignedImpl(size, alignment); }
void operator delete(void* p) noexcept { free(p); }
void operator delete[](void* p) noexcept { free(p); }
void operator delete(void* p, size_t) noexcept { free(p); }
void operator delete[](void* p, size_t) noexcept { free(p); }
void operator delete(void* p, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { free(p); }
void operator delete(void* p, size_t, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, size_t, std::align_val_t) noexcept { free(p); }
#endif  // KIDO_TEST_ASAN

namespace {

using namespace kido_test;
using kido::Solver;
using kido::SolverOptions;
using kido::SolverResult;

struct Allocations {
  long count = 0;
  std::vector<size_t> sizes;
};

std::ostream& operator<<(std::ostream& os, const Allocations& a) {
  os << a.count << " allocation(s), sizes:";
  for (size_t s : a.sizes) os << " " << s;
  return os;
}

/// Runs fn with the counter on. fn must not call gtest assertions (they allocate).
template <class F>
Allocations countAllocations(F&& fn) {
  alloc_count::count = 0;
  alloc_count::active = true;
  fn();
  alloc_count::active = false;
  Allocations a;
  a.count = alloc_count::count;
  for (long k = 0; k < std::min<long>(a.count, alloc_count::kRecorded); ++k)
    a.sizes.push_back(alloc_count::sizes[k]);
  return a;
}

volatile void* g_sink;

TEST(Allocation, CounterSeesAllocations) {
#ifdef KIDO_TEST_ASAN
  // Without the hook every count would be 0 and the tests below would pass without counting anything.
  ASSERT_TRUE(alloc_count::hook_installed) << "ASan refused the malloc hook";
#endif
  EXPECT_GE(countAllocations([] { g_sink = malloc(24); }).count, 1);
  free(const_cast<void*>(g_sink));
  EXPECT_GE(countAllocations([] {
              int* p = new int(3);
              g_sink = p;
            }).count,
            1);
  delete static_cast<int*>(const_cast<void*>(g_sink));
  // Eigen's aligned allocator, called from this executable.
  Vector* v = nullptr;
  EXPECT_GE(countAllocations([&] { v = new Vector(Vector::Zero(100)); }).count, 2);
  delete v;
  // Allocations inside shared libraries (urdfdom, libpinocchio_parsers, libstdc++) are counted too.
  std::unique_ptr<kido::Robot> robot;
  EXPECT_GE(countAllocations([&] {
              robot = std::make_unique<kido::Robot>(kido::Robot::fromUrdfString(kContinuousChainUrdf));
            }).count,
            20);
  EXPECT_EQ(countAllocations([] {}).count, 0);
}

/// A problem with every kind of cost term, per-stage references and frame kinematics.
std::shared_ptr<kido::Problem> fullProblem(Rng& rng, int N) {
  ProblemSpec spec;
  spec.N = N;
  spec.T = 0.02 * N;
  spec.frame = pandaHand();
  spec.frame_costs = true;
  spec.per_stage_references = true;
  spec.acceleration_cost = true;
  return makeProblem(panda(), spec, rng);
}

TEST(Allocation, EvaluateAndComputeDirectionAllocateNothing) {
  for (int variant = 0; variant < 4; ++variant) {
    const int threads = 1 + variant % 2;
    const bool exact_hessian = variant >= 2;
    SCOPED_TRACE("threads = " + std::to_string(threads) + (exact_hessian ? ", exact Hessian" : ""));
    Rng rng(5);
    const auto problem = fullProblem(rng, 20);
    SolverOptions options;
    options.threads = threads;
    options.exact_hessian = exact_hessian;
    Solver solver(problem, options);
    kido::Solution guess = randomSolution(*panda(), 20, rng);
    for (auto& beta : guess.beta) beta *= 0.05;  // Q_ww positive definite with the exact Hessian too
    solver.setInitialGuess(guess);
    bool ok = false;
    double kkt = 0;
    if (threads == 1) {
      // The very first calls after construction: the constructor has sized every workspace.
      const Allocations first = countAllocations([&] {
        kkt = solver.evaluate();
        ok = solver.computeDirection();
      });
      EXPECT_TRUE(ok);
      EXPECT_EQ(first.count, 0) << first;
    } else {
      // libgomp creates its thread team on the first parallel region.
      solver.evaluate();
      solver.computeDirection();
    }
    const Allocations steady = countAllocations([&] {
      for (int k = 0; k < 5; ++k) {
        kkt = solver.evaluate();
        ok = solver.computeDirection();
      }
    });
    EXPECT_TRUE(ok);
    EXPECT_GT(kkt, 0);
    EXPECT_EQ(steady.count, 0) << steady;
  }
}

/// solve()'s allocations must be exactly the returned result's two buffers: the history (reserved with
/// min(max_iterations + 1, kReservedHistory) entries) and the reason string (longer than the small-string
/// buffer).
void expectOnlyResultAllocations(const Allocations& a, const SolverResult& r, const SolverOptions& o) {
  const long rows = std::min<long>(o.max_iterations + 1L, SolverResult::kReservedHistory);
  const size_t history_bytes = static_cast<size_t>(rows) * sizeof(kido::IterationStats);
  ASSERT_GT(r.reason.size(), 15u) << "the test assumes a heap-allocated reason string";
  EXPECT_EQ(a.count, 2) << a << " (history buffer: " << history_bytes << " bytes, reason: '" << r.reason
                        << "')";
  EXPECT_NE(std::find(a.sizes.begin(), a.sizes.end(), history_bytes), a.sizes.end()) << a;
  EXPECT_GE(r.history.capacity(), r.history.size());
}

TEST(Allocation, SolveAllocatesOnlyItsResult) {
  for (int variant = 0; variant < 6; ++variant) {
    const bool line_search = variant % 2 == 0;
    const int threads = 1 + (variant / 2) % 2;
    const bool exact_hessian = variant >= 4;
    {
      SCOPED_TRACE(std::string(line_search ? "line search" : "full steps") +
                   ", threads = " + std::to_string(threads) + (exact_hessian ? ", exact Hessian" : ""));
      Rng rng(6);
      const auto problem = fullProblem(rng, 20);
      SolverOptions options;
      options.line_search = line_search;
      options.threads = threads;
      options.exact_hessian = exact_hessian;
      options.max_iterations = 100;
      options.kkt_tolerance = 1e-6;
      Solver solver(problem, options);
      // Warm-up on another iterate (libgomp builds its thread team on the first parallel region).
      solver.solve();
      solver.initializeFromInitialState();
      SolverResult cold;
      const Allocations a = countAllocations([&] { cold = solver.solve(); });
      ASSERT_TRUE(cold.converged()) << cold.reason;
      ASSERT_GE(cold.iterations, 2);
      expectOnlyResultAllocations(a, cold, options);
      // Warm start: 0 iterations, the same two buffers.
      SolverResult warm;
      const Allocations b = countAllocations([&] { warm = solver.solve(); });
      ASSERT_TRUE(warm.converged());
      ASSERT_EQ(warm.iterations, 0);
      expectOnlyResultAllocations(b, warm, options);
    }
  }
}

// max_iterations is a limit: a huge one reserves kReservedHistory rows, not max_iterations + 1, and the solve
// still allocates only its result.
TEST(Allocation, HugeMaxIterationsReservesACappedHistory) {
  Rng rng(10);
  const auto problem = fullProblem(rng, 20);
  SolverOptions options;
  options.max_iterations = std::numeric_limits<int>::max();
  options.kkt_tolerance = 1e-6;
  Solver solver(problem, options);
  solver.solve();  // warm-up
  solver.initializeFromInitialState();
  SolverResult result;
  const Allocations a = countAllocations([&] { result = solver.solve(); });
  ASSERT_TRUE(result.converged()) << result.reason;
  expectOnlyResultAllocations(a, result, options);
  EXPECT_EQ(result.history.capacity(), static_cast<std::size_t>(SolverResult::kReservedHistory));
}

// With the exact Hessian, an iteration whose Q_ww is indefinite falls back to the Gauss-Newton direction
// (SolverOptions::exact_hessian). That fallback is part of a normal solve and must not allocate either.
TEST(Allocation, ExactHessianFallbackAllocatesNothing) {
  Rng rng(8);
  const auto problem = fullProblem(rng, 20);
  SolverOptions options;
  options.exact_hessian = true;
  options.max_iterations = 1;
  Solver solver(problem, options);
  kido::Solution guess = randomSolution(*panda(), 20, rng);
  for (auto& beta : guess.beta) beta *= 50.0;  // β^T ∇²ID dominates: Q_ww indefinite
  solver.setInitialGuess(guess);
  solver.evaluate();
  ASSERT_FALSE(solver.computeDirection()) << "the test needs an iterate where the exact Hessian fails";
  solver.solve();  // the same fallback once outside the counting window
  solver.setInitialGuess(guess);
  bool ok = true;
  const Allocations failing = countAllocations([&] {
    solver.evaluate();
    ok = solver.computeDirection();
  });
  EXPECT_FALSE(ok);
  EXPECT_EQ(failing.count, 0) << failing << " (failure reason: '" << solver.reason() << "')";
  SolverResult result;
  const Allocations a = countAllocations([&] { result = solver.solve(); });
  EXPECT_EQ(result.iterations, 1) << result.reason;  // the Gauss-Newton fallback took the step
  expectOnlyResultAllocations(a, result, options);
}

// A receding-horizon loop: each control period sets the measured state and runs one Newton iteration.
TEST(Allocation, MpcLoop) {
  Rng rng(7);
  const int N = 20;
  const auto problem = fullProblem(rng, N);
  const auto robot = panda();
  SolverOptions options;
  options.max_iterations = 1;
  options.line_search = false;
  Solver solver(problem, options);
  solver.solve();  // warm-up
  Vector q = problem->initialConfiguration(), v = problem->initialVelocity();
  const double dt = problem->timeStep();
  for (int period = 0; period < 10; ++period) {
    SCOPED_TRACE("period " + std::to_string(period));
    // The "plant" (outside the counting windows): apply u_0 for one step.
    const Vector a = robot->forwardDynamics(q, v, solver.solution().u[0]);
    q = integrate(*robot, q, dt * v);
    v += dt * a;
    SolverResult result;
    const Allocations step = countAllocations([&] {
      problem->setInitialState(q, v);
      result = solver.solve();
    });
    EXPECT_LE(result.iterations, 1);
    expectOnlyResultAllocations(step, result, options);
    bool ok = false;
    const Allocations linearise = countAllocations([&] {
      problem->setInitialState(q, v);
      solver.evaluate();
      ok = solver.computeDirection();
    });
    EXPECT_TRUE(ok);
    EXPECT_EQ(linearise.count, 0) << linearise;
  }
}

// kido::MPC after init(): update() (warm start by each option, schedule, setInitialState, Newton step,
// feedback gain) and control() allocate nothing, on ANYmal (contact path, friction cones, limits, a posture
// schedule, 1 and 2 threads) and on the Panda (fixed base, torque limits); the plant is outside the windows.
TEST(Allocation, MpcUpdateAndControlAllocateNothing) {
  using kido::WarmStart;
  const std::pair<int, WarmStart> cases[] = {
      {1, WarmStart::None}, {2, WarmStart::None}, {1, WarmStart::WholeStages}, {1, WarmStart::Interpolate}};
  for (const auto& [threads, warm_start] : cases) {
    SCOPED_TRACE("threads " + std::to_string(threads) + ", warm start " +
                 std::to_string(static_cast<int>(warm_start)));
    kido_test::LeggedSpec spec;
    spec.N = 20;
    spec.T = 1.0;
    spec.mpc = true;
    const auto problem =
        kido_test::makeLeggedProblem(kido_test::anymalStanding(), kido_test::anymalFootNames(),
                                     kido::ContactType::Point3D, spec, Vector::Zero(3));
    kido::MPCOptions options;
    options.threads = threads;
    options.warm_start = warm_start;
    kido::MPC mpc(problem, options);
    const Vector q_stand = problem->initialConfiguration();
    kido::ConfigurationSchedule schedule;
    schedule.add(problem->robot(), 0.0, q_stand);
    Vector q_forward = q_stand;
    q_forward[0] += 0.03;
    schedule.add(problem->robot(), 0.01, q_forward);
    mpc.setConfigurationSchedule(schedule);
    ASSERT_TRUE(mpc.init(0.0, q_stand, Vector::Zero(problem->robot().nv())).converged());
    Vector q = q_stand, v = Vector::Zero(problem->robot().nv()), u(problem->robot().nv());
    bool ok = true;
    for (int period = 1; period <= 25; ++period) {  // whole-stage shifts from period 20 on
      const double t = 0.0025 * period;
      // The "plant": move along the prediction with a small error (outside the window).
      const kido::Solution& s = mpc.solver().solution();
      q = integrate(problem->robot(), s.q[0],
                    0.0025 * s.v[0] + Vector::Constant(problem->robot().nv(), 1e-4));
      v = s.v[0] + 0.0025 * s.a[0];
      const Allocations a = countAllocations([&] {
        ok = ok && mpc.update(t, q, v).ok;
        mpc.control(t + 0.001, q, v, u);
      });
      EXPECT_EQ(a.count, 0) << a;
    }
    EXPECT_TRUE(ok);
  }
  Rng rng(11);
  const auto arm = fullProblem(rng, 20);
  arm->addRunningConstraint(std::make_shared<kido::TorqueLimits>(arm->robot()));
  kido::MPC mpc(arm);
  mpc.init(0.0, arm->initialConfiguration(), arm->initialVelocity());
  Vector u(arm->robot().nv());
  for (int period = 1; period <= 5; ++period) {
    const kido::Solution& s = mpc.solver().solution();
    const Vector q = s.q[1], v = s.v[1];
    const Allocations a = countAllocations([&] {
      mpc.update(0.01 * period, q, v);
      mpc.control(0.01 * period, q, v, u);
    });
    EXPECT_EQ(a.count, 0) << a;
  }
}

}  // namespace

// The interior point adds per-stage slack/dual workspaces, sized when the solver is built: its iterations
// must stay allocation-free too, with boxes on every variable and an affine inequality coupling u and q.
TEST(Allocation, InteriorPointIterationsAllocateNothing) {
  Rng rng(9);
  auto problem = fullProblem(rng, 20);
  const auto robot = panda();
  const int n = robot->nv();
  const Vector ones = Vector::Ones(n);
  problem->addRunningConstraint(std::make_shared<kido::TorqueLimits>(*robot, -87 * ones, 87 * ones));
  problem->addRunningConstraint(std::make_shared<kido::VelocityLimits>(*robot, -3 * ones, 3 * ones));
  problem->addRunningConstraint(std::make_shared<kido::AccelerationLimits>(*robot, -50 * ones, 50 * ones));
  problem->addTerminalConstraint(std::make_shared<kido::PositionLimits>(*robot));
  Matrix C = Matrix::Zero(1, 4 * n);
  C(0, 0) = C(0, 3 * n) = 0.01;  // q_0 and u_0: the general condensing (21) with L_zu != 0
  problem->addRunningConstraint(
      std::make_shared<kido::AffineInequality>(*robot, C, Vector::Constant(1, 5.0)));
  SolverOptions options;
  options.max_iterations = 200;
  options.kkt_tolerance = 1e-6;
  Solver solver(problem, options);
  const Allocations iteration = countAllocations([&] {
    for (int k = 0; k < 3; ++k) {
      solver.evaluate();
      ASSERT_TRUE(solver.computeDirection()) << solver.reason();
    }
  });
  EXPECT_EQ(iteration.count, 0) << iteration;
  using kido::BarrierUpdate;
  using kido::LineSearchMethod;
  for (const auto& [update, method] : {std::pair{BarrierUpdate::Monotone, LineSearchMethod::Filter},
                                       std::pair{BarrierUpdate::Adaptive, LineSearchMethod::Filter},
                                       std::pair{BarrierUpdate::Monotone, LineSearchMethod::Merit}}) {
    solver.options().barrier_update = update;  // adaptive: the probing's extra Riccati solve per iteration
    solver.options().line_search_method = method;
    solver.initializeFromInitialState();
    SolverResult r;
    const Allocations a = countAllocations([&] { r = solver.solve(); });
    ASSERT_TRUE(r.converged()) << toString(update) << ", " << toString(method) << ": " << r.reason
                               << " after " << r.iterations;
    EXPECT_GT(r.barrier, 0);
    expectOnlyResultAllocations(a, r, solver.options());
  }
}

// The restoration phase (entered on line-search failure or a stall; elastic rows, the proximity objective,
// the exact Hessian) and the infeasibility report use workspace sized with the stages: a solve that ends
// `infeasible` allocates only its result, the second time as the first.
TEST(Allocation, RestorationPhaseAllocatesNothing) {
  Solver solver(heldArmProblem(0.3));
  for (int run = 0; run < 2; ++run) {
    solver.initializeFromInitialState();
    SolverResult r;
    const Allocations a = countAllocations([&] { r = solver.solve(); });
    ASSERT_EQ(r.status, kido::SolverStatus::Infeasible) << r.reason;
    ASSERT_GE(r.restorations, 1);
    expectOnlyResultAllocations(a, r, solver.options());
  }
}

// The constrained Riccati recursion sizes every workspace (one LU per distinct stage KKT size) at
// construction.
TEST(Allocation, ConstrainedRiccatiAllocatesNothing) {
  for (int variant = 0; variant < 8; ++variant) {
    const bool zero_force_cost = variant % 2 == 1;  // the LU route on the stages with forces
    const bool always_lu = variant % 4 >= 2;
    const bool large = variant >= 4;  // a 40-DOF humanoid with 8 point contacts: the sizes Eigen must keep
                                      // its packing buffers on the stack for
    SCOPED_TRACE(std::string(zero_force_cost ? "zero force cost" : "SPD") + (always_lu ? ", always LU" : "") +
                 (large ? ", n = 40" : ", n = 18"));
    Rng rng(10);
    kido_test::LQSpec spec;
    spec.n = large ? 40 : 18;
    spec.nb = 6;
    spec.sizes = large ? kido_test::cycleSizes({{24, 30}, {12, 18}, {0, 0}, {0, 6}, {3, 9}}, 10)
                       : kido_test::cycleSizes({{12, 18}, {6, 12}, {0, 0}, {0, 6}, {3, 9}}, 20);
    spec.singular_force_cost = zero_force_cost;
    const kido_test::RandomLQ lq = kido_test::randomLQ(spec, rng);
    kido::ConstrainedRiccatiOptions options;
    if (always_lu) options.factorization = kido::StageFactorization::kkt_lu;
    kido::ConstrainedRiccati riccati = kido_test::makeSolver(lq, options);
    int failed = 0;
    const Allocations a = countAllocations([&] {
      for (int k = 0; k < 3; ++k) {
        failed += riccati.backward() != -1;
        riccati.forward(lq.x0);
      }
    });
    EXPECT_EQ(failed, 0);
    EXPECT_EQ(a.count, 0) << a;
    // A failing stage (NaN) is reported without allocating either.
    riccati.stage(7).h[0] = std::numeric_limits<double>::quiet_NaN();
    int failing = -1;
    const Allocations b = countAllocations([&] { failing = riccati.backward(); });
    EXPECT_EQ(failing, 7);
    EXPECT_EQ(b.count, 0) << b;
  }
}

// The floating-base iteration of the contact path (ANYmal, 4 point contacts, friction cones, joint limits):
// evaluate() + computeDirection() allocate nothing from the first call on, and solve() only its result.
TEST(Allocation, FloatingBaseIterationAllocatesNothing) {
  const auto problem = kido_test::makeLeggedProblem(kido_test::anymalStanding(), kido_test::anymalFootNames(),
                                                    kido::ContactType::Point3D, kido_test::LeggedSpec(),
                                                    Vector::Constant(3, 0.02));
  SolverOptions options;
  Solver solver(problem, options);
  bool ok = true;
  const Allocations first = countAllocations([&] {
    for (int k = 0; k < 3; ++k) {
      solver.evaluate();
      ok = ok && solver.computeDirection();
    }
  });
  EXPECT_TRUE(ok) << solver.reason();
  EXPECT_EQ(first.count, 0) << first;
  SolverResult r;
  const Allocations a = countAllocations([&] { r = solver.solve(); });
  ASSERT_TRUE(r.converged()) << r.reason << " after " << r.iterations;
  expectOnlyResultAllocations(a, r, options);
}
TEST(Allocation, ContactAlgorithmsAllocateNothing) {
  for (const auto& tc : kido_test::contactCases()) {
    const kido::Robot& robot = *tc.robot;
    const int n = robot.nv();
    kido::ContactSet contacts(robot, tc.contacts);
    const int nf = contacts.dimension();
    kido_test::Rng rng(31);
    const Vector q = kido_test::randomManifoldConfiguration(robot, rng);
    const Vector q1 = kido_test::randomManifoldConfiguration(robot, rng);
    const Vector v = kido_test::uniform(rng, n, -1, 1), a = kido_test::uniform(rng, n, -1, 1);
    const Vector f = kido_test::uniform(rng, nf, -50, 50);
    const kido::BaumgarteGains gains{100.0, 20.0};
    kido::RobotData data = robot.createData();
    Matrix dID = Matrix::Zero(n, 3 * n + nf), dr(nf, 3 * n), Jcom(3, n), d1(n, n), d0(n, n);
    Vector r(nf), dq(n), q_out(robot.nq());
    kido::Matrix6 b1, b0;
    double norm_error = 0;
    const auto iteration = [&] {
      kido::inverseDynamics(robot, data, contacts, q, v, a, f);
      kido::inverseDynamicsDerivatives(robot, data, contacts, q, v, a, f, dID);
      kido::contactResidual(robot, data, contacts, gains, q, v, a, r);
      kido::contactResidualDerivatives(robot, data, contacts, gains, q, v, a, r, dr);
      robot.subtract(q1, q, dq);
      robot.integrate(q, v, q_out);
      robot.subtractJacobians(q1, q, d1, d0);
      if (robot.hasFloatingBase()) {
        robot.subtractJacobiansBase(q1, q, b1, b0);
        robot.integrateJacobiansBase(q, v, b1, b0);
      }
      robot.centerOfMassJacobian(data, q, Jcom);
      norm_error += robot.quaternionNormError(q);
    };
    iteration();
    const Allocations counted = countAllocations([&] {
      for (int k = 0; k < 3; ++k) iteration();
    });
    EXPECT_EQ(counted.count, 0) << tc.label << ": " << counted;
    EXPECT_LT(norm_error, 1e-12);
  }
}
