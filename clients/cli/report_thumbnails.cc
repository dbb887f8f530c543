#include "report_thumbnails.h"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "decision_report_chart.h"
#include "locomem/digest.h"
#include "locomem/memory/decision_inputs.h"

namespace locomem::cli {

Result<ReportThumbnail> MakeThumbnail(const std::string& grid, int width) {
  ReportThumbnail t;
  // Nine JPEG frames sent one by one are kept one after another: libjpeg
  // decodes the first and stops at its end marker.
  const bool frames = grid.find("\xff\xd9\xff\xd8") != std::string::npos;
  t.caption = frames ? "frame 1 of 9" : "the 3x3 grid";
  const std::vector<uchar> bytes(grid.begin(), grid.end());
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty() || image.cols < 1 || image.rows < 1)
    return InvalidArgument("the kept grid does not decode as an image");
  const int height = std::max(1, static_cast<int>(static_cast<double>(image.rows) * width / image.cols));
  cv::Mat small;
  cv::resize(image, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  std::vector<uchar> jpeg;
  if (!cv::imencode(".jpg", small, jpeg, {cv::IMWRITE_JPEG_QUALITY, 70}))
    return Internal("the thumbnail could not be encoded");
  t.jpeg.assign(jpeg.begin(), jpeg.end());
  return t;
}

Status ReadThumbnails(memory::DecisionLog& log, ReportInput& in) {
  std::vector<const memory::DecisionRecord*> order;
  for (const auto& r : in.records) order.push_back(&r);
  std::stable_sort(order.begin(), order.end(),
                   [](const memory::DecisionRecord* a, const memory::DecisionRecord* b) {
                     const bool fa = report_detail::FlagsOf(*a).Any(), fb = report_detail::FlagsOf(*b).Any();
                     if (fa != fb) return fa;
                     return a->capture_time < b->capture_time;
                   });
  for (const memory::DecisionRecord* r : order) {
    if (r->grid_sha256.empty()) continue;
    auto kept = log.Inputs(r->ns, r->event_id);
    if (!kept.ok()) {
      if (kept.status().code() == StatusCode::kNotFound) continue;
      return kept.status();
    }
    if (in.thumbnails.size() >= kReportMaxThumbnails) {
      ++in.thumbnails_left_out;
      continue;
    }
    ReportThumbnail t;
    if (Sha256Hex(kept->grid) != r->grid_sha256) {
      t.altered = true;
    } else if (auto made = MakeThumbnail(kept->grid); made.ok()) {
      t = std::move(made).value();
    } else {
      t.caption = made.status().message();
    }
    in.thumbnails.emplace(r->event_id, std::move(t));
  }
  return Status::Ok();
}

}  // namespace locomem::cli
