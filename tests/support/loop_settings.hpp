#pragma once
/// \file
/// The loop settings of the small closed-loop tests on tests/models/point_on_circle.hpp
/// (tests/sim/test_closed_loop.cpp, tests/sim/test_reference_input.cpp): 2 s at Ts = 10 ms,
/// rtol = 1e-8 and the trajectory recorded (201 rows), in the given controller mode. Tests of
/// other models choose their own settings (their duration, Ts and tolerance are the test's point).

#include "daectl/sim/closed_loop.hpp"

namespace daectl::testing {

inline daectl::sim::LoopSettings settings_for(daectl::sim::ControllerMode mode) {
  daectl::sim::LoopSettings s;
  s.duration = 2.0;
  s.sample_period = 1e-2;
  s.mode = mode;
  s.ida.relative_tolerance = 1e-8;
  s.record_trajectory = true;
  return s;
}

}  // namespace daectl::testing
