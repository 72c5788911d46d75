#include "runsim/control/gait_schedule.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace runsim::control {

const char* to_string(GaitKind g) {
  switch (g) {
    case GaitKind::kRunning: return "running";
    case GaitKind::kHopping: return "hopping";
    case GaitKind::kWalking: return "walking";
    case GaitKind::kStanding: return "standing";
  }
  return "unknown";
}

bool GaitSchedule::add(const GaitSegment& s) {
  if (n >= kMaxGaitSegments) return false;
  segments[static_cast<std::size_t>(n++)] = s;
  return true;
}

int GaitSchedule::active(double t) const {
  int a = -1;
  for (int i = 0; i < n; ++i)
    if (segments[static_cast<std::size_t>(i)].t_s <= t + 1e-9) a = i;
  return a;
}

bool GaitSchedule::needs_walking() const {
  for (int i = 0; i < n; ++i) {
    const GaitKind g = segments[static_cast<std::size_t>(i)].gait;
    if (g == GaitKind::kWalking || g == GaitKind::kStanding) return true;
  }
  return false;
}

bool GaitSchedule::needs_running() const {
  if (n == 0) return true;
  for (int i = 0; i < n; ++i) {
    const GaitKind g = segments[static_cast<std::size_t>(i)].gait;
    if (g == GaitKind::kRunning || g == GaitKind::kHopping) return true;
  }
  return false;
}

void GaitSchedule::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("GaitSchedule: " + what); };
  if (n < 0 || n > kMaxGaitSegments)
    fail("between 0 and " + std::to_string(kMaxGaitSegments) + " segments, got " + std::to_string(n));
  if (!(std::isfinite(acc_mps2) && acc_mps2 >= 0.0)) fail("acc_mps2 must be finite and >= 0");
  if (n == 0) return;
  bool hop = false, other = false;
  for (int i = 0; i < n; ++i) {
    const GaitSegment& s = segments[static_cast<std::size_t>(i)];
    const std::string at = "segment " + std::to_string(i) + ": ";
    if (!std::isfinite(s.t_s)) fail(at + "t_s must be finite");
    if (i == 0 && std::abs(s.t_s) > 1e-12) fail(at + "the first segment must start at t_s = 0");
    if (i > 0 && !(s.t_s > segments[static_cast<std::size_t>(i - 1)].t_s))
      fail(at + "t_s must increase from segment to segment");
    if (!s.v_ref.allFinite() || s.v_ref.head<2>().norm() > 5.0) fail(at + "v_ref must be finite, at most 5 m/s");
    if (s.gait == GaitKind::kHopping) hop = true; else other = true;
    if (s.gait == GaitKind::kStanding) {
      if (i == 0) fail(at + "the run cannot start standing: start walking at zero speed");
      if (i != n - 1) fail(at + "standing ends the schedule (nothing may follow it)");
      if (s.v_ref.head<2>().norm() > 0.0) fail(at + "a standing segment has no speed");
    }
  }
  if (hop && other) fail("hopping cannot be mixed with other gaits (no hand-over to or from hopping)");
}

}  // namespace runsim::control
