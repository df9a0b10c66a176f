#include "core/eval/route_table.hpp"

#include <algorithm>
#include <fstream>

#include "core/error.hpp"

namespace threedro::core {

namespace {

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

}  // namespace

std::string RouteTable::RouteOf(const std::string& sequence) const {
  const auto it = route_of_sequence.find(sequence);
  return it == route_of_sequence.end() ? "unknown" : it->second;
}

RouteTable ReadRouteTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DataError(path, 0, "cannot open the route table");
  RouteTable table;
  std::string line;
  long line_no = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    if (!header_seen) {
      if (t != "sequence,route") {
        throw DataError(path, line_no, "expected the header 'sequence,route', got '" + t + "'");
      }
      header_seen = true;
      continue;
    }
    const auto comma = t.find(',');
    if (comma == std::string::npos || t.find(',', comma + 1) != std::string::npos) {
      throw DataError(path, line_no, "expected 2 fields 'sequence,route', got '" + t + "'");
    }
    const std::string seq = Trim(t.substr(0, comma));
    const std::string route = Trim(t.substr(comma + 1));
    if (seq.empty() || route.empty()) throw DataError(path, line_no, "empty sequence or route");
    if (!table.route_of_sequence.emplace(seq, route).second) {
      throw DataError(path, line_no, "sequence '" + seq + "' is listed twice");
    }
    if (std::find(table.routes.begin(), table.routes.end(), route) == table.routes.end()) {
      table.routes.push_back(route);
    }
  }
  if (!header_seen) throw DataError(path, 0, "empty route table (no 'sequence,route' header)");
  return table;
}

}  // namespace threedro::core
