#include "coco_annotations.hpp"

#include <map>
#include <stdexcept>

#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/coco_rle.hpp"

namespace crushlab::render::run_parts {

CocoAnnotations::CocoAnnotations(std::string description) : description_(std::move(description)) {}

void CocoAnnotations::add_image(const std::string& file_name, const std::string& mask_name, const cv::Mat& id_mask, const nlohmann::json& fragments,
                                const nlohmann::json& extra) {
  CV_Assert(id_mask.type() == CV_16UC1 && id_mask.isContinuous());
  const int image_id = static_cast<int>(images_.size()) + 1;
  nlohmann::json image = {{"id", image_id}, {"file_name", file_name}, {"width", id_mask.cols}, {"height", id_mask.rows}, {"crushlab_mask", mask_name}};
  image.update(extra);
  images_.push_back(image);
  std::map<int, const nlohmann::json*> truth;
  int max_id = 0;
  for (const auto& f : fragments) {
    truth[f.at("id").get<int>()] = &f;
    max_id = std::max(max_id, f.at("id").get<int>());
  }
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(id_mask, &lo, &hi);
  if (hi > max_id) throw std::logic_error("render: the id mask holds a fragment the truth does not list");
  const std::vector<core::coco::Rle> rle = core::coco::encode_labels(id_mask.ptr<std::uint16_t>(), id_mask.rows, id_mask.cols, max_id);
  for (const auto& [id, f] : truth) {
    const std::uint64_t area = core::coco::area(rle[id]);
    if (area == 0) continue;  // not in view
    const std::array<double, 4> box = core::coco::bbox(rle[id]);
    annotations_.push_back({{"id", annotations_.size() + 1},
                            {"image_id", image_id},
                            {"category_id", 1},
                            {"segmentation", {{"size", {id_mask.rows, id_mask.cols}}, {"counts", core::coco::to_string(rle[id].counts)}}},
                            {"area", area},
                            {"bbox", box},
                            {"iscrowd", 0},
                            {"crushlab_id", id},
                            {"sieve_size_mm", 1e3 * f->at("sieve_size_m").get<double>()},
                            {"mass_kg", f->at("mass_kg")}});
  }
}

void CocoAnnotations::write(const std::filesystem::path& file) const {
  const nlohmann::json j = {{"info", {{"description", description_}, {"version", "1.0"}, {"contributor", "crushlab render"}}},
                            {"licenses", nlohmann::json::array()},
                            {"images", images_},
                            {"annotations", annotations_},
                            {"categories", {{{"id", 1}, {"name", "fragment"}, {"supercategory", "rock"}}}}};
  write_json_atomic(file, j);
}

}  // namespace crushlab::render::run_parts
