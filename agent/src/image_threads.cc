#include "locomem/agent/image_threads.h"

#include <opencv2/core/utility.hpp>
#include <string>

namespace locomem::agent {

Status SetImageLibraryThreads(int threads) {
  if (threads < 1 || threads > 256)
    return InvalidArgument("image threads: " + std::to_string(threads) + " is outside [1, 256]");
  cv::setNumThreads(threads);
  return Status::Ok();
}

int ImageLibraryThreads() {
  return cv::getNumThreads();
}

}  // namespace locomem::agent
