#include <iostream>

#include "apps/command.hpp"

namespace {

int RunVersion() {
  std::cout << "threedro " << THREEDRO_VERSION << "\n";
  return 0;
}

}  // namespace

THREEDRO_REGISTER_COMMAND("version", "print the version", "", {}, RunVersion);
