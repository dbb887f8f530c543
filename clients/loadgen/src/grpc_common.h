// Shared pieces of the two gRPC drivers.
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "locomem/loadgen/driver.h"
#include "locomem/v1/prediction.grpc.pb.h"

namespace locomem::loadgen::internal {

/// A channel with its own TCP connection (`index` keeps gRPC from sharing
/// subchannels between our channels) and limits large enough for grids.
std::shared_ptr<grpc::Channel> MakeChannel(const Target& target, int index);

/// Waits for every channel to be connected; UNAVAILABLE naming the target otherwise.
Status WaitConnected(const std::vector<std::shared_ptr<grpc::Channel>>& channels, const Target& target,
                     std::chrono::milliseconds timeout);

/// Fills a PredictRequest for `event` with the options' namespace/backend/condition.
void FillRequest(const EventData& event, const DriverOptions& options, v1::PredictRequest& request);

/// The Outcome of an answered event.
Outcome OutcomeOf(const v1::PredictResult& result);
/// The Outcome of a failed call.
Outcome OutcomeOf(const grpc::Status& status);

}  // namespace locomem::loadgen::internal
