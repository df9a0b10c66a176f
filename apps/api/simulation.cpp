// threedro::Simulate over core::sim::SimulateSequence, with the config `threedro simulate` builds
// (apps/api/simulator_config.hpp).
#include "threedro/simulation.hpp"

#include "apps/api/api_errors.hpp"
#include "apps/api/simulator_config.hpp"
#include "core/sim/simulator.hpp"

namespace threedro {

SimulationSummary Simulate(const SimulationOptions& options, const std::string& out_dir) {
  return api::Translate([&] {
    const core::sim::SimulationSummary s =
        core::sim::SimulateSequence(api::ToSimulatorConfig(options), out_dir);
    return SimulationSummary{s.num_scans, s.num_imu_samples};
  });
}

}  // namespace threedro
