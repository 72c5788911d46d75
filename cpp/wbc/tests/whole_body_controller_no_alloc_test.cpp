/// \file whole_body_controller_no_alloc_test.cpp
/// Real-time contract: WholeBodyController::update() performs no heap allocation.
///
/// Two independent guards: Eigen's runtime check (this target compiles the controller's source
/// with EIGEN_RUNTIME_NO_MALLOC and eigen_assert enabled, so any Eigen allocation in it aborts)
/// and a counting interposer of malloc/calloc/realloc (glibc lets the executable override them),
/// which also sees allocations inside the QP library and the standard library.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>

#include "runsim/wbc/whole_body_controller.hpp"
#include "wbc_test_problem.hpp"

#include "runsim/testing/counting_malloc.hpp"

using runsim::testing::g_allocs;
using runsim::testing::g_counting;

namespace runsim::wbc {
namespace {

void check_update_does_not_allocate(const WbcSettings& settings, bool tree = false) {
  WbcModel model = test::kangaroo_like_model();
  if (tree) model.dof_parent = test::kangaroo_dof_parent();  // M's tree pattern (the MuJoCo plant's case)
  WholeBodyController c(model, settings);
  // set-up may allocate; the same data objects are reused in the loop
  test::TickData t = test::random_tick(11);
  if (tree) t.M = test::tree_mass_matrix(11, model.dof_parent);
  test::TickData nan_tick = t;
  nan_tick.h(0) = std::numeric_limits<double>::quiet_NaN();
  const Mat3 I = Mat3::Identity();
  c.set_torso_reference(I, Vec3::Zero(), Vec3::Zero());
  c.set_foot_reference(Foot::kRight, Vec3(0.0, -0.1, 0.05), Vec3::Zero(), Vec3::Zero(), I, 0.5);
  ASSERT_EQ(t.run(c), WbcStatus::kOk);  // first solve outside the guard (warm-up)

  int ok = 0, fallback = 0;
  g_allocs = 0;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int tick = 0; tick < 200; ++tick) {
    // swing the right foot for a while (ramps, bounds, blended tasks), then touch down
    if (tick == 20) c.set_foot_mode(Foot::kRight, FootMode::kSwing);
    if (tick == 120) c.set_foot_mode(Foot::kRight, FootMode::kStance);
    c.set_com_acceleration(Vec3(0.0, 0.0, 0.01 * tick));
    c.set_com_position(Vec3(0.001 * tick, 0.0, 0.9));
    const WbcStatus st = (tick % 50 == 49) ? nan_tick.run(c) : t.run(c);
    if (st == WbcStatus::kOk) ++ok; else ++fallback;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0) << "heap allocations inside update()";
  EXPECT_EQ(fallback, 4);  // the NaN ticks took the fallback path, also without allocating
  EXPECT_EQ(ok, 196);
}

TEST(WholeBodyControllerNoAlloc, UpdateDoesNotAllocate) { check_update_does_not_allocate(WbcSettings()); }

TEST(WholeBodyControllerNoAlloc, UpdateWithTreeSparseMassMatrixDoesNotAllocate) {
  check_update_does_not_allocate(WbcSettings(), true);
}

TEST(WholeBodyControllerNoAlloc, UpdateWithYawMomentumTaskDoesNotAllocate) {
  WbcSettings s;
  s.w_yaw_momentum = 1000.0;  // the vertical angular-momentum task's terms (yaw_momentum_task.cpp)
  check_update_does_not_allocate(s);
}

}  // namespace
}  // namespace runsim::wbc
