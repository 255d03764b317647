#pragma once
// The retrieval options shared by register, interpolate, extrapolate and transfer, parsed once
// and checked by the library (check_registration_options: points 2..100): --schedule
// NAME|FILE, --points N, --align none|rigid|similarity, --truncate/--dense, and the device of
// the common options.
#include <baresa/model/registration.hpp>

#include "cli/command.hpp"

namespace baresa::cli {

// --align none|rigid|similarity, one grammar for every command that aligns a mesh before it
// fits it (register and the retrieval commands: rigid; match and demo: none).
PreAlignment alignment_option(Args& args, const std::string& fallback);

// `points_name` is the option that sets the retrieval's path points ("--points" for
// register, "--retrieval-points" where --points means something else, "" where the command
// has no such option: register-sequence, whose frames are tied by the sequence's own path).
RegistrationOptions registration_options(Args& args, const CommonOptions& common,
                                         const std::string& points_name = "--points");

}  // namespace baresa::cli
