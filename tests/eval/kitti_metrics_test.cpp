#include "core/eval/kitti_metrics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "core/error.hpp"
#include "core/lie.hpp"
#include "tests/eval/eval_test_util.hpp"

namespace threedro::core {
namespace {

std::vector<Matrix4d> GtKi(const std::vector<GroundTruthPose>& gt, OdometryMode mode) {
  std::vector<Matrix4d> out;
  for (const auto& g : gt) out.push_back(GroundTruthToT_k_i(g, mode));
  return out;
}

std::vector<Matrix4d> PredKi(const std::vector<StampedPose>& pred) {
  std::vector<Matrix4d> out;
  for (const auto& p : pred) out.push_back(p.T_k_0);
  return out;
}

// Straight line along x, 1 m per frame, identity orientation: T_k_i = inv([I, (k, 0, 0)]).
std::vector<Matrix4d> StraightLine(int n, double step_m) {
  std::vector<Matrix4d> out;
  for (int k = 0; k < n; ++k) {
    out.push_back(InverseSE3(MakeSE3(Eigen::Matrix3d::Identity(), {k * step_m, 0.0, 0.0})));
  }
  return out;
}

TEST(KittiMetrics, ParsesModes) {
  EXPECT_EQ(ParseOdometryMode("se3"), OdometryMode::kSE3);
  EXPECT_EQ(ParseOdometryMode("SE2"), OdometryMode::kSE2);
  EXPECT_EQ(ToString(OdometryMode::kSE2), "se2");
  EXPECT_THROW(ParseOdometryMode("se4"), ConfigError);
}

TEST(KittiMetrics, TrajectoryDistancesAccumulateSensorPositions) {
  // Positions (0,0,0), (3,4,0), (3,4,12): steps 5 and 12. Orientation must not matter.
  std::vector<Matrix4d> T_i_k = {
      MakeSE3(Eigen::Matrix3d::Identity(), {0, 0, 0}),
      MakeSE3(ExpSO3<double>(Eigen::Vector3d(0.3, -0.2, 1.0)), {3, 4, 0}),
      MakeSE3(ExpSO3<double>(Eigen::Vector3d(-1.0, 0.5, 0.1)), {3, 4, 12})};
  std::vector<Matrix4d> T_k_i;
  for (const auto& T : T_i_k) T_k_i.push_back(InverseSE3(T));
  const std::vector<double> d = TrajectoryDistances(T_k_i);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_DOUBLE_EQ(d[0], 0.0);
  EXPECT_NEAR(d[1], 5.0, 1e-12);
  EXPECT_NEAR(d[2], 17.0, 1e-12);
  EXPECT_TRUE(TrajectoryDistances({}).empty());
}

TEST(KittiMetrics, LastFrameIsFirstStrictlyBeyondTheLength) {
  const std::vector<double> dist = {0, 50, 100, 150, 200, 250};
  // dist[2] == 0 + 100 exactly is NOT beyond: the devkit wants dist > first + length.
  EXPECT_EQ(LastFrameFromSegmentLength(dist, 0, 100), 3);
  EXPECT_EQ(LastFrameFromSegmentLength(dist, 0, 99.9), 2);
  EXPECT_EQ(LastFrameFromSegmentLength(dist, 1, 100), 4);
  EXPECT_EQ(LastFrameFromSegmentLength(dist, 3, 100), -1);  // 250 is not > 250
  EXPECT_EQ(LastFrameFromSegmentLength(dist, 0, 250), -1);
}

TEST(KittiMetrics, SegmentsStartEveryStepFrames) {
  // 1000 frames 1 m apart: a 100 m segment from frame f ends at f + 101.
  const auto gt = StraightLine(1000, 1.0);
  KittiOptions opt;
  opt.lengths_m = {100};
  opt.step_size = 4;
  const auto segs = CalcSequenceErrors(gt, gt, OdometryMode::kSE3, opt);
  // Starts 0, 4, ..., with f + 101 <= 999 -> f <= 898: 0..896 -> 225 segments.
  ASSERT_EQ(segs.size(), 225u);
  EXPECT_EQ(segs.front().first_frame, 0);
  EXPECT_EQ(segs.front().last_frame, 101);
  EXPECT_EQ(segs[1].first_frame, 4);
  EXPECT_EQ(segs.back().first_frame, 896);
  opt.step_size = 10;
  EXPECT_EQ(CalcSequenceErrors(gt, gt, OdometryMode::kSE3, opt).size(), 90u);  // 0..890
  opt.step_size = 0;
  EXPECT_THROW(CalcSequenceErrors(gt, gt, OdometryMode::kSE3, opt), ConfigError);
  std::vector<Matrix4d> shorter(gt.begin(), gt.end() - 1);
  EXPECT_THROW(CalcSequenceErrors(gt, shorter, OdometryMode::kSE3, {}), ConfigError);
}

TEST(KittiMetrics, ScaledStraightLineGivesTheScaleError) {
  // Predicted steps 2 % too long on a straight line: every segment is off by 2 % of its
  // (devkit) length times (actual length / nominal length).
  const auto gt = StraightLine(1200, 1.0);
  const auto pred = StraightLine(1200, 1.02);
  const auto segs = CalcSequenceErrors(gt, pred, OdometryMode::kSE3);
  ASSERT_FALSE(segs.empty());
  for (const auto& s : segs) {
    const double actual_m = s.last_frame - s.first_frame;
    EXPECT_NEAR(s.t_err_m_per_m, 0.02 * actual_m / s.length_m, 1e-12);
    EXPECT_EQ(s.r_err_rad_per_m, 0.0);
  }
}

TEST(KittiMetrics, ErrorIsInvariantToThePredictionsFixedFrame) {
  // T_k_i of a prediction can be anchored anywhere: T_k_0 = T_k_i * T_i_0 gives the same errors
  // (dT = T_last * inv(T_first) cancels it). A sensor-side offset (T_s_k * T_k_i) does not:
  // this pins the side of the inverse.
  const auto rows = testing::MakeGroundTruth(2000);
  const auto gt = GtKi(rows, OdometryMode::kSE3);
  const Matrix4d T_i_0 = MakeSE3(ExpSO3<double>(Eigen::Vector3d(0.1, -0.3, 2.0)), {5, -7, 3});
  std::vector<Matrix4d> anchored, sensor_offset;
  const Matrix4d T_s_k = MakeSE3(ExpSO3<double>(Eigen::Vector3d(0.0, 0.0, 0.2)), {1, 0, 0});
  for (const auto& T : gt) {
    anchored.push_back(T * T_i_0);
    sensor_offset.push_back(T_s_k * T);
  }
  const KittiStats a = GetStats(CalcSequenceErrors(gt, anchored, OdometryMode::kSE3));
  EXPECT_LT(a.t_err_percent, 1e-9);
  EXPECT_LT(a.r_err_deg_per_m, 1e-9);
  const KittiStats b = GetStats(CalcSequenceErrors(gt, sensor_offset, OdometryMode::kSE3));
  EXPECT_GT(b.t_err_percent, 0.01);
  EXPECT_GT(b.r_err_deg_per_m, 1e-4);
}

TEST(KittiMetrics, ErrorTransformIsGtDeltaTimesInversePredDelta) {
  // Two frames, one 150 m segment: compute E by hand in the devkit convention.
  std::vector<Matrix4d> gt = StraightLine(2, 150.5);
  const Matrix4d dT_pred_wrong = MakeSE3(ExpSO3<double>(Eigen::Vector3d(0.0, 0.01, 0.03)),
                                         {-150.0, 2.0, -1.0});  // T_1_0 of the prediction
  std::vector<Matrix4d> pred = {Matrix4d::Identity(), dT_pred_wrong};
  KittiOptions opt;
  opt.lengths_m = {100};
  const auto segs = CalcSequenceErrors(gt, pred, OdometryMode::kSE3, opt);
  ASSERT_EQ(segs.size(), 1u);
  const Matrix4d E = (gt[1] * InverseSE3(gt[0])) * InverseSE3(dT_pred_wrong);
  const double t_m = E.topRightCorner<3, 1>().norm();
  EXPECT_NEAR(segs[0].t_err_m_per_m, t_m / 100.0, 1e-15);
  const Eigen::Matrix3d C = E.topLeftCorner<3, 3>();
  EXPECT_NEAR(segs[0].r_err_rad_per_m, RotationAngle(C) / 100.0, 1e-12);
}

TEST(KittiMetrics, RotationErrorClampsAndIsExactlyZeroAtIdentity) {
  EXPECT_EQ(DevkitRotationError_rad(Matrix4d::Identity()), 0.0);
  Matrix4d T = Matrix4d::Identity();
  T(0, 0) = T(1, 1) = T(2, 2) = 1.0 + 1e-15;  // trace slightly above 3: clamped, not NaN
  EXPECT_EQ(DevkitRotationError_rad(T), 0.0);
  T = MakeSE3(ExpSO3<double>(Eigen::Vector3d(0, 0, M_PI)), Eigen::Vector3d::Zero());
  EXPECT_NEAR(DevkitRotationError_rad(T), M_PI, 1e-7);
  T = MakeSE3(ExpSO3<double>(Eigen::Vector3d(0.1, 0.2, -0.3)), Eigen::Vector3d::Zero());
  EXPECT_NEAR(DevkitRotationError_rad(T), std::sqrt(0.14), 1e-12);
}

TEST(KittiMetrics, SE2ProjectionZeroesZRollAndPitchOfTheTwist) {
  // Pure out-of-plane error vanishes.
  Eigen::Matrix<double, 6, 1> xi;
  xi << 0, 0, 0.7, 0.02, -0.03, 0;
  Matrix4d P = ProjectErrorToSE2(ExpSE3(xi));
  EXPECT_LT((P - Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  // Planar error survives unchanged.
  xi << 1.5, -0.4, 0, 0, 0, 0.05;
  P = ProjectErrorToSE2(ExpSE3(xi));
  EXPECT_LT((P - ExpSE3(xi)).cwiseAbs().maxCoeff(), 1e-12);
  // Mixed: the result is Exp of the twist with entries 2, 3, 4 zeroed (not the matrix's z).
  xi << 1.5, -0.4, 0.3, 0.02, 0.01, 0.05;
  P = ProjectErrorToSE2(ExpSE3(xi));
  Eigen::Matrix<double, 6, 1> xi_planar = xi;
  xi_planar(2) = xi_planar(3) = xi_planar(4) = 0.0;
  EXPECT_LT((P - ExpSE3(xi_planar)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(P(2, 3), 0.0);
}

TEST(KittiMetrics, GroundTruthIsInvertedAndFlattenedInSE2) {
  GroundTruthPose g;
  g.p_enu_m = {10, 20, 30};
  g.roll_rad = 3.10;
  g.pitch_rad = 0.05;
  g.heading_rad = 1.2;
  const Matrix4d T3 = GroundTruthToT_k_i(g, OdometryMode::kSE3);
  EXPECT_LT((T3 * g.T_enu_sensor() - Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  const Matrix4d T2 = GroundTruthToT_k_i(g, OdometryMode::kSE2);
  GroundTruthPose flat = g;
  flat.p_enu_m.z() = 0.0;
  flat.roll_rad = M_PI;
  flat.pitch_rad = 0.0;
  EXPECT_LT((T2 * flat.T_enu_sensor() - Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  // Flattened sensor z axis is exactly vertical (down for roll = pi).
  const Matrix4d T_i_k = InverseSE3(T2);
  EXPECT_NEAR(T_i_k(2, 2), -1.0, 1e-15);
  EXPECT_NEAR(T_i_k(2, 3), 0.0, 1e-12);
  // Rounding is to the nearest multiple of pi: -3.1 -> -pi, 1.6 -> pi (not 0).
  g.roll_rad = 0.4;
  g.pitch_rad = -0.2;
  flat = g;
  flat.p_enu_m.z() = 0.0;
  flat.roll_rad = flat.pitch_rad = 0.0;
  EXPECT_LT((GroundTruthToT_k_i(g, OdometryMode::kSE2) * flat.T_enu_sensor() - Matrix4d::Identity())
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
}

TEST(KittiMetrics, EnforceOrthogonalityMatchesTheDevkitRule) {
  const Matrix4d good = MakeSE3(ExpSO3<double>(Eigen::Vector3d(0.3, 0.2, 0.1)), {1, 2, 3});
  EXPECT_EQ(EnforceOrthogonality(good), good);  // bit-identical: |det - 1| < 1e-10
  Matrix4d bad = good;
  bad.block<3, 1>(0, 0) *= 1.001;  // det off by 1e-3; the first column is rebuilt
  bad(0, 1) += 1e-4;
  const Matrix4d fixed = EnforceOrthogonality(bad);
  const Eigen::Matrix3d C = fixed.topLeftCorner<3, 3>();
  // The devkit rule: unit c1, c2; c0 = c1 x c2; c1 = c2 x c0. It does not make c1 orthogonal
  // to c2 first, so the result is orthonormal only to second order in the defect (here 1e-4).
  const Eigen::Vector3d c1 = bad.block<3, 1>(0, 1).normalized();
  const Eigen::Vector3d c2 = bad.block<3, 1>(0, 2).normalized();
  const Eigen::Vector3d c0 = c1.cross(c2);
  EXPECT_LT((C.col(0) - c0).norm(), 1e-15);
  EXPECT_LT((C.col(1) - c2.cross(c0)).norm(), 1e-15);
  EXPECT_LT((C.col(2) - c2).norm(), 1e-15);
  EXPECT_LT((C.transpose() * C - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_NEAR(C.determinant(), 1.0, 1e-8);
  EXPECT_GT(std::abs(C.determinant() - 1.0), 1e-11);  // the quirk itself
  const Eigen::Vector3d r_fixed = fixed.topRightCorner<3, 1>();
  const Eigen::Vector3d r_good = good.topRightCorner<3, 1>();
  EXPECT_EQ(r_fixed, r_good);
}

TEST(KittiMetrics, StatsPoolAllSegmentsNotPerLengthMeans) {
  // 3 segments of 100 m with t = 1 %, 1 segment of 200 m with t = 5 %: pooled mean 2 %, the
  // mean of per-length means would be 3 %.
  std::vector<SegmentError> segs;
  for (int i = 0; i < 3; ++i) segs.push_back({4 * i, 0, 100.0, 0.01, 0.001});
  segs.push_back({0, 0, 200.0, 0.05, 0.003});
  KittiOptions opt;
  opt.lengths_m = {100, 200, 300};
  const KittiStats s = GetStats(segs, opt);
  EXPECT_NEAR(s.t_err_percent, 2.0, 1e-12);
  EXPECT_NEAR(s.r_err_deg_per_m, 0.0015 * 180.0 / M_PI, 1e-12);
  EXPECT_EQ(s.num_segments, 4);
  EXPECT_NEAR(s.t_err_percent_per_length[0], 1.0, 1e-12);
  EXPECT_NEAR(s.t_err_percent_per_length[1], 5.0, 1e-12);
  EXPECT_TRUE(std::isnan(s.t_err_percent_per_length[2]));
  EXPECT_EQ(s.num_segments_per_length[2], 0);
  EXPECT_TRUE(std::isnan(GetStats({}, opt).t_err_percent));
  segs.push_back({0, 0, 150.0, 0.0, 0.0});
  EXPECT_THROW(GetStats(segs, opt), ConfigError);
}

TEST(KittiMetrics, SE2IgnoresVerticalErrorsThatSE3Sees) {
  // A prediction that climbs wrongly (extra z per frame) and pitches: SE(3) sees it, SE(2) not.
  const auto rows = testing::MakeGroundTruth(1600);
  auto pred = testing::PerfectPrediction(rows);
  const Matrix4d T_enu_0 = rows.front().T_enu_sensor();
  for (size_t k = 0; k < pred.size(); ++k) {
    Matrix4d T_enu_k = rows[k].T_enu_sensor();
    T_enu_k(2, 3) += 0.01 * static_cast<double>(k);  // 1 cm per frame vertical creep
    pred[k].T_k_0 = InverseSE3(T_enu_k) * T_enu_0;
  }
  const KittiStats s3 = GetStats(
      CalcSequenceErrors(GtKi(rows, OdometryMode::kSE3), PredKi(pred), OdometryMode::kSE3));
  const KittiStats s2 = GetStats(
      CalcSequenceErrors(GtKi(rows, OdometryMode::kSE2), PredKi(pred), OdometryMode::kSE2));
  EXPECT_GT(s3.t_err_percent, 0.3);  // 1 cm per 2.5 m = 0.4 %
  EXPECT_LT(s2.t_err_percent, 0.05);
}

}  // namespace
}  // namespace threedro::core
