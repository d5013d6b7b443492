#pragma once
/// \file
/// The header-only library `daectl::daectl` in one include: every part but `sim/` (which needs
/// SUNDIALS; include `daectl/sim.hpp` and link `daectl::sim` for the simulator).

#include "daectl/core.hpp"
#include "daectl/version.hpp"
#include "daectl/models.hpp"
#include "daectl/trajectories.hpp"
#include "daectl/approximation.hpp"
#include "daectl/analysis.hpp"
#include "daectl/controllers.hpp"
#include "daectl/io.hpp"
