// Pairing by index (`evaluate --pairing index`), as the devkit's eval_odom pairs rows, and its
// ground truth for SE(3): lidar_poses.csv in the applanix frame, cropped to camera_poses.csv.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "core/error.hpp"
#include "core/eval/evaluation_report.hpp"
#include "core/eval/odometry_evaluation.hpp"
#include "core/io/csv_io.hpp"
#include "core/lie.hpp"
#include "tests/eval/eval_test_util.hpp"
#include "tests/test_support.hpp"

namespace threedro::core {
namespace {

namespace fs = std::filesystem;

// Each step 1 % too long: a non-zero error that depends on which rows pair.
std::vector<StampedPose> Scaled(const std::vector<GroundTruthPose>& gt) {
  std::vector<StampedPose> out;
  const Matrix4d T_enu_0 = gt.front().T_enu_sensor();
  for (const auto& g : gt) {
    Matrix4d T = g.T_enu_sensor();
    T.topRightCorner<3, 1>() = gt.front().p_enu_m + 1.01 * (g.p_enu_m - gt.front().p_enu_m);
    out.push_back({g.t_us, InverseSE3(T) * T_enu_0});
  }
  return out;
}

EvaluationOptions Options(OdometryMode mode, RowPairing pairing) {
  EvaluationOptions o;
  o.mode = mode;
  o.pairing = pairing;
  return o;
}

TEST(IndexPairing, EqualsTimePairingWhenEveryRowIsThere) {
  const auto gt = testing::MakeGroundTruth(500);  // 1250 m
  const auto pred = Scaled(gt);
  for (const auto mode : {OdometryMode::kSE3, OdometryMode::kSE2}) {
    const auto by_time = EvaluateSequence(gt, pred, Options(mode, RowPairing::kTime));
    const auto by_index = EvaluateSequence(gt, pred, Options(mode, RowPairing::kIndex));
    EXPECT_GT(by_time.stats.t_err_percent, 0.5);
    EXPECT_EQ(by_index.stats.t_err_percent, by_time.stats.t_err_percent);
    EXPECT_EQ(by_index.stats.r_err_deg_per_m, by_time.stats.r_err_deg_per_m);
    EXPECT_EQ(by_index.num_matched, 500);
    EXPECT_EQ(by_index.index_pairs_off_in_time, 0);
  }
}

// One row missing in the middle: by time the metric skips it; by index every later row is
// compared with the ground truth of the next scan, and the devkit's number is different (here it
// still has one: no segment reaches the last row, so it does not stop).
TEST(IndexPairing, AMissingRowMisalignsEveryLaterPairAndIsReported) {
  const auto gt = testing::MakeGroundTruth(500);
  auto pred = Scaled(gt);
  pred.erase(pred.begin() + 200);
  const auto opt = Options(OdometryMode::kSE2, RowPairing::kIndex);
  const auto by_index = EvaluateSequence(gt, pred, opt);
  EXPECT_EQ(by_index.num_matched, 499);
  EXPECT_EQ(by_index.index_pairs_off_in_time, 299);
  EXPECT_EQ(by_index.first_off_row, 200);
  EXPECT_EQ(by_index.first_off_pred_us, gt[201].t_us);
  EXPECT_EQ(by_index.first_off_gt_us, gt[200].t_us);
  EXPECT_EQ(by_index.gt_unmatched.count, 1);
  EXPECT_EQ(by_index.gt_unmatched.after, 1);
  const auto by_time = EvaluateSequence(gt, pred, Options(OdometryMode::kSE2, RowPairing::kTime));
  EXPECT_EQ(by_time.gt_unmatched.inside, 1);
  EXPECT_GT(std::abs(by_index.stats.t_err_percent - by_time.stats.t_err_percent), 0.05)
      << by_index.stats.t_err_percent << " vs " << by_time.stats.t_err_percent;
  EvaluationReport rep;
  rep.pairing = RowPairing::kIndex;
  rep.sequences = {by_index};
  const std::string table = FormatEvaluationTable(rep, false);
  EXPECT_NE(table.find("rows paired by index, as the devkit"), std::string::npos) << table;
  EXPECT_NE(table.find("index pairs off in time: 299 (first: row 200"), std::string::npos) << table;
}

// Where the devkit fails (a segment ends at a row the short prediction lacks: its IndexError),
// this is an error naming the file, the row counts and the segment.
TEST(IndexPairing, AShortPredictionFailsWhereTheDevkitFails) {
  const auto gt = testing::MakeGroundTruth(500);
  auto pred = Scaled(gt);
  pred.resize(450);
  const std::string msg = testing::ErrorOf([&] {
    EvaluateSequence(RadarGroundTruth(gt, "gt.csv"), pred,
                     Options(OdometryMode::kSE2, RowPairing::kIndex), "pred.txt");
  });
  EXPECT_NE(msg.find("pred.txt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("450 prediction rows pair with the 500 ground-truth rows of gt.csv"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("IndexError"), std::string::npos) << msg;
  // By time the same prediction is fine (the path it covers is long enough).
  EXPECT_NO_THROW(EvaluateSequence(gt, pred, Options(OdometryMode::kSE2, RowPairing::kTime)));
}

// A longer prediction is cut to the ground truth's rows [0, n) (radar crop): extra rows at the
// end are harmless, extra rows at the start shift every pair.
TEST(IndexPairing, ALongerPredictionIsCroppedLikeTheDevkit) {
  const auto gt = testing::MakeGroundTruth(500);
  const auto full = testing::MakeGroundTruth(510);
  const auto opt = Options(OdometryMode::kSE3, RowPairing::kIndex);
  const auto ref = EvaluateSequence(gt, Scaled(gt), opt);
  const auto tail = EvaluateSequence(gt, Scaled(full), opt);
  EXPECT_EQ(tail.pred_dropped.count, 10);
  EXPECT_EQ(tail.pred_dropped.after, 10);
  EXPECT_EQ(tail.index_pairs_off_in_time, 0);
  EXPECT_NEAR(tail.stats.t_err_percent, ref.stats.t_err_percent, 1e-9);
  // Ten rows before the ground truth's first: all 500 pairs are ten scans apart.
  auto early = testing::MakeGroundTruth(510, 10.0, 0.02, gt.front().t_us - 10 * 250000);
  const auto head = EvaluateSequence(gt, Scaled(early), opt);
  EXPECT_EQ(head.index_pairs_off_in_time, 500);
  EXPECT_EQ(head.pred_dropped.after, 10);
}

TEST(IndexPairing, Names) {
  EXPECT_EQ(ParseRowPairing("index"), RowPairing::kIndex);
  EXPECT_EQ(ParseRowPairing("time"), RowPairing::kTime);
  EXPECT_THROW(ParseRowPairing("Index "), ConfigError);
  EXPECT_EQ(ParseGroundTruthPoses("lidar"), GroundTruthPoses::kLidar);
  EXPECT_EQ(ToString(GroundTruthPoses::kRadar), "radar");
  EXPECT_THROW(ParseGroundTruthPoses("camera"), ConfigError);
}

// A sequence folder with 10 Hz lidar poses, camera poses over part of their span and a
// non-trivial T_applanix_lidar.
class LidarGroundTruth : public ::testing::Test {
 protected:
  void SetUp() override {
    lidar_ = testing::MakeGroundTruth(1000, 10.0, 0.02);
    for (size_t k = 0; k < lidar_.size(); ++k) {
      lidar_[k].t_us = kT0 + static_cast<Time_us>(k) * 100000;  // 10 Hz, 2.5 m per row
    }
    // Camera rows from between lidar rows 20 and 21 to exactly lidar row 980.
    std::vector<GroundTruthPose> camera(3, lidar_[500]);
    camera[0].t_us = lidar_[20].t_us + 40000;
    camera[1].t_us = lidar_[500].t_us + 1;
    camera[2].t_us = lidar_[980].t_us;
    T_applanix_lidar_ =
        MakeSE3(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, -0.3, 1).normalized()).matrix(),
                Eigen::Vector3d(0.5, -0.2, 1.4));
    seq_ = dir_.path() / "seq-l";
    WritePosesCsv((seq_ / "applanix" / "lidar_poses.csv").string(), lidar_);
    WritePosesCsv((seq_ / "applanix" / "camera_poses.csv").string(), camera);
    WriteCalibTxt((seq_ / "calib" / "T_applanix_lidar.txt").string(), T_applanix_lidar_);
  }
  // The exact motion of the applanix frame at every lidar row (file order): T_k_0 of frame
  // applanix_k relative to applanix_0; with `frame` = identity, of the lidar frame instead.
  std::vector<StampedPose> Exact(const Matrix4d& T_frame_lidar) const {
    std::vector<StampedPose> out;
    const Matrix4d T_enu_0 = lidar_.front().T_enu_sensor();
    for (const auto& g : lidar_) {
      out.push_back({g.t_us, T_frame_lidar * InverseSE3(g.T_enu_sensor()) * T_enu_0 *
                                 InverseSE3(T_frame_lidar)});
    }
    return out;
  }
  static constexpr Time_us kT0 = 1650000000000000;
  testing::TempDir dir_;
  fs::path seq_;
  std::vector<GroundTruthPose> lidar_;
  Matrix4d T_applanix_lidar_;
};

TEST_F(LidarGroundTruth, CropsToTheCameraSpanAsSearchsorted) {
  const GroundTruthRows g =
      ReadGroundTruthRows(dir_.path().string(), "seq-l", GroundTruthPoses::kLidar);
  // searchsorted(side=left): the first row at or after the first camera time (21), up to the
  // first row at or after the last camera time (980), which is excluded.
  EXPECT_EQ(g.crop_begin, 21u);
  EXPECT_EQ(g.crop_end, 980u);
  EXPECT_EQ(g.file_rows, 1000u);
  ASSERT_EQ(g.rows.size(), 959u);
  EXPECT_EQ(g.rows.front().t_us, lidar_[21].t_us);
  EXPECT_EQ(g.rows.back().t_us, lidar_[979].t_us);
  EXPECT_LT((g.T_frame_sensor - T_applanix_lidar_).cwiseAbs().maxCoeff(), 1e-12);
  // The sequence folder itself as --gt.
  EXPECT_EQ(ReadGroundTruthRows(seq_.string(), "seq-l", GroundTruthPoses::kLidar).crop_end, 980u);
}

TEST_F(LidarGroundTruth, ExactApplanixPredictionOfEveryLidarRowHasNoError) {
  const GroundTruthRows g =
      ReadGroundTruthRows(dir_.path().string(), "seq-l", GroundTruthPoses::kLidar);
  EvaluationOptions opt = Options(OdometryMode::kSE3, RowPairing::kIndex);
  opt.kitti.step_size = 10;
  const auto by_index = EvaluateSequence(g, Exact(T_applanix_lidar_), opt, "pred");
  EXPECT_EQ(by_index.num_matched, 959);
  EXPECT_EQ(by_index.index_pairs_off_in_time, 0);
  EXPECT_EQ(by_index.pred_dropped.before, 21);
  EXPECT_EQ(by_index.pred_dropped.after, 20);
  EXPECT_LT(by_index.stats.t_err_percent, 1e-9);
  EXPECT_GT(by_index.stats.num_segments, 100);
  opt.pairing = RowPairing::kTime;
  const auto by_time = EvaluateSequence(g, Exact(T_applanix_lidar_), opt, "pred");
  EXPECT_EQ(by_time.num_matched, 959);
  EXPECT_EQ(by_time.stats.t_err_percent, by_index.stats.t_err_percent);
  // The lidar frame's motion is not the applanix frame's: the calibration is applied.
  const auto wrong_frame = EvaluateSequence(g, Exact(Matrix4d::Identity()), opt, "pred");
  EXPECT_GT(wrong_frame.stats.t_err_percent, 100 * by_index.stats.t_err_percent + 1e-3);
}

TEST_F(LidarGroundTruth, MissingFilesAndSe2AreErrors) {
  fs::remove(seq_ / "applanix" / "camera_poses.csv");
  const std::string msg = testing::ErrorOf(
      [&] { ReadGroundTruthRows(dir_.path().string(), "seq-l", GroundTruthPoses::kLidar); });
  EXPECT_NE(msg.find((seq_ / "applanix" / "camera_poses.csv").string()), std::string::npos) << msg;
  EvaluationRequest r;
  r.pred_dir = dir_.path().string();
  r.gt_root = dir_.path().string();
  r.gt_poses = GroundTruthPoses::kLidar;
  r.options.mode = OdometryMode::kSE2;
  EXPECT_THROW(RunEvaluation(r), ConfigError);
}

}  // namespace
}  // namespace threedro::core
