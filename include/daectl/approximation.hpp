#pragma once
/// \file
/// Every API header of `daectl/approximation/`: function approximation: the Gaussian RBF network, its training and its text format.
/// One include for users who want the whole part; each header also stands alone.
/// (tests/tools/check_umbrella_headers.cmake keeps this list complete.)

#include "daectl/approximation/rbf_network.hpp"
#include "daectl/approximation/rbf_text_format.hpp"
#include "daectl/approximation/rbf_training.hpp"
