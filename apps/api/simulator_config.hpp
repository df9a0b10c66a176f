// The one mapping of threedro::SimulationOptions onto core::sim::SimulatorConfig:
// threedro::Simulate (and the Python module through it) and `threedro simulate` build their config
// here, so a preset and the options over it mean the same everywhere.
#pragma once

#include "core/sim/simulator.hpp"
#include "threedro/simulation.hpp"

namespace threedro::api {

// The sensor-error preset, then every sensor error that is set; the realism preset, then every
// realism part that is set. Throws core::ConfigError naming the option (as its flag) for an
// unknown preset name, a negative time, a count or probability out of range, or a non-finite
// number; the simulator checks every range when it builds the simulation.
core::sim::SimulatorConfig ToSimulatorConfig(const SimulationOptions& options);

}  // namespace threedro::api
