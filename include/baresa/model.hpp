#pragma once
// Umbrella header of the model component: every public header of src/model/.
#include <baresa/model/latent_model.hpp>
#include <baresa/model/latent_shooting.hpp>
