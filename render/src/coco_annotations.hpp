#pragma once
// COCO instance annotations of what render writes (private to render/src): one image per frame or
// tray photo, one category ("fragment"), one annotation per fragment visible in the image's id mask
// — its RLE (core/coco_rle.hpp, compressed counts), bbox, area, iscrowd 0 — with crushlab's own
// fields beside COCO's: the fragment's id (its value in the mask PNG), sieve size, mass. Written from
// the truth mask itself, so every RLE decodes to exactly the pixels of that id in the mask.
// Format: cocodataset.org, "Data format" (object detection) — what BlenderProc and Kubric write and
// pycocotools, Detectron2 and MMDetection read.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace crushlab::render::run_parts {

class CocoAnnotations {
 public:
  explicit CocoAnnotations(std::string description);

  // `id_mask` CV_16UC1 (0 = nothing, else the fragment id); `fragments` the truth records (id,
  // sieve_size_m, mass_kg) of at least every id in the mask; `extra` merged into the image entry.
  void add_image(const std::string& file_name, const std::string& mask_name, const cv::Mat& id_mask, const nlohmann::json& fragments,
                 const nlohmann::json& extra = nlohmann::json::object());

  // annotations.coco.json, written atomically.
  void write(const std::filesystem::path& file) const;

 private:
  nlohmann::json images_ = nlohmann::json::array(), annotations_ = nlohmann::json::array();
  std::string description_;
};

}  // namespace crushlab::render::run_parts
