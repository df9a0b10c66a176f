// The `threedro` Python module: thin pybind11 bindings of the public API (include/threedro/).
// A scan's arrays are numpy views of the C++ buffers (no copy); errors arrive as ValueError
// (configuration), RuntimeError (data) and IndexError (PoseAt outside the span), with the C++
// message. docs/python.md.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "threedro/threedro.hpp"

namespace py = pybind11;

namespace threedro {
namespace {

// A numpy view of a C++ vector owned by `owner` (kept alive by the array).
template <typename T>
py::array_t<T> View(std::vector<T>& v, py::handle owner) {
  return py::array_t<T>({static_cast<py::ssize_t>(v.size())}, {sizeof(T)}, v.data(), owner);
}

template <typename T>
std::vector<T> ToVector(const py::array_t<T, py::array::c_style | py::array::forcecast>& a,
                        const char* what, size_t n) {
  if (a.ndim() != 1 || static_cast<size_t>(a.shape(0)) != n) {
    throw std::invalid_argument(std::string("RadarScan: ") + what + " must have shape (" +
                                std::to_string(n) + ",), one value per power row");
  }
  return std::vector<T>(a.data(), a.data() + n);
}

// The sequence as a stream in time order: for each scan, the IMU samples up to its last azimuth
// and the first one after it, then the scan; so Odometry processes every scan as it comes.
class SequenceStream {
 public:
  explicit SequenceStream(std::shared_ptr<Sequence> seq) : seq_(std::move(seq)) {}
  py::object Next() {
    const std::vector<ImuSample>& imu = seq_->imu();
    if (!pending_ && scan_ < seq_->num_scans()) {
      auto scan = std::make_unique<RadarScan>();
      seq_->LoadScan(scan_++, scan.get());
      const Time_us last_us = scan->azimuth_times_us.back();
      imu_until_ = static_cast<size_t>(
          std::upper_bound(imu.begin(), imu.end(), last_us,
                           [](Time_us t, const ImuSample& s) { return t < s.t_us; }) -
          imu.begin());
      if (imu_until_ < imu.size()) ++imu_until_;  // one sample past the sweep
      pending_ = std::move(scan);
    }
    if (imu_ < imu.size() && (imu_ < imu_until_ || !pending_)) return py::cast(imu[imu_++]);
    if (pending_) return py::cast(std::move(pending_));
    throw py::stop_iteration();
  }

 private:
  std::shared_ptr<Sequence> seq_;
  size_t scan_ = 0, imu_ = 0, imu_until_ = 0;
  std::unique_ptr<RadarScan> pending_;
};

// simulate()'s keywords: each sets the SimulationOptions field of its name. A value of the wrong
// type is a TypeError naming the keyword (a bool is no number, a number no bool); None leaves an
// optional field unset, i.e. at the preset's or the model's value.
template <typename T>
T KeywordValue(const char* name, py::handle v) {
  const char* want = "a number";
  bool ok = !py::isinstance<py::bool_>(v) && !py::isinstance<py::str>(v);
  if constexpr (std::is_same_v<T, bool>) {
    want = "a bool";
    ok = py::isinstance<py::bool_>(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    want = "a str";
    ok = py::isinstance<py::str>(v);
  } else if constexpr (std::is_integral_v<T>) {
    want = std::is_unsigned_v<T> ? "a non-negative int" : "an int";
  }
  if (ok) {
    try {
      return v.cast<T>();
    } catch (const py::cast_error&) {
    }
  }
  throw py::type_error(std::string("simulate(): ") + name + " must be " + want + ", got " +
                       std::string(py::repr(v)));
}

template <typename T>
void AssignKeyword(T* field, const char* name, py::handle v) {
  *field = KeywordValue<T>(name, v);
}

template <typename T>
void AssignKeyword(std::optional<T>* field, const char* name, py::handle v) {
  if (v.is_none()) {
    field->reset();
  } else {
    *field = KeywordValue<T>(name, v);
  }
}

struct SimulateKeyword {
  const char* name;
  std::function<void(SimulationOptions*, py::handle)> assign;
};

template <typename T>
SimulateKeyword MakeKeyword(const char* name, T SimulationOptions::*field) {
  return {name, [name, field](SimulationOptions* o, py::handle v) {
            AssignKeyword(&(o->*field), name, v);
          }};
}

const std::vector<SimulateKeyword>& SimulateKeywords() {
#define THREEDRO_KEYWORD(field) MakeKeyword(#field, &SimulationOptions::field)
  static const std::vector<SimulateKeyword> keywords = {
      THREEDRO_KEYWORD(trajectory_csv),
      THREEDRO_KEYWORD(route),
      THREEDRO_KEYWORD(scene),
      THREEDRO_KEYWORD(start_s),
      THREEDRO_KEYWORD(duration_s),
      THREEDRO_KEYWORD(seed),
      THREEDRO_KEYWORD(moving_vehicles),
      THREEDRO_KEYWORD(radar),
      THREEDRO_KEYWORD(max_range_m),
      THREEDRO_KEYWORD(resolution_m),
      THREEDRO_KEYWORD(range_offset_m),
      THREEDRO_KEYWORD(tilt_deg),
      THREEDRO_KEYWORD(layout),
      THREEDRO_KEYWORD(imu_dropout),
      THREEDRO_KEYWORD(overwrite),
      THREEDRO_KEYWORD(threads),
      THREEDRO_KEYWORD(sensor_errors),
      THREEDRO_KEYWORD(doppler_c_corr),
      THREEDRO_KEYWORD(doppler_vy_bias_mps),
      THREEDRO_KEYWORD(range_scale_error),
      THREEDRO_KEYWORD(radar_time_offset_ms),
      THREEDRO_KEYWORD(mount_yaw_error_deg),
      THREEDRO_KEYWORD(gyro_bias_dps),
      THREEDRO_KEYWORD(realism),
      THREEDRO_KEYWORD(noise_range_correlation),
      THREEDRO_KEYWORD(facade_texture),
      THREEDRO_KEYWORD(multipath),
      THREEDRO_KEYWORD(range_sidelobes),
      THREEDRO_KEYWORD(down_chirp_gain_db),
      THREEDRO_KEYWORD(range_response_bins),
      THREEDRO_KEYWORD(phase_noise_range_m),
      THREEDRO_KEYWORD(near_floor_db),
      THREEDRO_KEYWORD(near_floor_range_m),
  };
#undef THREEDRO_KEYWORD
  return keywords;
}

std::string SimulateKeywordList() {
  std::string list;
  for (const SimulateKeyword& k : SimulateKeywords())
    list += (list.empty() ? "" : ", ") + std::string(k.name);
  return list;
}

SimulationOptions SimulationOptionsFromKeywords(const py::kwargs& kwargs) {
  SimulationOptions o;
  for (const auto& item : kwargs) {
    const std::string key = py::str(item.first);
    const std::vector<SimulateKeyword>& keywords = SimulateKeywords();
    const auto k = std::find_if(keywords.begin(), keywords.end(),
                                [&](const SimulateKeyword& kw) { return key == kw.name; });
    if (k == keywords.end()) {
      throw py::type_error("simulate() got an unexpected keyword argument '" + key +
                           "' (keywords: " + SimulateKeywordList() + ")");
    }
    k->assign(&o, item.second);
  }
  return o;
}

}  // namespace
}  // namespace threedro

PYBIND11_MODULE(threedro, m) {
  using namespace threedro;
  m.doc() = "threedro: direct radar odometry (DRO) and 3DRO SE(3) odometry. docs/python.md";
  m.attr("__version__") = Version();

  py::class_<ImuSample>(m, "ImuSample", "One IMU sample in the IMU's frame (gyro rad/s).")
      .def(py::init([](Time_us t_us, const Eigen::Vector3d& gyro_radps,
                       const Eigen::Vector3d& accel_mps2) {
             return ImuSample{t_us, gyro_radps, accel_mps2};
           }),
           py::arg("t_us"), py::arg("gyro_radps"), py::arg("accel_mps2") = Eigen::Vector3d::Zero())
      .def_readwrite("t_us", &ImuSample::t_us)
      .def_readwrite("gyro_radps", &ImuSample::gyro_radps)
      .def_readwrite("accel_mps2", &ImuSample::accel_mps2)
      .def("__repr__",
           [](const ImuSample& s) { return "<ImuSample t_us=" + std::to_string(s.t_us) + ">"; });

  py::class_<RadarScan, std::unique_ptr<RadarScan>>(
      m, "RadarScan",
      "One polar radar scan. Its arrays are views of the C++ buffers (writing them changes the "
      "scan).")
      .def(py::init([](Time_us stamp_us,
                       const py::array_t<Time_us, py::array::c_style | py::array::forcecast>&
                           azimuth_times_us,
                       const py::array_t<double, py::array::c_style | py::array::forcecast>&
                           azimuths_rad,
                       const py::array_t<std::uint8_t, py::array::c_style>& power,
                       double resolution_m, double range_offset_m,
                       std::optional<py::array_t<std::uint8_t,
                                                 py::array::c_style | py::array::forcecast>>
                           chirp_up,
                       const std::string& source) {
             if (power.ndim() != 2) {
               throw std::invalid_argument("RadarScan: power must be a 2-D uint8 array "
                                           "(azimuths x range bins)");
             }
             auto s = std::make_unique<RadarScan>();
             const size_t rows = static_cast<size_t>(power.shape(0));
             s->stamp_us = stamp_us;
             s->azimuth_times_us = ToVector(azimuth_times_us, "azimuth_times_us", rows);
             s->azimuths_rad = ToVector(azimuths_rad, "azimuths_rad", rows);
             if (chirp_up) {
               s->byte10 = ToVector(*chirp_up, "chirp_up", rows);
               for (std::uint8_t& b : s->byte10) b = b ? 255 : 0;
               s->byte10_meaning = RadarByte10::kChirp;
             } else {
               s->byte10.assign(rows, 255);
               s->byte10_meaning = RadarByte10::kValid;
             }
             s->encoders.assign(rows, 0);
             s->resolution_m = resolution_m;
             s->range_offset_m = range_offset_m;
             // The one copy of this path: numpy memory cannot become the scan's own.
             s->power_bytes.resize(power.shape(0), power.shape(1));
             std::memcpy(s->power_bytes.data(), power.data(), rows * power.shape(1));
             s->source = source;
             return s;
           }),
           py::arg("stamp_us"), py::arg("azimuth_times_us"), py::arg("azimuths_rad"),
           py::arg("power"), py::arg("resolution_m"), py::arg("range_offset_m") = 0.0,
           py::arg("chirp_up") = py::none(), py::arg("source") = "python",
           "A scan from numpy arrays; chirp_up (per row, nonzero: up-chirp) makes it a Doppler "
           "(Boreas-RT) scan. The power image is copied once into the scan.")
      .def_readonly("stamp_us", &RadarScan::stamp_us)
      .def_readonly("resolution_m", &RadarScan::resolution_m)
      .def_readonly("range_offset_m", &RadarScan::range_offset_m)
      .def_readonly("source", &RadarScan::source)
      .def_property_readonly("has_doppler", &RadarScan::has_doppler)
      .def_property_readonly(
          "power",
          [](py::object self) {
            RadarScan& s = self.cast<RadarScan&>();
            return py::array_t<std::uint8_t>(
                {static_cast<py::ssize_t>(s.power_bytes.rows()),
                 static_cast<py::ssize_t>(s.power_bytes.cols())},
                {static_cast<py::ssize_t>(s.power_bytes.cols()), py::ssize_t{1}},
                s.power_bytes.data(), self);
          },
          "uint8 azimuths x bins; the power is byte / 255")
      .def_property_readonly("azimuth_times_us",
                             [](py::object self) {
                               return View(self.cast<RadarScan&>().azimuth_times_us, self);
                             })
      .def_property_readonly("azimuths_rad",
                             [](py::object self) {
                               return View(self.cast<RadarScan&>().azimuths_rad, self);
                             })
      .def_property_readonly(
          "byte10", [](py::object self) { return View(self.cast<RadarScan&>().byte10, self); })
      .def("__repr__", [](const RadarScan& s) {
        return "<RadarScan " + std::to_string(s.stamp_us) + " " +
               std::to_string(s.num_azimuths()) + "x" + std::to_string(s.num_bins()) + ">";
      });

  py::class_<ScanTiming>(m, "ScanTiming")
      .def_readonly("preprocess_s", &ScanTiming::preprocess_s)
      .def_readonly("setup_s", &ScanTiming::setup_s)
      .def_readonly("solve_s", &ScanTiming::solve_s)
      .def_readonly("map_s", &ScanTiming::map_s);

  py::class_<ScanResult>(m, "ScanResult", "The result of one scan (include/threedro/odometry.hpp).")
      .def_readonly("index", &ScanResult::index)
      .def_readonly("stamp_us", &ScanResult::stamp_us)
      .def_readonly("first_azimuth_us", &ScanResult::first_azimuth_us)
      .def_readonly("last_azimuth_us", &ScanResult::last_azimuth_us)
      .def_readonly("v_mps", &ScanResult::v_mps)
      .def_readonly("vz_mps", &ScanResult::vz_mps)
      .def_readonly("yaw_rate_radps", &ScanResult::yaw_rate_radps)
      .def_readonly("T_k_0_se2", &ScanResult::T_k_0_se2)
      .def_readonly("T_0_k_se3", &ScanResult::T_0_k_se3)
      .def_readonly("degraded", &ScanResult::degraded)
      .def_readonly("degenerate", &ScanResult::degenerate)
      .def_readonly("scene_conditioning", &ScanResult::scene_conditioning)
      .def_readonly("zero_init", &ScanResult::zero_init)
      .def_readonly("iterations", &ScanResult::iterations)
      .def_readonly("evaluations", &ScanResult::evaluations)
      .def_readonly("final_cost", &ScanResult::final_cost)
      .def_readonly("termination", &ScanResult::termination)
      .def_readonly("mode", &ScanResult::mode)
      .def_readonly("timing", &ScanResult::timing)
      .def("__repr__", [](const ScanResult& r) {
        return "<ScanResult " + std::to_string(r.index) + " t=" + std::to_string(r.stamp_us) +
               " v=(" + std::to_string(r.v_mps.x()) + ", " + std::to_string(r.v_mps.y()) + ")>";
      });

  py::class_<Sequence, std::shared_ptr<Sequence>>(m, "Sequence",
                                                  "A sequence folder (Boreas layout).")
      .def_property_readonly("name", &Sequence::name)
      .def("__len__", &Sequence::num_scans)
      .def("scan_stamp_us", &Sequence::scan_stamp_us)
      .def(
          "scan",
          [](const Sequence& s, size_t i) {
            if (i >= s.num_scans()) throw py::index_error("scan index out of range");
            auto scan = std::make_unique<RadarScan>();
            s.LoadScan(i, scan.get());
            return scan;
          },
          "Decodes scan i.")
      .def_property_readonly("imu_t_us",
                             [](const Sequence& s) {
                               py::array_t<Time_us> a(static_cast<py::ssize_t>(s.imu().size()));
                               auto v = a.mutable_unchecked<1>();
                               for (size_t i = 0; i < s.imu().size(); ++i) v(i) = s.imu()[i].t_us;
                               return a;
                             })
      .def_property_readonly(
          "imu_gyro_radps",
          [](const Sequence& s) {
            py::array_t<double> a({static_cast<py::ssize_t>(s.imu().size()), py::ssize_t{3}});
            auto v = a.mutable_unchecked<2>();
            for (size_t i = 0; i < s.imu().size(); ++i)
              for (int k = 0; k < 3; ++k) v(i, k) = s.imu()[i].gyro_radps[k];
            return a;
          })
      .def_property_readonly("C_radar_imu", &Sequence::C_radar_imu)
      .def_property_readonly("lidar_times_us", &Sequence::lidar_times_us)
      .def(
          "ground_truth",
          [](const Sequence& s) {
            const std::vector<GroundTruth> gt = s.ground_truth();
            const auto n = static_cast<py::ssize_t>(gt.size());
            py::array_t<Time_us> t(n);
            py::array_t<double> T({n, py::ssize_t{4}, py::ssize_t{4}});
            py::array_t<double> v({n, py::ssize_t{3}});
            auto tv = t.mutable_unchecked<1>();
            auto Tv = T.mutable_unchecked<3>();
            auto vv = v.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < n; ++i) {
              tv(i) = gt[i].t_us;
              for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) Tv(i, r, c) = gt[i].T_enu_sensor(r, c);
              for (int k = 0; k < 3; ++k) vv(i, k) = gt[i].v_sensor_mps[k];
            }
            py::dict d;
            d["t_us"] = t;
            d["T_enu_sensor"] = T;
            d["v_sensor_mps"] = v;
            return d;
          },
          "Ground truth of applanix/radar_poses.csv as numpy arrays (empty without it).")
      .def(
          "__iter__", [](std::shared_ptr<Sequence> s) { return SequenceStream(std::move(s)); },
          "IMU samples and scans in time order, as Odometry takes them.");

  py::class_<SequenceStream>(m, "SequenceStream")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &SequenceStream::Next);

  m.def(
      "read_sequence",
      [](const std::string& path, const std::vector<std::string>& config_files) {
        return std::make_shared<Sequence>(path, config_files);
      },
      py::arg("path"), py::arg("config_files") = std::vector<std::string>{},
      "Opens a sequence folder. Iterating it yields ImuSample and RadarScan objects in time "
      "order.");

  py::class_<Odometry>(m, "Odometry",
                       "Streaming DRO / 3DRO odometry (include/threedro/odometry.hpp).")
      .def(py::init([](const std::vector<std::string>& config_files,
                       const std::map<std::string, std::string>& set,
                       const Eigen::Matrix3d& C_radar_imu, bool use_gyro,
                       const std::string& source) {
             OdometryConfig c;
             c.files = config_files;
             c.set = set;
             c.C_radar_imu = C_radar_imu;
             c.use_gyro = use_gyro;
             c.source = source;
             return std::make_unique<Odometry>(c);
           }),
           py::arg("config_files") = std::vector<std::string>{},
           py::arg("set") = std::map<std::string, std::string>{},
           py::arg("C_radar_imu") = Eigen::Matrix3d::Identity(), py::arg("use_gyro") = true,
           py::arg("source") = "odometry")
      .def_static(
          "for_sequence",
          [](const Sequence& seq, const std::vector<std::string>& config_files,
             const std::map<std::string, std::string>& set) {
            OdometryConfig c;
            c.files = config_files;
            c.set = set;
            c.use_gyro = !seq.imu().empty();
            if (c.use_gyro) c.C_radar_imu = seq.C_radar_imu();
            c.source = seq.name();
            return std::make_unique<Odometry>(c);
          },
          py::arg("sequence"), py::arg("config_files") = std::vector<std::string>{},
          py::arg("set") = std::map<std::string, std::string>{},
          "An Odometry set up for a sequence: its IMU rotation, the gyro when it has an IMU.")
      .def("add_imu", &Odometry::AddImu, py::arg("sample"),
           py::call_guard<py::gil_scoped_release>())
      .def("add_scan", &Odometry::AddScan, py::arg("scan"),
           py::call_guard<py::gil_scoped_release>())
      .def(
          "add",
          [](Odometry& o, py::object item) {
            if (py::isinstance<RadarScan>(item)) {
              const RadarScan& s = item.cast<const RadarScan&>();
              py::gil_scoped_release release;
              return o.AddScan(s);
            }
            return o.AddImu(item.cast<ImuSample>());
          },
          py::arg("item"), "add_scan or add_imu, by the item's type (a read_sequence item).")
      .def("finish", &Odometry::Finish, py::call_guard<py::gil_scoped_release>())
      .def("results", &Odometry::Results)
      .def(
          "trajectory",
          [](const Odometry& o) {
            const std::vector<StampedPose> poses = o.Trajectory();
            const auto n = static_cast<py::ssize_t>(poses.size());
            py::array_t<Time_us> t(n);
            py::array_t<double> T({n, py::ssize_t{4}, py::ssize_t{4}});
            auto tv = t.mutable_unchecked<1>();
            auto Tv = T.mutable_unchecked<3>();
            for (py::ssize_t i = 0; i < n; ++i) {
              tv(i) = poses[i].t_us;
              for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) Tv(i, r, c) = poses[i].T_k_0(r, c);
            }
            return py::make_tuple(t, T);
          },
          "(t_us, T_k_0) of every scan: the SE(3) trajectory as `threedro run` writes it.")
      .def("pose_at", &Odometry::PoseAt, py::arg("t_us"))
      .def("poses_at", &Odometry::PosesAt, py::arg("t_us"))
      .def_property_readonly("mode", &Odometry::mode)
      .def_property_readonly("mode_reason", &Odometry::mode_reason)
      .def("effective_config", &Odometry::EffectiveConfig);

  py::class_<KittiErrors>(m, "KittiErrors")
      .def_readonly("sequence", &KittiErrors::sequence)
      .def_readonly("t_err_percent", &KittiErrors::t_err_percent)
      .def_readonly("r_err_deg_per_100m", &KittiErrors::r_err_deg_per_100m)
      .def_readonly("num_segments", &KittiErrors::num_segments)
      .def("__repr__", [](const KittiErrors& e) {
        return "<KittiErrors " + e.sequence + ": " + std::to_string(e.t_err_percent) + " %, " +
               std::to_string(e.r_err_deg_per_100m) + " deg/100m>";
      });
  m.def(
      "evaluate",
      [](const std::string& pred_dir, const std::string& gt_root, const std::string& mode,
         const std::string& pairing, const std::string& gt_poses) {
        EvaluationOptions o;
        o.mode = mode;
        o.pairing = pairing;
        o.gt_poses = gt_poses;
        return Evaluate(pred_dir, gt_root, o);
      },
      py::arg("pred_dir"), py::arg("gt_root"), py::arg("mode") = "se2", py::arg("pairing") = "time",
      py::arg("gt_poses") = "radar",
      "KITTI errors of every <sequence>.txt in pred_dir, as the Boreas devkit computes them; the "
      "last entry ('all') is the devkit's overall figure.");

  static const std::string simulate_doc =
      "simulate(out_dir, **keywords): writes a simulated Boreas-RT sequence folder, as `threedro "
      "simulate` with the flags of the same names (trajectory_csv is --trajectory); returns "
      "(scans, IMU samples). Keywords: " +
      SimulateKeywordList() + ". docs/python.md";
  m.def(
      "simulate",
      [](const std::string& out_dir, const py::kwargs& kwargs) {
        const SimulationOptions o = SimulationOptionsFromKeywords(kwargs);
        SimulationSummary s;
        {
          py::gil_scoped_release release;
          s = Simulate(o, out_dir);
        }
        return py::make_tuple(s.num_scans, s.num_imu_samples);
      },
      py::arg("out_dir"), simulate_doc.c_str());
}
