#include <algorithm>
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/error.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/makehuman.hpp>
#include <baresa/synth/mannequin.hpp>

namespace baresa::synth {

std::vector<std::string> BodySource::motion_names() const {
  return mannequin ? mannequin_motion_names() : makehuman_motion_names(spec);
}

std::vector<std::string> BodySource::motion_selection(const std::string& spec_text) const {
  if (spec_text.empty() || spec_text == "all") return motion_names();
  if (spec_text == "train" || spec_text == "test")
    return mannequin ? mannequin_motion_split(spec_text) : makehuman_motion_split(spec, spec_text);
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= spec_text.size()) {
    const std::size_t comma = std::min(spec_text.find(',', start), spec_text.size());
    const std::string name = spec_text.substr(start, comma - start);
    if (!name.empty()) out.push_back(name);
    start = comma + 1;
  }
  if (out.empty()) throw InputError("motions: empty list");
  const auto names = motion_names();
  for (const auto& n : out)
    if (std::find(names.begin(), names.end(), n) == names.end()) motion(n, 60.0, 1);  // throws, listing the known names
  return out;
}

Motion BodySource::motion(const std::string& name, double fps, int frames) const {
  const auto names = motion_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError((mannequin ? std::string("mannequin") : spec) + ": no motion named '" + name +
                     "' (known: " + list + ")");
  }
  if (mannequin) return mannequin_motion(model, name, fps, frames);
  return resample(load_makehuman_motion(spec, name, model.num_joints()), fps, frames);
}

BodySource open_body(const std::string& spec, bool low_resolution, int resolution) {
  BodySource s;
  s.spec = spec;
  if (spec == "mannequin") {
    if (low_resolution) throw InputError("low-resolution bodies exist for MakeHuman-format directories only");
    s.model = make_mannequin({resolution});
    s.mannequin = true;
  } else {
    s.model = load_makehuman(spec, low_resolution);
    s.mannequin = false;
  }
  return s;
}

Eigen::VectorXd sample_shape(DeterministicRandom& rng, int num_shapes, double limit) {
  Eigen::VectorXd c(num_shapes);
  for (int k = 0; k < num_shapes; ++k) c[k] = std::max(-limit, std::min(limit, rng.normal()));
  return c;
}

}  // namespace baresa::synth
