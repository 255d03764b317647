#pragma once
// The library's OutputFolder (core/output_folder.hpp) under the CLI's namespace.
#include <baresa/core/output_folder.hpp>

namespace baresa::cli {
using baresa::OutputFolder;
}  // namespace baresa::cli
