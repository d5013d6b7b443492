#pragma once
/// \file
/// Every API header of `daectl/io/`: CSV output: the writer (complete or left as .partial), the per-sample schema and the metrics table.
/// One include for users who want the whole part; each header also stands alone.
/// (tests/tools/check_umbrella_headers.cmake keeps this list complete.)

#include "daectl/io/csv_writer.hpp"
#include "daectl/io/metrics_table.hpp"
#include "daectl/io/sample_schema.hpp"
