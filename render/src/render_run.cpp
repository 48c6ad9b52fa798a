#include "crushlab/render/render_run.hpp"

#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/core/run_dir.hpp"
#include "crushlab/sim/scenario/scenario.hpp"
#include "run_parts.hpp"

namespace crushlab::render {

nlohmann::json render_run(const RenderRunOptions& opt) {
  core::require_complete_run(opt.run_dir);
  const auto scenario_file = opt.run_dir / "scenario.yaml";
  const sim::Scenario s = sim::load_scenario(scenario_file);
  const CameraRig rig = opt.rig ? *opt.rig : load_camera_rig(opt.camera_file);
  if (!s.particle.present) throw InputError(scenario_file.string(), 0, "cohesive_particle", "expected a run of the impact experiment");
  if (opt.look != "dem" && opt.look != "photo") throw InputError("--look", 0, "", "expected dem or photo, got '" + opt.look + "'");
  if (opt.scene != "flight" && opt.scene != "tray") throw InputError("--scene", 0, "", "expected flight or tray, got '" + opt.scene + "'");
  if (opt.layout != "rows" && opt.layout != "touching" && opt.layout != "scattered")
    throw InputError("--layout", 0, "", "expected rows, touching or scattered, got '" + opt.layout + "'");
  if (!opt.export_meshes.empty()) {
    mesh_extension(opt.export_meshes);  // refuses an unknown format
    if (opt.look != "photo") throw InputError("--export-meshes", 0, "", "expected --look photo (meshes are the photo look's rock pieces)");
  }
  core::prepare_out_dir(opt.out_dir, opt.replace_outputs);
  nlohmann::json summary = opt.scene == "tray" ? run_parts::render_tray(opt, s, rig) : run_parts::render_flight(opt, s, rig);
  write_json_atomic(opt.out_dir / "render.json", summary);
  return summary;
}

}  // namespace crushlab::render
