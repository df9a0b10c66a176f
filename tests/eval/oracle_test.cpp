// The evaluator must reproduce the official Boreas devkit's numbers for the oracle predictions in
// ../shared/oracle/kitti (read at run time) within max(1e-6 relative, 1e-6 absolute).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/eval/odometry_evaluation.hpp"
#include "tests/test_support.hpp"

namespace threedro::core {
namespace {

struct OracleRow {
  std::string name;
  int dim = 3;
  double t_err_percent = 0.0;
  double r_err_deg_per_m = 0.0;
};

std::vector<OracleRow> ReadExpected(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "case,dim,t_err_percent,r_err_deg_per_m");
  std::vector<OracleRow> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    OracleRow r;
    std::string f;
    std::getline(ss, r.name, ',');
    std::getline(ss, f, ',');
    r.dim = std::stoi(f);
    std::getline(ss, f, ',');
    r.t_err_percent = std::stod(f);
    std::getline(ss, f, ',');
    r.r_err_deg_per_m = std::stod(f);
    rows.push_back(r);
  }
  return rows;
}

double Deviation(double got, double want) {
  // Distance in units of the tolerance max(1e-6 |want|, 1e-6): < 1 passes.
  return std::abs(got - want) / std::max(1e-6 * std::abs(want), 1e-6);
}

TEST(KittiOracle, ReproducesTheDevkitOnEveryCase) {
  const std::filesystem::path oracle = testing::SharedDir() / "oracle" / "kitti";
  const std::filesystem::path gt_root = testing::SharedDir() / "data";
  THREEDRO_REQUIRE_SHARED(oracle / "expected.csv");
  THREEDRO_REQUIRE_SHARED(gt_root / "boreas-2021-09-02-11-42" / "applanix" / "radar_poses.csv");
  const std::vector<OracleRow> expected = ReadExpected(oracle / "expected.csv");
  ASSERT_EQ(expected.size(), 10u);
  double worst_t = 0.0, worst_r = 0.0;
  // The oracle pairs by index (its files have one row per ground-truth row): both pairings
  // reproduce it.
  for (const RowPairing pairing : {RowPairing::kTime, RowPairing::kIndex})
    for (const OracleRow& row : expected) {
      SCOPED_TRACE(row.name + " dim " + std::to_string(row.dim) + " pairing " + ToString(pairing));
      EvaluationRequest req;
      req.pred_dir = (oracle / row.name).string();
      req.gt_root = gt_root.string();
      req.options.mode = row.dim == 2 ? OdometryMode::kSE2 : OdometryMode::kSE3;
      req.options.kitti.step_size = 4;
      req.options.pairing = pairing;
      const EvaluationReport report = RunEvaluation(req);
      ASSERT_EQ(report.sequences.size(), 1u);
      const SequenceEvaluation& s = report.sequences[0];
      EXPECT_EQ(s.sequence, "boreas-2021-09-02-11-42");
      EXPECT_EQ(s.num_matched, 4134);
      EXPECT_EQ(s.pred_dropped.count, 0);
      EXPECT_EQ(s.gt_unmatched.count, 0);
      const double dt = Deviation(report.t_err_percent, row.t_err_percent);
      const double dr = Deviation(report.r_err_deg_per_m, row.r_err_deg_per_m);
      EXPECT_LT(dt, 1.0) << "t_err " << report.t_err_percent << " vs " << row.t_err_percent;
      EXPECT_LT(dr, 1.0) << "r_err " << report.r_err_deg_per_m << " vs " << row.r_err_deg_per_m;
      std::printf(
          "  %-5s %-10s dim %d  t %.12e (oracle %.12e, |d| %.1e)  r %.12e (oracle %.12e, |d| "
          "%.1e)\n",
          ToString(pairing).c_str(), row.name.c_str(), row.dim, report.t_err_percent,
          row.t_err_percent, std::abs(report.t_err_percent - row.t_err_percent),
          report.r_err_deg_per_m, row.r_err_deg_per_m,
          std::abs(report.r_err_deg_per_m - row.r_err_deg_per_m));
      worst_t = std::max(worst_t, dt);
      worst_r = std::max(worst_r, dr);
    }
  std::printf("  worst deviation in tolerance units: t %.2e, r %.2e\n", worst_t, worst_r);
}

TEST(KittiOracle, ModesAreNotInterchangeable) {
  // Guards against a test that passes whatever the mode: SE(2) and SE(3) differ on the drift cases.
  const std::filesystem::path oracle = testing::SharedDir() / "oracle" / "kitti";
  const std::filesystem::path gt_root = testing::SharedDir() / "data";
  THREEDRO_REQUIRE_SHARED(oracle / "pitchdrift");
  THREEDRO_REQUIRE_SHARED(gt_root / "boreas-2021-09-02-11-42");
  EvaluationRequest req;
  req.pred_dir = (oracle / "pitchdrift").string();
  req.gt_root = gt_root.string();
  req.options.mode = OdometryMode::kSE3;
  const double t3 = RunEvaluation(req).t_err_percent;
  req.options.mode = OdometryMode::kSE2;
  const double t2 = RunEvaluation(req).t_err_percent;
  EXPECT_GT(t3, 10 * t2);  // the vertical creep is invisible in SE(2)
}

}  // namespace
}  // namespace threedro::core
