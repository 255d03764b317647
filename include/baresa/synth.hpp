#pragma once
// Umbrella header of the synth component: every public header of src/synth/.
#include <baresa/synth/body_model.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/dataset_folders.hpp>
#include <baresa/synth/isosurface.hpp>
#include <baresa/synth/makehuman.hpp>
#include <baresa/synth/mannequin.hpp>
#include <baresa/synth/motion.hpp>
#include <baresa/synth/pose_sampler.hpp>
#include <baresa/synth/self_intersection.hpp>
#include <baresa/synth/skinning.hpp>
