#include "core/io/csv_io.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/io/text_fields.hpp"

namespace threedro::core {
namespace {

namespace fs = std::filesystem;
using text::TimeUnit;

enum class Delimiter { kComma, kWhitespace };

struct Row {
  long line = 0;  // 1-based line number in the file
  std::string_view text;
};

// A table read in one go; rows are split on demand into a reused buffer, so reading costs no
// allocation per field.
struct Table {
  text::TextFile file;
  Delimiter delim = Delimiter::kComma;
  std::vector<std::string> header;  // empty when the file has none
  std::vector<Row> rows;

  void Split(std::string_view line, std::vector<std::string_view>* fields) const {
    if (delim == Delimiter::kComma) {
      text::SplitCsv(line, fields);
    } else {
      text::SplitWhitespace(line, fields);
    }
  }
};

// Reads a table; the first non-blank line is a header when allowed and none of its fields is a
// number. Blank lines are skipped. Throws on a missing file or one without data rows.
Table ReadTable(const std::string& path, Delimiter delim, bool allow_header = true) {
  Table table;
  table.file = text::ReadTextFile(path);
  table.delim = delim;
  std::vector<std::string_view> fields;
  bool first = true;
  for (size_t i = 0; i < table.file.num_lines(); ++i) {
    const std::string_view line = table.file.line(i);
    if (text::IsBlank(line)) continue;
    if (first && allow_header) {
      table.Split(line, &fields);
      // A header has no numeric field; a row with a broken first field is data (and fails).
      if (std::none_of(fields.begin(), fields.end(),
                       [](std::string_view f) { return text::LooksNumeric(f); })) {
        table.header.assign(fields.begin(), fields.end());
        first = false;
        continue;
      }
    }
    table.rows.push_back({static_cast<long>(i + 1), line});
    first = false;
  }
  if (table.rows.empty()) {
    throw DataError(
        path, 0, table.header.empty() ? "empty file: no data rows" : "header only: no data rows");
  }
  return table;
}

void RequireFieldCount(const std::string& path, const Row& row,
                       const std::vector<std::string_view>& fields, size_t expected) {
  if (fields.size() != expected) {
    throw DataError(
        path, row.line,
        "expected " + std::to_string(expected) + " fields, found " + std::to_string(fields.size()));
  }
}

void RequireIncreasing(const std::string& path, long line, Time_us prev, Time_us t, bool has_prev) {
  if (has_prev && t <= prev) {
    throw DataError(path, line,
                    "time " + std::to_string(t) + " us is not after the previous row's " +
                        std::to_string(prev) + " us (times must increase strictly)");
  }
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Column indices of `names` (each with accepted aliases) in the header. Without a header, or when
// the header lacks a name but has exactly names.size() columns, the documented order is used.
std::vector<size_t> MapColumns(const std::string& path, const std::vector<std::string>& header,
                               const std::vector<std::vector<std::string>>& names) {
  std::vector<size_t> idx(names.size());
  for (size_t k = 0; k < names.size(); ++k) idx[k] = k;
  if (header.empty()) return idx;
  std::vector<std::string> lower;
  for (const auto& h : header) lower.push_back(Lower(h));
  for (size_t k = 0; k < names.size(); ++k) {
    bool found = false;
    for (const auto& alias : names[k]) {
      const auto it = std::find(lower.begin(), lower.end(), alias);
      if (it != lower.end()) {
        idx[k] = static_cast<size_t>(it - lower.begin());
        found = true;
        break;
      }
    }
    if (!found) {
      if (header.size() == names.size()) {
        for (size_t j = 0; j < names.size(); ++j) idx[j] = j;
        return idx;
      }
      throw DataError(path, 1, "header has no column '" + names[k][0] + "'");
    }
  }
  return idx;
}

// Reads an IMU table whose columns are (time, gyro x, y, z, accel x, y, z) after mapping.
std::vector<ImuSample> ReadImuTable(const std::string& path, TimeUnit unit,
                                    const std::vector<std::vector<std::string>>& names,
                                    const std::vector<size_t>& gyro_xyz,
                                    const std::vector<size_t>& accel_xyz) {
  const Table table = ReadTable(path, Delimiter::kComma);
  const std::vector<size_t> col = MapColumns(path, table.header, names);
  const size_t expected = table.header.empty() ? names.size() : table.header.size();
  std::vector<ImuSample> out;
  out.reserve(table.rows.size());
  std::vector<std::string_view> f;
  for (const Row& row : table.rows) {
    table.Split(row.text, &f);
    RequireFieldCount(path, row, f, expected);
    ImuSample s;
    s.t_us = text::ParseTime(f[col[0]], unit, path, row.line, "time");
    for (int a = 0; a < 3; ++a) {
      const size_t g = col[gyro_xyz[static_cast<size_t>(a)]];
      const size_t c = col[accel_xyz[static_cast<size_t>(a)]];
      s.gyro_radps[a] = text::ParseDouble(f[g], path, row.line, "gyro");
      s.accel_mps2[a] = text::ParseDouble(f[c], path, row.line, "accel");
    }
    RequireIncreasing(path, row.line, out.empty() ? 0 : out.back().t_us, s.t_us, !out.empty());
    out.push_back(s);
  }
  return out;
}

std::string JoinCsv(std::initializer_list<std::string> fields) {
  std::string s;
  for (const auto& f : fields) {
    if (!s.empty()) s += ',';
    s += f;
  }
  return s;
}

using text::FormatDouble;

}  // namespace

// ---------------------------------------------------------------------------------------------
// IMU

std::vector<ImuSample> ReadDmuImuCsv(const std::string& path) {
  // Layout by header names: the released files are `time,wx,wy,wz,ax,ay,az`; some tools wrote
  // extra columns (raw counts, quaternion) in between, which the name lookup skips.
  static const std::vector<std::vector<std::string>> kNames = {
      {"time", "t", "timestamp"}, {"wx"}, {"wy"}, {"wz"}, {"ax"}, {"ay"}, {"az"}};
  return ReadImuTable(path, TimeUnit::kNanoseconds, kNames, {1, 2, 3}, {4, 5, 6});
}

void WriteDmuImuCsv(const std::string& path, const std::vector<ImuSample>& samples) {
  std::string out = "time,wx,wy,wz,ax,ay,az\n";
  for (const ImuSample& s : samples) {
    out += JoinCsv({std::to_string(s.t_us * 1000), FormatDouble(s.gyro_radps.x()),
                    FormatDouble(s.gyro_radps.y()), FormatDouble(s.gyro_radps.z()),
                    FormatDouble(s.accel_mps2.x()), FormatDouble(s.accel_mps2.y()),
                    FormatDouble(s.accel_mps2.z())});
    out += '\n';
  }
  WriteFileAtomic(path, out);
}

std::vector<ImuSample> ReadApplanixImuCsv(const std::string& path) {
  // GPSTime,angvel_z,angvel_y,angvel_x,accelz,accely,accelx; the time is in seconds in the
  // Applanix exports (detected by magnitude: microseconds and nanoseconds are accepted too).
  static const std::vector<std::vector<std::string>> kNames = {
      {"gpstime", "time", "t"},   {"angvel_z", "wz"},          {"angvel_y", "wy"},
      {"angvel_x", "wx"},         {"accelz", "accel_z", "az"}, {"accely", "accel_y", "ay"},
      {"accelx", "accel_x", "ax"}};
  return ReadImuTable(path, TimeUnit::kAutoApplanix, kNames, {3, 2, 1}, {6, 5, 4});
}

// ---------------------------------------------------------------------------------------------
// Ground-truth poses

std::vector<GroundTruthPose> ReadPosesCsv(const std::string& path) {
  const Table table = ReadTable(path, Delimiter::kComma);
  if (!table.header.empty() && table.header.size() != 13) {
    throw DataError(path, 1,
                    "header has " + std::to_string(table.header.size()) +
                        " columns, expected 13 (t,x,y,z,vx,vy,vz,roll,pitch,heading,wz,wy,wx)");
  }
  std::vector<GroundTruthPose> out;
  out.reserve(table.rows.size());
  std::vector<std::string_view> f;
  for (const Row& row : table.rows) {
    table.Split(row.text, &f);
    RequireFieldCount(path, row, f, 13);
    auto num = [&](size_t i, const char* what) {
      return text::ParseDouble(f[i], path, row.line, what);
    };
    GroundTruthPose p;
    p.t_us = text::ParseTime(f[0], TimeUnit::kAutoUsNs, path, row.line, "time");
    p.p_enu_m = {num(1, "x"), num(2, "y"), num(3, "z")};
    p.v_enu_mps = {num(4, "vx"), num(5, "vy"), num(6, "vz")};
    p.roll_rad = num(7, "roll");
    p.pitch_rad = num(8, "pitch");
    p.heading_rad = num(9, "heading");
    // File order is wz, wy, wx.
    p.w_sensor_radps = {num(12, "wx"), num(11, "wy"), num(10, "wz")};
    RequireIncreasing(path, row.line, out.empty() ? 0 : out.back().t_us, p.t_us, !out.empty());
    out.push_back(p);
  }
  return out;
}

void WritePosesCsv(const std::string& path, const std::vector<GroundTruthPose>& poses) {
  std::string out =
      "GPSTime,easting,northing,altitude,vel_east,vel_north,vel_up,roll,pitch,heading,angvel_z,"
      "angvel_y,angvel_x\n";
  for (const GroundTruthPose& p : poses) {
    out += JoinCsv(
        {std::to_string(p.t_us), FormatDouble(p.p_enu_m.x()), FormatDouble(p.p_enu_m.y()),
         FormatDouble(p.p_enu_m.z()), FormatDouble(p.v_enu_mps.x()), FormatDouble(p.v_enu_mps.y()),
         FormatDouble(p.v_enu_mps.z()), FormatDouble(p.roll_rad), FormatDouble(p.pitch_rad),
         FormatDouble(p.heading_rad), FormatDouble(p.w_sensor_radps.z()),
         FormatDouble(p.w_sensor_radps.y()), FormatDouble(p.w_sensor_radps.x())});
    out += '\n';
  }
  WriteFileAtomic(path, out);
}

// ---------------------------------------------------------------------------------------------
// Calibration

Matrix4d ReadCalibTxt(const std::string& path) {
  const text::TextFile file = text::ReadTextFile(path);
  Matrix4d T;
  int r = 0;
  std::vector<std::string_view> f;
  for (size_t i = 0; i < file.num_lines(); ++i) {
    if (text::IsBlank(file.line(i))) continue;
    const long line = static_cast<long>(i + 1);
    std::string s(file.line(i));
    std::replace(s.begin(), s.end(), ',', ' ');
    text::SplitWhitespace(s, &f);
    if (r >= 4) throw DataError(path, line, "more than 4 rows in a 4x4 transform");
    if (f.size() != 4) {
      throw DataError(path, line, "expected 4 numbers, found " + std::to_string(f.size()));
    }
    for (int c = 0; c < 4; ++c) {
      T(r, c) = text::ParseDouble(f[static_cast<size_t>(c)], path, line, "matrix entry");
    }
    ++r;
  }
  if (r == 0) throw DataError(path, 0, "empty file: expected a 4x4 transform");
  if (r != 4) throw DataError(path, 0, "expected 4 rows, found " + std::to_string(r));
  const Eigen::RowVector4d last = T.row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    throw DataError(path, 0, "last row must be 0 0 0 1");
  }
  // Published calibrations are printed from float32: allow that round-off, catch garbage.
  const Eigen::Matrix3d C = T.topLeftCorner<3, 3>();
  const double err = (C.transpose() * C - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > 1e-3 || C.determinant() < 0) {
    throw DataError(path, 0,
                    "rotation block is not a rotation (|C^T C - I| = " + std::to_string(err) + ")");
  }
  return T;
}

void WriteCalibTxt(const std::string& path, const Matrix4d& T) {
  std::string out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (c) out += ' ';
      out += FormatDouble(T(r, c));
    }
    out += '\n';
  }
  WriteFileAtomic(path, out);
}

// ---------------------------------------------------------------------------------------------
// Odometry (Boreas evaluator format)

std::vector<StampedPose> ReadOdometryTxt(const std::string& path) {
  // The evaluator format has no header: a non-numeric first line is an error, not a header.
  const Table table = ReadTable(path, Delimiter::kWhitespace, /*allow_header=*/false);
  std::vector<StampedPose> out;
  out.reserve(table.rows.size());
  std::vector<std::string_view> f;
  for (const Row& row : table.rows) {
    table.Split(row.text, &f);
    RequireFieldCount(path, row, f, 13);
    StampedPose p;
    p.t_us = text::ParseTime(f[0], TimeUnit::kAutoUsNs, path, row.line, "time");
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        p.T_k_0(r, c) =
            text::ParseDouble(f[static_cast<size_t>(1 + 4 * r + c)], path, row.line, "pose entry");
      }
    }
    RequireIncreasing(path, row.line, out.empty() ? 0 : out.back().t_us, p.t_us, !out.empty());
    out.push_back(p);
  }
  return out;
}

void WriteOdometryTxt(const std::string& path, const std::vector<StampedPose>& poses) {
  std::string out;
  for (const StampedPose& p : poses) {
    out += std::to_string(p.t_us);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        out += ' ';
        out += FormatDouble(p.T_k_0(r, c));
      }
    }
    out += '\n';
  }
  WriteFileAtomic(path, out);
}

// ---------------------------------------------------------------------------------------------
// Velocity log

std::vector<VelocityRecord> ReadVelocityCsv(const std::string& path) {
  const Table table = ReadTable(path, Delimiter::kComma);
  std::vector<VelocityRecord> out;
  out.reserve(table.rows.size());
  std::vector<std::string_view> f;
  for (const Row& row : table.rows) {
    table.Split(row.text, &f);
    // The bridged column came later: logs without it (6 fields) hold estimates only.
    const size_t columns = table.header.empty() ? f.size() : table.header.size();
    RequireFieldCount(path, row, f, columns == 6 ? 6 : 7);
    VelocityRecord v;
    v.scan_us = text::ParseTime(f[0], TimeUnit::kAutoUsNs, path, row.line, "scan_us");
    v.first_azimuth_us =
        text::ParseTime(f[1], TimeUnit::kAutoUsNs, path, row.line, "first_azimuth_us");
    v.last_azimuth_us =
        text::ParseTime(f[2], TimeUnit::kAutoUsNs, path, row.line, "last_azimuth_us");
    if (v.last_azimuth_us < v.first_azimuth_us) {
      throw DataError(path, row.line, "last_azimuth_us is before first_azimuth_us");
    }
    v.v_mps = {text::ParseDouble(f[3], path, row.line, "vx_mps"),
               text::ParseDouble(f[4], path, row.line, "vy_mps"),
               text::ParseDouble(f[5], path, row.line, "vz_mps")};
    if (f.size() == 7) {
      if (f[6] != "0" && f[6] != "1") {
        throw DataError(path, row.line, "bridged must be 0 or 1, not '" + std::string(f[6]) + "'");
      }
      v.bridged = f[6] == "1";
    }
    RequireIncreasing(path, row.line, out.empty() ? 0 : out.back().scan_us, v.scan_us,
                      !out.empty());
    out.push_back(v);
  }
  return out;
}

void WriteVelocityCsv(const std::string& path, const std::vector<VelocityRecord>& records) {
  std::string out = "scan_us,first_azimuth_us,last_azimuth_us,vx_mps,vy_mps,vz_mps,bridged\n";
  for (const VelocityRecord& v : records) {
    out += JoinCsv({std::to_string(v.scan_us), std::to_string(v.first_azimuth_us),
                    std::to_string(v.last_azimuth_us), FormatDouble(v.v_mps.x()),
                    FormatDouble(v.v_mps.y()), FormatDouble(v.v_mps.z()), v.bridged ? "1" : "0"});
    out += '\n';
  }
  WriteFileAtomic(path, out);
}

// ---------------------------------------------------------------------------------------------
// Atomic write

void WriteFileAtomic(const std::string& path, const std::string& content) {
  static std::atomic<unsigned> counter{0};
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) throw DataError(path, 0, "cannot create folder: " + ec.message());
  }
  // Same folder as the target, so the rename cannot cross file systems.
  const fs::path tmp = target.parent_path() /
                       ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()) +
                        "." + std::to_string(counter.fetch_add(1)));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw DataError(path, 0, "cannot open temporary file " + tmp.string());
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      throw DataError(path, 0, "write failed (disk full?)");
    }
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw DataError(path, 0, "cannot rename temporary file into place: " + ec.message());
  }
}

}  // namespace threedro::core
