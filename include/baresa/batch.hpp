#pragma once
// Umbrella header of the batch component: every public header of src/batch/.
#include <baresa/batch/batch.hpp>
