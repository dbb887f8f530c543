#include "http_errors.h"

#include <nlohmann/json.hpp>

namespace locomem::prediction {

std::string ErrorJsonWithHttpStatus(const Status& status, int http_status) {
  nlohmann::json body = {{"error",
                          {{"code", http_status},
                           {"status", std::string(StatusCodeName(status.code()))},
                           {"message", status.message()}}}};
  // Invalid UTF-8 echoed from a client's input must not make the error itself fail.
  return body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace locomem::prediction
