// The prediction service's own request parsing: what a malformed request is told.
#include "locomem/prediction/request_decoding.h"

#include <google/protobuf/descriptor.pb.h>
#include <gtest/gtest.h>

#include "locomem/v1/prediction.pb.h"

namespace locomem::prediction {
namespace {

grpc::ByteBuffer BufferOf(const std::string& bytes) {
  grpc::Slice slice(bytes);
  return grpc::ByteBuffer(&slice, 1);
}

// Serialises with the bytes of `command` as given (protobuf's C++ serialiser
// logs invalid UTF-8 but writes it, as a C++ client would).
std::string RequestBytesWithCommand(const std::string& command) {
  v1::PredictRequest r;
  r.set_session_id("worker-1");
  r.set_command(command);
  r.set_timestamp(4.5);
  return r.SerializeAsString();
}

TEST(RequestDecoding, AValidRequestDecodesToTheSameMessage) {
  v1::PredictRequest sent;
  sent.set_session_id("worker-1");
  sent.set_command("I'm climbing down this ladder");
  sent.add_frames("\x89PNG");
  auto buffer = BufferOf(sent.SerializeAsString());
  v1::PredictRequest got;
  got.set_event_id("left over from a previous use");
  ASSERT_TRUE(DecodeRequest(buffer, got).ok());
  EXPECT_EQ(got.SerializeAsString(), sent.SerializeAsString());
}

TEST(RequestDecoding, InvalidUtf8NamesTheFieldAndTheByte) {
  auto buffer = BufferOf(RequestBytesWithCommand("go \xC3\x28 up"));
  v1::PredictRequest got;
  const Status s = DecodeRequest(buffer, got);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "command is not valid UTF-8 (at byte 3)");
  // What is readable is kept, to echo in the error; the bad field is not.
  EXPECT_EQ(got.session_id(), "worker-1");
  EXPECT_EQ(got.timestamp(), 4.5);
  EXPECT_TRUE(got.command().empty());
}

TEST(RequestDecoding, ABufferOfManySlicesIsReadWhole) {
  const std::string bytes = RequestBytesWithCommand("up \xFF");
  const std::size_t half = bytes.size() / 2;
  grpc::Slice parts[] = {grpc::Slice(bytes.substr(0, half)), grpc::Slice(bytes.substr(half))};
  grpc::ByteBuffer buffer(parts, 2);
  v1::PredictRequest got;
  EXPECT_EQ(DecodeRequest(buffer, got).message(), "command is not valid UTF-8 (at byte 3)");
}

TEST(RequestDecoding, BytesThatAreNoMessageSaySo) {
  auto buffer = BufferOf(std::string("\xff\xff\xff\xff\xff\x0f", 6));
  v1::PredictRequest got;
  const Status s = DecodeRequest(buffer, got);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("not a valid locomem.v1.PredictRequest protobuf message"), std::string::npos)
      << s.message();
}

TEST(RequestDecoding, NestedMessagesAreNamedWithTheirPath) {
  // A descriptor message nests FieldDescriptorProto in DescriptorProto: field
  // 2 of DescriptorProto ("field"), whose field 1 is the string "name".
  google::protobuf::DescriptorProto outer;
  outer.set_name("Outer");
  outer.add_field()->set_name("bad \xFF name");
  const Status s =
      ExplainParseFailure(outer.SerializeAsString(), *google::protobuf::DescriptorProto::descriptor());
  EXPECT_EQ(s.message(), "field.name is not valid UTF-8 (at byte 4)");
}

}  // namespace
}  // namespace locomem::prediction
