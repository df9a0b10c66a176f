#include "core/eval/evaluation_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace threedro::core {

namespace {

std::string Fixed(double x, int decimals) {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, x);
  return buf;
}

std::string Sci(double x) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.12e", x);
  return buf;
}

// The paper's `t / r`: t in %, r in deg/100 m.
std::string PaperForm(double t_percent, double r_deg_per_m) {
  return Fixed(t_percent, 2) + " / " + Fixed(r_deg_per_m * 100.0, 2);
}

std::string Pad(const std::string& s, size_t width) {
  return s.size() >= width ? s + " " : s + std::string(width - s.size(), ' ');
}

// Pairs by index whose times disagree: the devkit compares those rows with the wrong ground truth.
std::string IndexNote(const SequenceEvaluation& s) {
  if (s.index_pairs_off_in_time == 0) return "";
  return "; index pairs off in time: " + std::to_string(s.index_pairs_off_in_time) +
         " (first: row " + std::to_string(s.first_off_row) + ", prediction " +
         std::to_string(s.first_off_pred_us) + " us, ground truth " +
         std::to_string(s.first_off_gt_us) + " us)";
}

// Column padding leaves trailing blanks; strip them line by line.
std::string StripTrailingBlanks(const std::string& text) {
  std::string out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    line.erase(line.find_last_not_of(' ') + 1);
    out += line + "\n";
  }
  return out;
}

}  // namespace

std::string FormatEvaluationTable(const EvaluationReport& report, bool per_length) {
  std::ostringstream os;
  size_t w = 10;
  for (const auto& s : report.sequences) w = std::max(w, s.sequence.size() + 2);
  os << "KITTI odometry error, mode " << ToString(report.mode)
     << " (t = translation %, r = rotation deg/100 m; segments ";
  if (!report.lengths_m.empty()) {
    os << Fixed(report.lengths_m.front(), 0) << ".." << Fixed(report.lengths_m.back(), 0) << " m";
  }
  os << ")\n";
  os << (report.mode == OdometryMode::kSE2
             ? "se2: ground truth flattened (z = 0, roll/pitch rounded to multiples of pi), error "
               "projected onto the plane\n"
             : "se3: full ground truth of the sensor frame\n");
  os << (report.gt_poses == GroundTruthPoses::kLidar
             ? "ground truth: lidar_poses.csv in the applanix frame, cropped to camera_poses.csv"
             : "ground truth: radar_poses.csv")
     << "; rows paired "
     << (report.pairing == RowPairing::kIndex ? "by index, as the devkit"
                                              : "by time, dropped rows reported")
     << "\n\n";
  os << Pad("sequence", w) << Pad("route", 12) << Pad("t / r", 16) << Pad("t [%]", 12)
     << Pad("r [deg/100m]", 14) << Pad("segments", 10) << Pad("rows", 7) << "dropped\n";
  for (const auto& s : report.sequences) {
    os << Pad(s.sequence, w) << Pad(s.route, 12)
       << Pad(PaperForm(s.stats.t_err_percent, s.stats.r_err_deg_per_m), 16)
       << Pad(Fixed(s.stats.t_err_percent, 4), 12)
       << Pad(Fixed(s.stats.r_err_deg_per_m * 100.0, 4), 14)
       << Pad(std::to_string(s.stats.num_segments), 10) << Pad(std::to_string(s.num_matched), 7)
       << "prediction: " << s.pred_dropped.Describe()
       << "; ground truth: " << s.gt_unmatched.Describe() << IndexNote(s) << "\n";
  }
  os << Pad("average", w) << Pad("", 12)
     << Pad(PaperForm(report.t_err_percent, report.r_err_deg_per_m), 16)
     << Pad(Fixed(report.t_err_percent, 4), 12) << Pad(Fixed(report.r_err_deg_per_m * 100.0, 4), 14)
     << "(mean over " << report.sequences.size()
     << (report.sequences.size() == 1 ? " sequence)\n" : " sequences)\n");

  if (per_length) {
    os << "\nper segment length (t / r):\n" << Pad("sequence", w);
    for (const double len : report.lengths_m) os << Pad(Fixed(len, 0) + " m", 14);
    os << "\n";
    for (const auto& s : report.sequences) {
      os << Pad(s.sequence, w);
      for (size_t j = 0; j < s.stats.lengths_m.size(); ++j) {
        os << Pad(
            PaperForm(s.stats.t_err_percent_per_length[j], s.stats.r_err_deg_per_m_per_length[j]),
            14);
      }
      os << "\n";
    }
    os << Pad("average", w);
    for (size_t j = 0; j < report.lengths_m.size(); ++j) {
      os << Pad(PaperForm(report.t_err_percent_per_length[j], report.r_err_deg_per_m_per_length[j]),
                14);
    }
    os << "\n";
  }

  if (!report.routes.empty()) {
    os << "\nper route (unweighted mean over its sequences):\n"
       << Pad("route", 14) << Pad("sequences", 11) << "t / r\n";
    for (const auto& r : report.routes) {
      os << Pad(r.route, 14) << Pad(std::to_string(r.num_sequences), 11)
         << PaperForm(r.t_err_percent, r.r_err_deg_per_m) << "\n";
    }
    os << Pad("average", 14)
       << Pad(std::to_string(report.routes.size()) +
                  (report.routes.size() == 1 ? " route" : " routes"),
              11)
       << PaperForm(report.route_mean_t_err_percent, report.route_mean_r_err_deg_per_m) << "\n";
  }
  return StripTrailingBlanks(os.str());
}

std::string EvaluationCsv(const EvaluationReport& report) {
  const std::string mode = ToString(report.mode);
  std::string out = "sequence,mode,t_err_percent,r_err_deg_per_100m,route\n";
  for (const auto& s : report.sequences) {
    out += s.sequence + "," + mode + "," + Sci(s.stats.t_err_percent) + "," +
           Sci(s.stats.r_err_deg_per_m * 100.0) + "," + s.route + "\n";
  }
  out += "average," + mode + "," + Sci(report.t_err_percent) + "," +
         Sci(report.r_err_deg_per_m * 100.0) + ",all\n";
  return out;
}

std::string RouteCsv(const EvaluationReport& report) {
  const std::string mode = ToString(report.mode);
  std::string out = "route,mode,num_sequences,t_err_percent,r_err_deg_per_100m\n";
  for (const auto& r : report.routes) {
    out += r.route + "," + mode + "," + std::to_string(r.num_sequences) + "," +
           Sci(r.t_err_percent) + "," + Sci(r.r_err_deg_per_m * 100.0) + "\n";
  }
  out += "average," + mode + "," + std::to_string(report.sequences.size()) + "," +
         Sci(report.route_mean_t_err_percent) + "," +
         Sci(report.route_mean_r_err_deg_per_m * 100.0) + "\n";
  return out;
}

}  // namespace threedro::core
