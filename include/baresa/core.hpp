#pragma once
// Umbrella header of the core component: every public header of src/core/.
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/backend.hpp>
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/core/mesh_checks.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/mesh_path_io.hpp>
#include <baresa/core/mesh_report.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/core/option_range.hpp>
#include <baresa/core/output_folder.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/core/unfinished_outputs.hpp>
#include <baresa/core/utc_time.hpp>
