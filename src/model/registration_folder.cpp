#include <baresa/model/registration_folder.hpp>

#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/render/render.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace baresa {

namespace fs = std::filesystem;
using nlohmann::json;

std::string write_registration_folder(const std::string& dir, const LatentModel& model, const RegistrationResult& r,
                                      const RegistrationOptions& options, const LatentContext& context,
                                      const Mesh& scan, const std::string& scan_path, const std::string& model_path,
                                      bool png, const std::string& extra_json) {
  const fs::path d(dir);
  json files = json::array();
  const Mesh registered = r.registered_in_scan_frame();
  write_mesh((d / "registered.obj").string(), registered);
  files.push_back("registered.obj");
  write_code((d / "code.npy").string(), r.code);
  files.push_back("code.npy");
  if (r.refinement) {
    write_mesh((d / "refined.obj").string(), r.refined_in_scan_frame());
    files.push_back("refined.obj");
  }
  const SimilarityTransform back = r.scan_to_model.inverse();
  for (std::size_t i = 0; i < r.vertices.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "path_%02zu.obj", i);
    write_mesh((d / name).string(), Mesh{back.apply(r.vertices[i]), r.faces});
    files.push_back(name);
  }
  if (png) {
    // Left: the scan; right: the registration coloured by each vertex's distance to the scan
    // surface, in millimetres of the model's frame (colour bar 0 .. half the largest
    // distance, at least 5 mm). The distance to the scan, not to any truth: a body facing the
    // wrong way can still lie close to the scan's surface.
    const Mesh scan_m{r.scan_to_model.apply(scan.V), scan.F};
    const Eigen::VectorXd mm = 1e3 * distances_to_surface(r.vertices.back(), scan_m);
    RenderOptions ro;
    ro.width = 900;
    ro.height = 600;
    ro.view = "front";
    ro.colorbar = true;
    ro.colorbar_label = "distance to the scan, mm";
    const double hi = std::max(5.0, mm.size() && mm.maxCoeff() > 0 ? mm.maxCoeff() * 0.5 : 10.0);
    ro.colorbar_range = {0.0, hi};
    char title[256];
    std::snprintf(title, sizeof title, "%s: mean distance to the scan %.1f mm",
                  fs::path(scan_path).filename().string().c_str(), mm.size() ? mm.mean() : 0.0);
    ro.title = title;
    ro.column_labels = {"scan", "registration (colour: distance to the scan)"};
    write_png((d / "compare.png").string(),
              render({scan, registered}, ro, {VertexColors(), colormap(mm, 0.0, hi)}));
    files.push_back("compare.png");
  }
  json doc = {{"scan", scan_path}, {"model", model_path}};
  doc.update(json::parse(registration_report_json(model, r, options, context, scan)));
  doc.update(json::parse(extra_json));
  files.push_back("result.json");
  doc["files"] = files;
  write_file_atomically((d / "result.json").string(), doc.dump(2) + "\n");
  return doc.dump(2);
}

}  // namespace baresa
