#include "apps/common_flags.hpp"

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
DEFINE_string(sequences, "",
              "comma-separated sequence names (batch also takes globs); default: all found");
