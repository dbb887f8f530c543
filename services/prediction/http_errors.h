// JSON error bodies for failures that the HTTP layer reports with a status
// outside services/common's Status -> HTTP table (415 unsupported media
// type, other statuses httplib chose itself). Same shape as
// service::ErrorJson: {"error":{"code":<http>,"status":"<NAME>","message":"..."}}.
#pragma once

#include <string>

#include "locomem/status.h"

namespace locomem::prediction {

std::string ErrorJsonWithHttpStatus(const Status& status, int http_status);

}  // namespace locomem::prediction
