#include "synthetic_frames.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace locomem::local_test {

cv::Mat TexturedScene(int width, int height, unsigned seed) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(110, 110, 110));
  cv::RNG rng(seed);
  for (int i = 0; i < 400; ++i) {
    const cv::Point p(rng.uniform(0, width), rng.uniform(0, height));
    const cv::Size s(rng.uniform(4, 30), rng.uniform(4, 30));
    const cv::Scalar c(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255));
    if (i % 2 == 0) {
      cv::rectangle(img, cv::Rect(p, s), c, cv::FILLED);
    } else {
      cv::circle(img, p, s.width / 2 + 2, c, cv::FILLED);
    }
  }
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0);
  return img;
}

agent::Frames CropSequence(const cv::Mat& scene, int x0, int y0, int dx, int dy, int side) {
  agent::Frames f;
  for (int i = 0; i < agent::kFrameCount; ++i) {
    f.frames[static_cast<std::size_t>(i)] = scene(cv::Rect(x0 + i * dx, y0 + i * dy, side, side)).clone();
  }
  return f;
}

agent::Frames HorizontalRungs(int side, int period) {
  cv::Mat img(side, side, CV_8UC3, cv::Scalar(120, 120, 120));
  for (int y = period / 2; y < side; y += period) {
    cv::rectangle(img, cv::Rect(side / 6, y, side * 2 / 3, std::max(2, period / 4)),
                  cv::Scalar(230, 230, 230), cv::FILLED);
  }
  // Two side rails.
  cv::rectangle(img, cv::Rect(side / 6 - 4, 0, 4, side), cv::Scalar(200, 200, 200), cv::FILLED);
  cv::rectangle(img, cv::Rect(side * 5 / 6, 0, 4, side), cv::Scalar(200, 200, 200), cv::FILLED);
  agent::Frames f;
  for (auto& m : f.frames) m = img.clone();
  return f;
}

agent::Frames LowCeiling(int side) {
  const cv::Mat floor = TexturedScene(side, side, 7);
  agent::Frames f;
  for (int i = 0; i < agent::kFrameCount; ++i) {
    cv::Mat img = floor.clone();
    cv::rectangle(img, cv::Rect(0, 0, side, side / 2), cv::Scalar(15, 15, 15), cv::FILLED);
    // Yellow/black diagonal hazard stripes on a beam in the upper field.
    const int beam_y = side / 8, beam_h = side / 5;
    for (int x = -side; x < 2 * side; x += 24) {
      std::vector<cv::Point> poly = {{x + i, beam_y},
                                     {x + 12 + i, beam_y},
                                     {x + 12 + i + beam_h, beam_y + beam_h},
                                     {x + i + beam_h, beam_y + beam_h}};
      cv::fillConvexPoly(img, poly, cv::Scalar(0, 215, 255));  // BGR yellow
    }
    f.frames[static_cast<std::size_t>(i)] = img;
  }
  return f;
}

agent::Frames BoxAhead(int side, const BoxScene& scene) {
  const cv::Scalar cardboard(70, 120, 175), cardboard_edge(45, 80, 120);  // BGR
  cv::Mat floor(side, side, CV_8UC3, scene.tan_floor ? cardboard : cv::Scalar(95, 95, 95));
  if (scene.coloured_floor) {
    cv::RNG rng(3);
    for (int y = 0; y < side; y += 12)
      for (int x = 0; x < side; x += 12)
        cv::rectangle(floor, cv::Rect(x, y, 12, 12),
                      cv::Scalar(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255)), cv::FILLED);
  } else if (!scene.tan_floor) {
    for (int x = 0; x < side; x += 9) cv::line(floor, {x, 0}, {x, side}, cv::Scalar(140, 140, 140), 2);
    for (int y = 0; y < side; y += 23) cv::line(floor, {0, y}, {side, y}, cv::Scalar(125, 125, 125), 1);
  }
  agent::Frames f;
  for (int i = 0; i < agent::kFrameCount; ++i) {
    cv::Mat img = floor.clone();
    if (scene.plank) {
      // Wide at the feet, narrowing into the distance, as perspective draws it.
      const std::vector<cv::Point> poly = {{side * 45 / 100, side / 10},
                                           {side * 55 / 100, side / 10},
                                           {side * 70 / 100, side},
                                           {side * 30 / 100, side}};
      cv::fillConvexPoly(img, poly, cardboard);
    } else if (i < scene.frames_with_box) {
      const double h = side * (0.13 + 0.012 * i);
      const double w = h * scene.w_over_h;
      const double cy = scene.at_bottom ? side - h / 2 : side * (0.62 + 0.025 * i);
      const cv::Rect box(static_cast<int>(scene.centre_x * side - w / 2), static_cast<int>(cy - h / 2),
                         static_cast<int>(w), static_cast<int>(h));
      if (scene.l_shape) {
        const int bar = std::max(2, box.height / 6);
        cv::rectangle(img, cv::Rect(box.x, box.y, bar, box.height), cardboard, cv::FILLED);
        cv::rectangle(img, cv::Rect(box.x, box.y + box.height - bar, box.width, bar), cardboard, cv::FILLED);
      } else {
        cv::rectangle(img, box, cardboard, cv::FILLED);
        cv::rectangle(img, box, cardboard_edge, 2);
      }
    }
    f.frames[static_cast<std::size_t>(i)] = img;
  }
  return f;
}

std::string EncodeGridJpeg(const agent::Frames& frames) {
  const cv::Mat grid = agent::ComposeGrid(frames);
  std::vector<unsigned char> buf;
  cv::imencode(".jpg", grid, buf, {cv::IMWRITE_JPEG_QUALITY, 92});
  return std::string(buf.begin(), buf.end());
}

}  // namespace locomem::local_test
