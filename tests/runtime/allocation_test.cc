// Real-time safety of the controller runtime (cleggtune/runtime.h): after
// construction, a 40-s closed loop of every registered controller type
// (step, reference, and a reset half way) allocates nothing. This test
// program (cleggtune_runtime_tests) replaces the global operator new in all
// its forms and malloc/calloc/realloc/aligned_alloc/posix_memalign with
// counting versions; no other test program has them.
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/control/controller.h"
#include "cleggtune/runtime.h"

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);
}

namespace {

std::atomic<long> g_allocations{0};

void* Counted(void* p) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return p;
}

void* NewOrThrow(std::size_t n) {
  void* p = __libc_malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return Counted(p);
}

void* AlignedNewOrThrow(std::size_t n, std::align_val_t a) {
  void* p = __libc_memalign(static_cast<std::size_t>(a), n ? n : 1);
  if (!p) throw std::bad_alloc();
  return Counted(p);
}

}  // namespace

// (glibc declares these noexcept in C++.)
extern "C" {
void* malloc(size_t n) noexcept { return Counted(__libc_malloc(n)); }
void* calloc(size_t n, size_t size) noexcept { return Counted(__libc_calloc(n, size)); }
void* realloc(void* p, size_t n) noexcept { return Counted(__libc_realloc(p, n)); }
void free(void* p) noexcept { __libc_free(p); }
void* aligned_alloc(size_t a, size_t n) noexcept { return Counted(__libc_memalign(a, n)); }
void* memalign(size_t a, size_t n) noexcept { return Counted(__libc_memalign(a, n)); }
int posix_memalign(void** out, size_t a, size_t n) noexcept {
  void* p = __libc_memalign(a, n);
  if (!p) return ENOMEM;
  *out = Counted(p);
  return 0;
}
}

void* operator new(std::size_t n) { return NewOrThrow(n); }
void* operator new[](std::size_t n) { return NewOrThrow(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return Counted(__libc_malloc(n ? n : 1)); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return Counted(__libc_malloc(n ? n : 1)); }
void* operator new(std::size_t n, std::align_val_t a) { return AlignedNewOrThrow(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return AlignedNewOrThrow(n, a); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return Counted(__libc_memalign(static_cast<std::size_t>(a), n ? n : 1));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return Counted(__libc_memalign(static_cast<std::size_t>(a), n ? n : 1));
}
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { __libc_free(p); }

namespace cleggtune {
namespace {

long Allocations() { return g_allocations.load(std::memory_order_relaxed); }

// The test's own plant: a kinematic platform (the point a ahead of the wheel
// axis at (x, y), heading psi) following u, omega at once, and the joints
// integrating their rates; explicit Euler over each sample.
void Advance(const double command[5], double ts, double a, double q[6]) {
  const double u = command[0], omega = command[1];
  q[0] += ts * (u * std::cos(q[2]) - a * omega * std::sin(q[2]));
  q[1] += ts * (u * std::sin(q[2]) + a * omega * std::cos(q[2]));
  q[2] += ts * omega;
  for (int i = 0; i < 3; ++i) q[3 + i] += ts * command[2 + i];
}

struct LoopResult {
  long allocations = 0;
  int bad_steps = 0;
};

// 4000 samples at Ts = 0.01 s of `c` against the plant; a reset at 20 s
// (the integrals, the filter and the history start again).
LoopResult CountedLoop(cleggtune_controller* c, const double q0[6]) {
  double q[6];
  for (int i = 0; i < 6; ++i) q[i] = q0[i];
  const double ts = cleggtune_controller_sample_time(c);
  double h[3], v[3], command[5];
  LoopResult r;
  const long before = Allocations();
  for (int k = 0; k < 4000; ++k) {
    if (k == 2000) cleggtune_controller_reset(c);
    cleggtune_controller_reference(c, k * ts, h, v);
    if (cleggtune_controller_step(c, q, h, v, command) != 0) ++r.bad_steps;
    Advance(command, ts, 0.13, q);
  }
  // And the step on a measured error.
  const double e[3] = {1e-3, -2e-3, 5e-4};
  for (int k = 0; k < 100; ++k)
    if (cleggtune_controller_step_error(c, q, e, v, command) != 0) ++r.bad_steps;
  r.allocations = Allocations() - before;
  return r;
}

TEST(RuntimeAllocation, TheCountersSeeEveryKindOfAllocation) {
  const long before = Allocations();
  delete new int(1);
  delete[] new double[3];
  std::free(std::malloc(8));
  std::vector<double> v(10);
  std::string s(100, 'x');
  EXPECT_GE(Allocations() - before, 5) << "the replaced operator new / malloc are not the ones called";
}

TEST(RuntimeAllocation, StepResetAndReferenceAllocateNothingForEveryType) {
  const std::vector<std::string> types = ControllerTypeNames();
  ASSERT_GE(types.size(), 5u);
  for (const std::string& type : types) {
    SCOPED_TRACE(type);
    cleggtune_controller_params p;
    cleggtune_controller_params_init(&p);
    p.type = type.c_str();
    p.has_limits = 1;
    for (double& l : p.limits) l = 2.0;
    // h_ee(q0) of the default geometry: b + r with the arm's reach r = 2 l2 cos(pi/4); l1 + lm.
    p.reference_start[0] = 0.13 + 0.5 * std::cos(0.7853981633974483);
    p.reference_start[2] = 0.6;
    char error[256] = "";
    cleggtune_controller* c = cleggtune_controller_create(&p, error, sizeof error);
    ASSERT_NE(c, nullptr) << error;
    const double q0[6] = {0, 0, 0, 0, 0.7853981633974483, -1.5707963267948966};
    const LoopResult r = CountedLoop(c, q0);
    EXPECT_EQ(r.allocations, 0) << "allocations inside step / reset / reference";
    EXPECT_EQ(r.bad_steps, 0);
    cleggtune_controller_free(c);
  }
}

TEST(RuntimeAllocation, NonFiniteInputIsRefusedWithZerosAndNoAllocation) {
  cleggtune_controller_params p;
  cleggtune_controller_params_init(&p);
  char error[256] = "";
  cleggtune_controller* c = cleggtune_controller_create(&p, error, sizeof error);
  ASSERT_NE(c, nullptr) << error;
  const double q[6] = {0, 0, 0, 0, 0.78, -1.57};
  const double h[3] = {0.3, 0.0, 0.6};
  const double v[3] = {0.1, 0.0, 0.0};
  double command[5] = {1, 1, 1, 1, 1};
  const long before = Allocations();
  const double bad_q[6] = {0, std::nan(""), 0, 0, 0.78, -1.57};
  EXPECT_EQ(cleggtune_controller_step(c, bad_q, h, v, command), CLEGGTUNE_NON_FINITE_INPUT);
  for (double u : command) EXPECT_EQ(u, 0.0);
  const double bad_v[3] = {0.1, INFINITY, 0.0};
  command[0] = 1;
  EXPECT_EQ(cleggtune_controller_step(c, q, h, bad_v, command), CLEGGTUNE_NON_FINITE_INPUT);
  for (double u : command) EXPECT_EQ(u, 0.0);
  EXPECT_EQ(Allocations() - before, 0);
  // The refused samples did not advance the law: the next step is the first.
  double first[5], again[5];
  ASSERT_EQ(cleggtune_controller_step(c, q, h, v, first), 0);
  cleggtune_controller_reset(c);
  ASSERT_EQ(cleggtune_controller_step(c, q, h, v, again), 0);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(first[i], again[i]);
  cleggtune_controller_free(c);
}

}  // namespace
}  // namespace cleggtune
