#pragma once
// Umbrella header of the eval component: every public header of src/eval/.
#include <baresa/eval/metrics.hpp>
