#pragma once
// The picture of each path folder (model/path_folder.hpp): what interpolate, extrapolate,
// transfer and generate draw, so every front-end that writes such a folder draws the same.
// Names are the inputs' paths (their file names are shown).
#include <baresa/model/path_folder.hpp>
#include <string>

namespace baresa {

// interpolate's strip.png: every point of the path from A to B, "geodesic" or "straight
// line", the ends marked A and B.
PathPicture interpolation_picture(const std::string& a, const std::string& b, int points, bool linear);

// extrapolate's strip.png: every frame in one shared frame, frame 0 marked A, frame 1 B; the
// title says the K steps asked for (`frames` may be fewer when the path stopped early).
PathPicture extrapolation_picture(const std::string& a, const std::string& b, int frames, int steps);

// transfer's strip.png: at most about 8 evenly spaced frames of the transferred motion.
PathPicture transfer_picture(const std::string& target, int frames);

// generate's contact_sheet.png: the bodies on a near-square grid, each labelled.
PathPicture generation_picture(int count);

}  // namespace baresa
