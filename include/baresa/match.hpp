#pragma once
// Umbrella header of the match component: every public header of src/match/.
#include <baresa/match/match_folder.hpp>
#include <baresa/match/match_report.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/match/parametrization.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/path_preconditioner.hpp>
#include <baresa/match/path_problem.hpp>
#include <baresa/match/path_resample.hpp>
#include <baresa/match/path_solver.hpp>
#include <baresa/match/rigid_alignment.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/match/shooting.hpp>
#include <baresa/match/stage.hpp>
