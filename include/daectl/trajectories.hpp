#pragma once
/// \file
/// Every API header of `daectl/trajectories/`: reference paths and the reference generators built on them.
/// One include for users who want the whole part; each header also stands alone.
/// (tests/tools/check_umbrella_headers.cmake keeps this list complete.)

#include "daectl/trajectories/cartesian_path.hpp"
#include "daectl/trajectories/delta_joint_reference.hpp"
#include "daectl/trajectories/pkm_paths.hpp"
#include "daectl/trajectories/wall_trajectory.hpp"
