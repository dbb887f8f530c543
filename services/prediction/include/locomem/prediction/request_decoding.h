// Decoding of gRPC requests received as raw bytes, with a reason on failure.
//
// Protobuf refuses a message whose `string` field holds invalid UTF-8 (proto3
// defines them as UTF-8) and gRPC then answers INTERNAL with an empty message,
// before any service code runs. The prediction service receives its requests
// as bytes instead and parses them here, so that a client learns what is wrong:
// INVALID_ARGUMENT "command is not valid UTF-8 (at byte 4)". Pure functions,
// thread-safe.
#pragma once

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <grpcpp/support/byte_buffer.h>

#include <string_view>

#include "locomem/status.h"

namespace locomem::prediction {

/// Parses `bytes` into `out` (cleared first). On failure: INVALID_ARGUMENT
/// naming the string field that is not UTF-8 and the offset of its first bad
/// byte, or saying the bytes are not a `out`-typed message at all. After a
/// failure `out` holds the fields that could be read (the event's id, to echo
/// in an error), or nothing. `bytes` is consumed.
Status DecodeRequest(grpc::ByteBuffer& bytes, google::protobuf::Message& out);

/// Why `bytes` do not parse as `type` (the slow path of DecodeRequest, only
/// run after a failed parse). Nested messages are named "outer.inner".
Status ExplainParseFailure(std::string_view bytes, const google::protobuf::Descriptor& type);

}  // namespace locomem::prediction
