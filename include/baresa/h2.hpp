#pragma once
// Umbrella header of the h2 component: every public header of src/h2/.
#include <baresa/h2/h2_json.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/h2/h2_reference.hpp>
#include <baresa/h2/mesh_connectivity.hpp>
