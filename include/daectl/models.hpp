#pragma once
/// \file
/// Every API header of `daectl/models/`: the built-in constrained models.
/// One include for users who want the whole part; each header also stands alone.
/// (tests/tools/check_umbrella_headers.cmake keeps this list complete.)

#include "daectl/models/cartesian_pendulum.hpp"
#include "daectl/models/delta_dynamics.hpp"
#include "daectl/models/delta_kinematics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/models/delta_robot_params.hpp"
#include "daectl/models/planar_arm.hpp"
#include "daectl/models/planar_surface.hpp"
#include "daectl/models/slider_crank.hpp"
#include "daectl/models/slider_pm3.hpp"
