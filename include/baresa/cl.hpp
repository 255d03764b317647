#pragma once
// Umbrella header of the cl component: every public header of src/cl/.
#include <baresa/cl/compute_choice.hpp>
#include <baresa/cl/context.hpp>
#include <baresa/cl/device.hpp>
#include <baresa/cl/error.hpp>
#include <baresa/cl/handle.hpp>
