#pragma once
// Umbrella header of the render component: every public header of src/render/.
#include <baresa/render/image.hpp>
#include <baresa/render/render.hpp>
#include <baresa/render/scalar_coloring.hpp>
