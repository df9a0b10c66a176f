#include "core/eval/odometry_evaluation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/eval/evaluation_report.hpp"
#include "core/io/csv_io.hpp"
#include "core/lie.hpp"
#include "tests/eval/eval_test_util.hpp"
#include "tests/test_support.hpp"

namespace threedro::core {
namespace {

namespace fs = std::filesystem;

// Prediction whose every step is (1 + scale) too long (orientation exact).
std::vector<StampedPose> ScaledPrediction(const std::vector<GroundTruthPose>& gt, double scale) {
  std::vector<StampedPose> out;
  const Matrix4d T_enu_0 = gt.front().T_enu_sensor();
  for (const auto& g : gt) {
    Matrix4d T = g.T_enu_sensor();
    T.topRightCorner<3, 1>() =
        gt.front().p_enu_m + (1.0 + scale) * (g.p_enu_m - gt.front().p_enu_m);
    out.push_back({g.t_us, InverseSE3(T) * T_enu_0});
  }
  return out;
}

using testing::ReadText;

TEST(OdometryEvaluation, PerfectPredictionHasNoError) {
  const auto gt = testing::MakeGroundTruth(600);  // 1500 m
  EvaluationOptions opt;
  const SequenceEvaluation ev = EvaluateSequence(gt, testing::PerfectPrediction(gt), opt);
  EXPECT_EQ(ev.num_matched, 600);
  EXPECT_LT(ev.stats.t_err_percent, 1e-9);
  // arccos near 1 resolves angles only to ~1e-8 rad (the devkit's formula, kept on purpose).
  EXPECT_LT(ev.stats.r_err_deg_per_m, 1e-7);
  EXPECT_EQ(ev.stats.num_segments_per_length.size(), 8u);
  EXPECT_GT(ev.stats.num_segments_per_length.back(), 0);
}

TEST(OdometryEvaluation, ScaleErrorShowsUpInBothModes) {
  const auto gt = testing::MakeGroundTruth(600);
  const auto pred = ScaledPrediction(gt, 0.01);
  EvaluationOptions opt;
  const double t3 = EvaluateSequence(gt, pred, opt).stats.t_err_percent;
  opt.mode = OdometryMode::kSE2;
  const double t2 = EvaluateSequence(gt, pred, opt).stats.t_err_percent;
  // The error is 1 % of each segment's chord, a little shorter than its path on this curve.
  EXPECT_GT(t3, 0.9);
  EXPECT_LT(t3, 1.02);
  EXPECT_NEAR(t2, t3, 0.05);
}

TEST(OdometryEvaluation, MatchesRowsByTimeAndReportsDrops) {
  const auto gt = testing::MakeGroundTruth(700);
  auto pred = ScaledPrediction(gt, 0.02);
  // Prediction covers rows 50..649 only, misses row 300, and has 3 rows after the ground truth.
  std::vector<StampedPose> cut(pred.begin() + 50, pred.begin() + 650);
  cut.erase(cut.begin() + 250);
  for (int k = 1; k <= 3; ++k) cut.push_back({gt.back().t_us + k * 250000, Matrix4d::Identity()});
  EvaluationOptions opt;
  const SequenceEvaluation ev = EvaluateSequence(gt, cut, opt, "pred.txt", "gt.csv");
  EXPECT_EQ(ev.num_matched, 599);
  EXPECT_EQ(ev.pred_dropped.count, 3);
  EXPECT_EQ(ev.pred_dropped.after, 3);
  EXPECT_EQ(ev.pred_dropped.first_us, gt.back().t_us + 250000);
  EXPECT_EQ(ev.gt_unmatched.count, 101);
  EXPECT_EQ(ev.gt_unmatched.before, 50);
  EXPECT_EQ(ev.gt_unmatched.inside, 1);
  EXPECT_EQ(ev.gt_unmatched.after, 50);
  // Same as evaluating the matched rows directly.
  std::vector<GroundTruthPose> gt_sub;
  std::vector<StampedPose> pred_sub;
  for (int k = 50; k < 650; ++k) {
    if (k == 300) continue;
    gt_sub.push_back(gt[k]);
    pred_sub.push_back(pred[k]);
  }
  const SequenceEvaluation direct = EvaluateSequence(gt_sub, pred_sub, opt);
  EXPECT_EQ(direct.stats.t_err_percent, ev.stats.t_err_percent);
  EXPECT_EQ(direct.stats.num_segments, ev.stats.num_segments);
}

TEST(OdometryEvaluation, TooFewMatchesOrTooShortIsAnError) {
  const auto gt = testing::MakeGroundTruth(600);
  auto shifted = testing::PerfectPrediction(gt);
  for (auto& p : shifted) p.t_us += 1;
  EvaluationOptions opt;
  std::string msg = testing::ErrorOf([&] { EvaluateSequence(gt, shifted, opt, "run/seq.txt"); });
  EXPECT_NE(msg.find("run/seq.txt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("0 of 600"), std::string::npos) << msg;
  opt.match_tolerance_us = 1;  // within the tolerance they pair again
  EXPECT_LT(EvaluateSequence(gt, shifted, opt).stats.t_err_percent, 1e-9);

  const std::vector<GroundTruthPose> short_gt(gt.begin(), gt.begin() + 30);  // 72.5 m
  msg = testing::ErrorOf([&] {
    EvaluateSequence(short_gt, testing::PerfectPrediction(short_gt), {}, "run/short.txt");
  });
  EXPECT_NE(msg.find("run/short.txt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no evaluation segment fits"), std::string::npos) << msg;
}

TEST(OdometryEvaluation, AveragesOverSequencesAndRoutesAreUnweighted) {
  auto seq = [](const std::string& name, double t, double r, std::vector<double> t_len) {
    SequenceEvaluation s;
    s.sequence = s.gt_sequence = name;
    s.stats.t_err_percent = t;
    s.stats.r_err_deg_per_m = r;
    s.stats.lengths_m = {100, 200};
    s.stats.t_err_percent_per_length = t_len;
    s.stats.r_err_deg_per_m_per_length = {0.0, 0.0};
    return s;
  };
  RouteTable routes;
  routes.route_of_sequence = {{"a1", "alpha"}, {"a2", "alpha"}, {"b1", "beta"}};
  routes.routes = {"beta", "alpha"};
  EvaluationOptions opt;
  opt.kitti.lengths_m = {100, 200};
  const EvaluationReport rep =
      AggregateEvaluations({seq("a1", 1.0, 0.01, {1.0, NAN}), seq("a2", 2.0, 0.02, {2.0, 4.0}),
                            seq("b1", 6.0, 0.06, {3.0, 8.0}), seq("zz", 3.0, 0.03, {4.0, 6.0})},
                           routes, opt);
  EXPECT_DOUBLE_EQ(rep.t_err_percent, 3.0);
  EXPECT_DOUBLE_EQ(rep.r_err_deg_per_m, 0.03);
  EXPECT_DOUBLE_EQ(rep.t_err_percent_per_length[0], 2.5);
  EXPECT_DOUBLE_EQ(rep.t_err_percent_per_length[1], 6.0);  // NaN (no 200 m segment) skipped
  ASSERT_EQ(rep.routes.size(), 3u);
  EXPECT_EQ(rep.routes[0].route, "beta");  // table order, unknown last
  EXPECT_EQ(rep.routes[1].route, "alpha");
  EXPECT_EQ(rep.routes[2].route, "unknown");
  EXPECT_EQ(rep.routes[1].num_sequences, 2);
  EXPECT_DOUBLE_EQ(rep.routes[1].t_err_percent, 1.5);
  EXPECT_DOUBLE_EQ(rep.route_mean_t_err_percent, (6.0 + 1.5 + 3.0) / 3.0);
  EXPECT_EQ(rep.sequences[3].route, "unknown");
}

TEST(OdometryEvaluation, GroundTruthNameDropsTheDevkitSuffix) {
  EXPECT_EQ(GroundTruthSequenceName("boreas-2021-10-15-12-35_kstrongest_3"),
            "boreas-2021-10-15-12-35");
  EXPECT_EQ(GroundTruthSequenceName("boreas-2021-10-15-12-35"), "boreas-2021-10-15-12-35");
}

// A small data set on disk: two sequences, a route table.
class EvaluationOnDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    gt_a_ = testing::MakeGroundTruth(500, 10.0, 0.02, 1600000000000000);
    gt_b_ = testing::MakeGroundTruth(450, 12.0, -0.03, 1700000000000000);
    root_ = dir_.path() / "root";
    pred_ = dir_.path() / "pred";
    WritePosesCsv((root_ / "seq-a" / "applanix" / "radar_poses.csv").string(), gt_a_);
    WritePosesCsv((root_ / "seq-b" / "applanix" / "radar_poses.csv").string(), gt_b_);
    WriteOdometryTxt((pred_ / "seq-a.txt").string(), ScaledPrediction(gt_a_, 0.01));
    WriteOdometryTxt((pred_ / "seq-b_variant.txt").string(), ScaledPrediction(gt_b_, 0.03));
    routes_ = dir_.path() / "routes.csv";
    std::ofstream(routes_) << "sequence,route\nseq-b,hills\nseq-a,town\n";
  }
  EvaluationRequest Request(OdometryMode mode) const {
    EvaluationRequest r;
    r.pred_dir = pred_.string();
    r.gt_root = root_.string();
    r.routes_file = routes_.string();
    r.options.mode = mode;
    return r;
  }
  testing::TempDir dir_;
  fs::path root_, pred_, routes_;
  std::vector<GroundTruthPose> gt_a_, gt_b_;
};

TEST_F(EvaluationOnDisk, EvaluatesEveryPredictionFile) {
  const EvaluationReport rep = RunEvaluation(Request(OdometryMode::kSE2));
  ASSERT_EQ(rep.sequences.size(), 2u);
  EXPECT_EQ(rep.sequences[0].sequence, "seq-a");
  EXPECT_EQ(rep.sequences[1].sequence, "seq-b_variant");
  EXPECT_EQ(rep.sequences[1].gt_sequence, "seq-b");
  EXPECT_EQ(rep.sequences[0].route, "town");
  EXPECT_EQ(rep.sequences[1].route, "hills");
  // Equal to the in-memory evaluation of the same data (the files round-trip to 1e-9 or so).
  EvaluationOptions opt;
  opt.mode = OdometryMode::kSE2;
  const double t_a =
      EvaluateSequence(gt_a_, ScaledPrediction(gt_a_, 0.01), opt).stats.t_err_percent;
  EXPECT_NEAR(rep.sequences[0].stats.t_err_percent, t_a, 1e-9);
  EXPECT_NEAR(rep.t_err_percent,
              0.5 * (rep.sequences[0].stats.t_err_percent + rep.sequences[1].stats.t_err_percent),
              1e-15);
  EXPECT_GT(rep.sequences[1].stats.t_err_percent, 2.5 * rep.sequences[0].stats.t_err_percent);

  const std::string csv = EvaluationCsv(rep);
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "sequence,mode,t_err_percent,r_err_deg_per_100m,route");
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("seq-a,se2,", 0), 0u) << line;
  EXPECT_EQ(line.substr(line.size() - 5), ",town");
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("seq-b_variant,se2,", 0), 0u) << line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("average,se2,", 0), 0u) << line;
  // Full precision: the CSV value parses back to the report's number.
  const size_t t_end = line.find(',', 12);
  const double t_avg = std::stod(line.substr(12, t_end - 12));
  EXPECT_NEAR(t_avg, rep.t_err_percent, 1e-12 * rep.t_err_percent);
  // Rotation in deg/100 m, as metrics.csv and report.md.
  ASSERT_GT(rep.r_err_deg_per_m, 0.0);
  const double r_avg = std::stod(line.substr(t_end + 1, line.find(',', t_end + 1) - t_end - 1));
  EXPECT_NEAR(r_avg, rep.r_err_deg_per_m * 100.0, 1e-12 * r_avg);
  EXPECT_FALSE(std::getline(lines, line));

  const std::string table = FormatEvaluationTable(rep, true);
  EXPECT_NE(table.find("seq-b_variant"), std::string::npos);
  EXPECT_NE(table.find("800 m"), std::string::npos);
  EXPECT_NE(table.find("hills"), std::string::npos);
  const std::string route_csv = RouteCsv(rep);
  EXPECT_EQ(
      route_csv.rfind("route,mode,num_sequences,t_err_percent,r_err_deg_per_100m\nhills,se2,1,", 0),
      0u)
      << route_csv;
}

TEST_F(EvaluationOnDisk, ErrorsNameTheFile) {
  EvaluationRequest r = Request(OdometryMode::kSE3);
  r.sequences = {"seq-a", "seq-c"};
  std::string msg = testing::ErrorOf([&] { RunEvaluation(r); });
  EXPECT_NE(msg.find((pred_ / "seq-c.txt").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing prediction"), std::string::npos) << msg;

  fs::remove(root_ / "seq-b" / "applanix" / "radar_poses.csv");
  msg = testing::ErrorOf([&] { RunEvaluation(Request(OdometryMode::kSE3)); });
  EXPECT_NE(msg.find((root_ / "seq-b" / "applanix" / "radar_poses.csv").string()),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("no ground truth"), std::string::npos) << msg;

  std::ofstream(pred_ / "seq-a.txt", std::ios::app) << "123 not a pose\n";
  r.sequences = {"seq-a"};
  msg = testing::ErrorOf([&] { RunEvaluation(r); });
  EXPECT_NE(msg.find((pred_ / "seq-a.txt").string()), std::string::npos) << msg;

  r.pred_dir = (dir_.path() / "nothing").string();
  EXPECT_THROW(RunEvaluation(r), DataError);
  fs::create_directories(dir_.path() / "empty");
  r.pred_dir = (dir_.path() / "empty").string();
  r.sequences.clear();
  msg = testing::ErrorOf([&] { RunEvaluation(r); });
  EXPECT_NE(msg.find("no <sequence>.txt"), std::string::npos) << msg;
}

TEST_F(EvaluationOnDisk, CommandLineWritesTheCsv) {
  // End to end through the binary when it has been built (ctest builds everything).
  const fs::path bin = fs::path(THREEDRO_BINARY_DIR) / "bin" / "threedro";
  if (!fs::exists(bin)) GTEST_SKIP() << "threedro binary not built at " << bin;
  const fs::path csv = dir_.path() / "out" / "result.csv";
  const fs::path log = dir_.path() / "log.txt";
  const std::string cmd = bin.string() + " evaluate --pred=" + pred_.string() +
                          " --gt=" + root_.string() + " --mode=se3 --routes=" + routes_.string() +
                          " --csv=" + csv.string() + " > " + log.string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadText(log);
  const EvaluationReport rep = RunEvaluation(Request(OdometryMode::kSE3));
  EXPECT_EQ(ReadText(csv), EvaluationCsv(rep));
  EXPECT_NE(ReadText(log).find("seq-b_variant"), std::string::npos);
  // A bad mode fails with exit code 2 and writes nothing.
  const fs::path csv2 = dir_.path() / "bad.csv";
  const std::string bad = bin.string() + " evaluate --pred=" + pred_.string() +
                          " --gt=" + root_.string() + " --mode=se9 --csv=" + csv2.string() + " > " +
                          log.string() + " 2>&1";
  const int rc = std::system(bad.c_str());
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 2) << rc;
  EXPECT_FALSE(fs::exists(csv2));
  EXPECT_NE(ReadText(log).find("se9"), std::string::npos);
}

}  // namespace
}  // namespace threedro::core
