// An MPC sample allocates nothing in its steady state (docs/benchmarks.md, "MPC"): malloc is
// counted while Controller::Update runs on the measurements of the quadruple tank's Fig. 4.6
// loop (mode 4, 160 rows) and the helicopter's step sequences (mode 0), replayed twice into one
// controller. The first pass sizes the work storage (the largest working set, the two factors
// ActiveSetQp hands out in turn); in the second, rows enter and leave the working set and no
// sample allocates.
//
// malloc itself is replaced (forwarding to glibc's __libc_malloc), so that Eigen's storage and
// operator new are both seen. A sanitizer brings its own malloc: there the tests are skipped.

#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <string>
#include <vector>

#include "mpc/config.h"
#include "mpc/controller.h"
#include "mpc/sim.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define GRADEFLOW_OWN_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define GRADEFLOW_OWN_MALLOC 0
#endif
#endif
#ifndef GRADEFLOW_OWN_MALLOC
#define GRADEFLOW_OWN_MALLOC 1
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

#if GRADEFLOW_OWN_MALLOC
extern "C" {
void* __libc_malloc(std::size_t n);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t n);
void* malloc(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return __libc_realloc(p, n);
}
}
#endif

namespace gradeflow::mpc {
namespace {

struct Replay {
  MpcConfig cfg;
  std::vector<Eigen::VectorXd> meas, r;
};

Replay MakeReplay(const std::string& controller, const std::string& scenario) {
  Replay rp{LoadMpcConfig(std::string(GRADEFLOW_SOURCE_DIR) + controller), {}, {}};
  const MpcSimResult res = SimulateMpc(rp.cfg, LoadMpcScenario(std::string(GRADEFLOW_SOURCE_DIR) + scenario), nullptr);
  const bool state = rp.cfg.spec.mode == ControlMode::kStateFeedback;
  for (const auto& s : res.samples) {
    rp.meas.push_back(state ? Eigen::VectorXd(s.x - rp.cfg.spec.model.x0) : Eigen::VectorXd(s.y - rp.cfg.y_op));
    rp.r.push_back(s.r - rp.cfg.z_op);
  }
  return rp;
}

struct Counts {
  long first_pass{0}, second_pass{0};
  int changed_sets{0};  ///< samples of the second pass whose working set differs from the last one's
};

/// The replay twice through one controller (Reset between): the first pass gives the work
/// storage the sizes the scenario needs (the working set's largest size, both factors); in the
/// second, no sample may allocate.
Counts CountAllocations(const Replay& rp) {
  Controller c = Controller::Make(rp.cfg.spec);
  Counts n;
  std::vector<int> previous;
  previous.reserve(1000);
  for (int pass = 0; pass < 2; ++pass) {
    c.Reset();
    for (std::size_t k = 0; k < rp.meas.size(); ++k) {
      g_allocations = 0;
      g_counting = true;
      const ControlStep& st = c.Update(rp.meas[k], rp.r[k]);
      g_counting = false;
      EXPECT_EQ(st.fallback, ControlStep::Fallback::kNone) << "sample " << k << ": " << st.message;
      if (pass == 0) {
        n.first_pass += g_allocations;
      } else {
        n.second_pass += g_allocations;
        EXPECT_EQ(g_allocations.load(), 0) << "sample " << k << " of the second pass allocated (working set of "
                                           << st.active.size() << " rows)";
        if (st.active != previous) ++n.changed_sets;
      }
      previous = st.active;
    }
  }
  return n;
}

TEST(SampleAllocation, CounterSeesEigenAndNew) {
  if (!GRADEFLOW_OWN_MALLOC) GTEST_SKIP() << "a sanitizer's malloc is in place";
  g_allocations = 0;
  g_counting = true;
  auto* v = new std::vector<double>(100);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(100);
  g_counting = false;
  delete v;
  EXPECT_EQ(g_allocations.load(), 3);  // the vector object, its buffer and x's storage
  EXPECT_EQ(x.size(), 100);
}

TEST(SampleAllocation, QuadTankSampleDoesNotAllocate) {
  if (!GRADEFLOW_OWN_MALLOC) GTEST_SKIP() << "a sanitizer's malloc is in place";
  const Replay rp = MakeReplay("/examples/mpc/quadtank-mpc.json", "/examples/mpc/quadtank-scenario.json");
  ASSERT_GT(rp.meas.size(), 300u);
  const Counts n = CountAllocations(rp);
  EXPECT_GT(n.changed_sets, 10) << "the scenario should make rows enter and leave";
  EXPECT_EQ(n.second_pass, 0);
  EXPECT_GT(n.first_pass, 0) << "the first samples size the work storage";
}

TEST(SampleAllocation, HelicopterSampleDoesNotAllocate) {
  if (!GRADEFLOW_OWN_MALLOC) GTEST_SKIP() << "a sanitizer's malloc is in place";
  const Replay rp = MakeReplay("/examples/mpc/helicopter-mpc.json", "/examples/mpc/helicopter-scenario.json");
  ASSERT_GT(rp.meas.size(), 300u);
  const Counts n = CountAllocations(rp);
  EXPECT_GT(n.changed_sets, 10) << "the scenario should make rows enter and leave";
  EXPECT_EQ(n.second_pass, 0);
}

}  // namespace
}  // namespace gradeflow::mpc
