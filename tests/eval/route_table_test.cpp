#include "core/eval/route_table.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
#include "tests/test_support.hpp"

namespace threedro::core {
namespace {

void WriteText(const std::filesystem::path& p, const std::string& s) { std::ofstream(p) << s; }

TEST(RouteTable, TheShippedTableHasSixtySequencesOnNineRoutes) {
  const std::string path = std::string(THREEDRO_SOURCE_DIR) + "/data/routes/boreas_rt_routes.csv";
  const RouteTable t = ReadRouteTable(path);
  EXPECT_EQ(t.route_of_sequence.size(), 60u);
  EXPECT_EQ(t.routes, (std::vector<std::string>{"suburbs", "industrial", "urban", "forest", "farm",
                                                "regional", "tunnel", "skyway", "freeway"}));
  // The kappa calibration sequence of the paper is a suburbs sequence.
  EXPECT_EQ(t.RouteOf("boreas-2024-12-03-12-54"), "suburbs");
  EXPECT_EQ(t.RouteOf("boreas-2021-09-02-11-42"), "unknown");
}

TEST(RouteTable, ReadsCommentsAndRejectsBadRows) {
  testing::TempDir dir;
  const auto p = dir.path() / "routes.csv";
  WriteText(p, "# comment\n\nsequence,route\nseq-a,alpha\nseq-b , beta\nseq-c,alpha\n");
  const RouteTable t = ReadRouteTable(p.string());
  EXPECT_EQ(t.RouteOf("seq-b"), "beta");
  EXPECT_EQ(t.routes, (std::vector<std::string>{"alpha", "beta"}));

  auto expect_error = [&](const std::string& text, const std::string& needle) {
    WriteText(p, text);
    try {
      ReadRouteTable(p.string());
      ADD_FAILURE() << "no error for: " << text;
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
  };
  expect_error("route,sequence\nx,y\n", ":1: expected the header");
  expect_error("sequence,route\na,b,c\n", ":2: expected 2 fields");
  expect_error("sequence,route\na,\n", ":2: empty");
  expect_error("sequence,route\na,x\na,y\n", ":3: sequence 'a' is listed twice");
  expect_error("# only a comment\n", "empty route table");
  EXPECT_THROW(ReadRouteTable((dir.path() / "missing.csv").string()), DataError);
}

}  // namespace
}  // namespace threedro::core
