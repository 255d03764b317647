#pragma once
// Umbrella header of the varifold component: every public header of src/varifold/.
#include <baresa/varifold/face_samples.hpp>
#include <baresa/varifold/varifold.hpp>
