#include "grpc_common.h"

#include "locomem/status.h"
#include "locomem/transport/grpc_status.h"

namespace locomem::loadgen::internal {

std::shared_ptr<grpc::Channel> MakeChannel(const Target& target, int index) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  args.SetMaxSendMessageSize(64 << 20);
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  args.SetInt("locomem.loadgen.channel_index", index);
  return grpc::CreateCustomChannel(target.address(), grpc::InsecureChannelCredentials(), args);
}

Status WaitConnected(const std::vector<std::shared_ptr<grpc::Channel>>& channels, const Target& target,
                     std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::system_clock::now() + timeout;
  for (const auto& ch : channels) {
    if (!ch->WaitForConnected(deadline)) {
      return Unavailable("cannot connect to " + target.address() + " within " +
                         std::to_string(timeout.count()) + " ms (is the server running?)");
    }
  }
  return Status::Ok();
}

void FillRequest(const EventData& event, const DriverOptions& options, v1::PredictRequest& request) {
  request.set_session_id(event.session_id);
  request.set_event_id(event.event_id);
  request.set_timestamp(event.timestamp);
  if (event.item->audio.empty()) {
    request.set_command(event.item->command);
  } else {
    request.set_audio(event.item->audio);
  }
  request.set_grid(event.item->grid);
  if (!options.ns.empty()) request.set_namespace_(options.ns);
  if (!options.backend.empty()) request.set_backend(options.backend);
  if (options.condition) {
    switch (*options.condition) {
      case Condition::kNoMem:
        request.set_condition(v1::NO_MEM);
        break;
      case Condition::kStmOnly:
        request.set_condition(v1::STM_ONLY);
        break;
      case Condition::kStmLtm:
        request.set_condition(v1::STM_LTM);
        break;
    }
  }
}

Outcome OutcomeOf(const v1::PredictResult& result) {
  Outcome o;
  if (result.has_error() && result.error().code() != 0) {
    o.error = result.error().status().empty()
                  ? std::string(StatusCodeName(static_cast<StatusCode>(result.error().code())))
                  : result.error().status();
    o.message = result.error().message();
    return o;
  }
  o.ok = true;
  o.degraded = result.degraded();
  o.refined = result.refined();
  return o;
}

Outcome OutcomeOf(const grpc::Status& status) {
  Outcome o;
  if (status.ok()) {
    o.ok = true;
    return o;
  }
  o.error = std::string(StatusCodeName(transport::FromGrpcStatus(status).code()));
  o.message = status.error_message();
  return o;
}

}  // namespace locomem::loadgen::internal
