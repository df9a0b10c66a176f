#include "apps/common_flags.hpp"

#include <filesystem>

DEFINE_string(out, "", "output folder (or file, where the command says so)");
DEFINE_string(sequence, "", "a Boreas / Boreas-RT sequence folder");
DEFINE_string(config, "", "YAML configuration file; flags override its values");
DEFINE_string(gt, "", "ground truth: a dataset root, or a sequence folder, as the command says");
DEFINE_string(mode, "", "mode; its values depend on the command");
DEFINE_string(csv, "", "also write the results as CSV to this file");
DEFINE_string(json, "", "also write the results as JSON to this file");
DEFINE_int32(threads, 1, "worker threads");
DEFINE_int32(seed, 1, "random seed (same seed, same bytes)");
DEFINE_bool(progress, true, "show a progress bar on stderr");
DEFINE_string(routes, "",
              "sequence -> route table (CSV `sequence,route`); default: the repository's "
              "data/routes/boreas_rt_routes.csv");
DEFINE_string(sequences, "",
              "comma-separated sequence names (batch also takes globs); default: all found");

namespace threedro::apps {

std::string RouteTablePath() {
  if (!FLAGS_routes.empty()) return FLAGS_routes;
  const std::filesystem::path def =
      std::filesystem::path(THREEDRO_SOURCE_DIR) / "data" / "routes" / "boreas_rt_routes.csv";
  return std::filesystem::exists(def) ? def.string() : std::string();
}

}  // namespace threedro::apps
