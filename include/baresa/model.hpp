#pragma once
// Umbrella header of the model component: every public header of src/model/.
#include <baresa/model/direct_bases.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/gaussian_mixture.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/tangent_pca.hpp>
#include <baresa/model/training.hpp>
#include <baresa/model/training_data.hpp>
#include <baresa/model/transfer.hpp>
