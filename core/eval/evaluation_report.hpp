// Text and CSV renderings of an EvaluationReport (odometry_evaluation.hpp).
#pragma once

#include <string>

#include "core/eval/odometry_evaluation.hpp"

namespace threedro::core {

// Human-readable tables: one row per sequence in the paper's form `t / r` (t in %, r in
// deg/100 m), rows dropped by timestamp matching, the averages over sequences, per segment length
// (when per_length) and per route.
std::string FormatEvaluationTable(const EvaluationReport& report, bool per_length);

// `sequence,mode,t_err_percent,r_err_deg_per_100m,route`: one row per sequence and a final row
// `average` (route column `all`). Rotation in deg/100 m, the unit of metrics.csv, report.md and
// the paper tables (divide by 100 for the devkit's deg/m); full precision.
std::string EvaluationCsv(const EvaluationReport& report);

// `route,mode,num_sequences,t_err_percent,r_err_deg_per_100m`: one row per route and a final row
// `average` (unweighted mean over routes).
std::string RouteCsv(const EvaluationReport& report);

}  // namespace threedro::core
