#pragma once
// Umbrella header of the eval component: every public header of src/eval/.
#include <baresa/eval/demo.hpp>
#include <baresa/eval/evaluation_run.hpp>
#include <baresa/eval/latent_methods.hpp>
#include <baresa/eval/line_chart.hpp>
#include <baresa/eval/metrics.hpp>
#include <baresa/eval/model_floor.hpp>
#include <baresa/eval/protocol.hpp>
#include <baresa/eval/report.hpp>
#include <baresa/eval/unseen_poses.hpp>
