#pragma once
/// \file
/// Every API header of `daectl/core/`: the model and controller concepts, references as inputs, types, status codes, validation, DenseLu, disturbance signals.
/// One include for users who want the whole part; each header also stands alone.
/// (tests/tools/check_umbrella_headers.cmake keeps this list complete.)

#include "daectl/core/adjugate3.hpp"
#include "daectl/core/bound_reference.hpp"
#include "daectl/core/constrained_model.hpp"
#include "daectl/core/controller.hpp"
#include "daectl/core/dense_lu.hpp"
#include "daectl/core/disturbance.hpp"
#include "daectl/core/reference.hpp"
#include "daectl/core/scalar.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"
