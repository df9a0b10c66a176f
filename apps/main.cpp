// `threedro <command> [flags]`: dispatches to the registered subcommands.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "apps/command.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace threedro::apps {

std::vector<Command>& Commands() {
  static std::vector<Command> commands;
  return commands;
}

CommandRegistrar::CommandRegistrar(Command c) {
  auto& all = Commands();
  all.push_back(std::move(c));
  std::sort(all.begin(), all.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
}

namespace {

void PrintOverview() {
  std::cout << "threedro " << THREEDRO_VERSION
            << ": direct radar odometry (DRO / 3DRO) for Navtech radars plus a gyroscope.\n\n"
            << "usage: threedro <command> [--flag=value ...]\n"
            << "       threedro <command> --help\n\ncommands:\n";
  size_t width = 4;
  for (const auto& c : Commands()) width = std::max(width, c.name.size());
  std::cout << "  " << std::string("help") << std::string(width - 4 + 2, ' ')
            << "list the commands\n";
  for (const auto& c : Commands()) {
    std::cout << "  " << c.name << std::string(width - c.name.size() + 2, ' ') << c.summary
              << "\n";
  }
}

void PrintCommandHelp(const Command& c) {
  std::cout << "usage: threedro " << c.name << " " << c.usage << "\n\n" << c.summary << "\n";
  if (c.flags.empty()) return;
  std::cout << "\nflags:\n";
  for (const auto& name : c.flags) {
    gflags::CommandLineFlagInfo info;
    if (!gflags::GetCommandLineFlagInfo(name.c_str(), &info)) continue;
    std::cout << "  --" << info.name << " (" << info.type << ", default "
              << (info.default_value.empty() ? "\"\"" : info.default_value) << ")\n      "
              << info.description << "\n";
  }
}

}  // namespace
}  // namespace threedro::apps

int main(int argc, char** argv) {
  using threedro::apps::Commands;
#if defined(__GLIBC__)
  // One malloc arena for the whole process. With --threads 2 the look-ahead worker allocates the
  // next scan's buffers that the main thread frees, and a second arena kept ~43 MB of freed
  // blocks resident (peak RSS 402 -> 358 MB on 240 scans of 400 x 6848, same speed: the threads
  // allocate a few large blocks per scan, so they rarely meet at the lock). docs/performance.md.
  mallopt(M_ARENA_MAX, 1);
#endif
  FLAGS_logtostderr = true;
  FLAGS_colorlogtostderr = false;
  google::InitGoogleLogging(argv[0]);

  if (argc < 2 || !std::strcmp(argv[1], "help") || !std::strcmp(argv[1], "--help") ||
      !std::strcmp(argv[1], "-h")) {
    if (argc >= 3 && !std::strcmp(argv[1], "help")) {
      for (const auto& c : Commands()) {
        if (c.name == argv[2]) {
          threedro::apps::PrintCommandHelp(c);
          return 0;
        }
      }
    }
    threedro::apps::PrintOverview();
    return argc < 2 ? 1 : 0;
  }
  const std::string name = argv[1];
  const auto it = std::find_if(Commands().begin(), Commands().end(),
                               [&](const auto& c) { return c.name == name; });
  if (it == Commands().end()) {
    std::cerr << "threedro: unknown command '" << name << "' (see `threedro help`)\n";
    return 2;
  }
  for (int i = 2; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h") ||
        !std::strcmp(argv[i], "-help")) {
      threedro::apps::PrintCommandHelp(*it);
      return 0;
    }
  }
  // Drop the command name so gflags sees only flags; reject stray positional arguments.
  std::vector<char*> args;
  args.push_back(argv[0]);
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  int n = static_cast<int>(args.size());
  char** p = args.data();
  gflags::ParseCommandLineFlags(&n, &p, /*remove_flags=*/true);
  if (n > 1) {
    std::cerr << "threedro " << name << ": unexpected argument '" << p[1]
              << "' (flags are --name=value; see `threedro " << name << " --help`)\n";
    return 2;
  }
  try {
    return it->run();
  } catch (const std::exception& e) {
    std::cerr << "threedro " << name << ": error: " << e.what() << "\n";
    return 2;
  }
}
