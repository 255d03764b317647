#pragma once
// Umbrella header of the scan component: every public header of src/scan/.
#include <baresa/scan/marching_tetrahedra.hpp>
#include <baresa/scan/mesh_cleanup.hpp>
#include <baresa/scan/remesh.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/scan/scan_view.hpp>
#include <baresa/scan/surface_bvh.hpp>
#include <baresa/scan/surface_distances.hpp>
