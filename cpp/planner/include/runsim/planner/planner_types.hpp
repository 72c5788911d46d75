/// \file planner_types.hpp
/// Compile-time capacities of the planner's fixed-size workspace (shared by all planner headers).
#pragma once

#include "runsim/common/fwd.hpp"

namespace runsim::planner {

/// Largest number of preview phases n supported by the fixed-size workspace.
inline constexpr int kMaxPreview = 10;
/// Largest number of force-focus sample points n_f.
inline constexpr int kMaxFocusSamples = 64;

}  // namespace runsim::planner
