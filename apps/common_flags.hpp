// Flags shared by several subcommands (gflags allows one definition per name per binary).
// Command-specific flags are defined in that command's own file.
#pragma once

#include <gflags/gflags.h>

DECLARE_string(out);
DECLARE_string(sequence);
DECLARE_string(sequences);
DECLARE_string(routes);
DECLARE_string(config);
DECLARE_string(gt);
DECLARE_string(mode);
DECLARE_string(csv);
DECLARE_string(json);
DECLARE_int32(threads);
DECLARE_int32(seed);
DECLARE_bool(progress);

#include <string>

namespace threedro::apps {

// --routes, else the repository's data/routes/boreas_rt_routes.csv; empty when neither exists.
std::string RouteTablePath();

}  // namespace threedro::apps
