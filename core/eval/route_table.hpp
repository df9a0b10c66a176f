// Which route a sequence was driven on, for per-route averages (the 3DRO paper groups Boreas-RT's
// sequences into nine routes). The table ships as data/routes/boreas_rt_routes.csv.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace threedro::core {

struct RouteTable {
  std::map<std::string, std::string> route_of_sequence;
  std::vector<std::string> routes;  // distinct routes in the order the file lists them

  // The route of `sequence`, or "unknown".
  std::string RouteOf(const std::string& sequence) const;
};

// CSV with header `sequence,route`; lines starting with '#' and blank lines are skipped.
// Throws DataError (file:line) on a missing file, wrong header, wrong field count, empty field
// or a sequence listed twice.
RouteTable ReadRouteTable(const std::string& path);

}  // namespace threedro::core
