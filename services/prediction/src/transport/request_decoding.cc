#include "locomem/prediction/request_decoding.h"

#include <google/protobuf/unknown_field_set.h>
#include <grpcpp/support/proto_buffer_reader.h>

#include <string>
#include <vector>

#include "locomem/text.h"

namespace locomem::prediction {
namespace {

// Reads the message as bare (tag, value) pairs, which needs no UTF-8 check,
// and checks each string field against the descriptor. Returns OK when
// nothing is found (the caller then reports a generic failure).
Status FindBadString(std::string_view bytes, const google::protobuf::Descriptor& type,
                     const std::string& prefix, int depth) {
  google::protobuf::UnknownFieldSet fields;
  if (!fields.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return InvalidArgument(
        "the request is not a valid " + type.full_name() + " protobuf message (malformed wire format" +
        (prefix.empty() ? std::string() : " in " + prefix.substr(0, prefix.size() - 1)) + ")");
  }
  for (int i = 0; i < fields.field_count(); ++i) {
    const auto& field = fields.field(i);
    if (field.type() != google::protobuf::UnknownField::TYPE_LENGTH_DELIMITED) continue;
    const auto* descriptor = type.FindFieldByNumber(field.number());
    if (descriptor == nullptr) continue;
    const std::string name = prefix + descriptor->name();
    if (descriptor->type() == google::protobuf::FieldDescriptor::TYPE_STRING) {
      const std::size_t bad = text::FirstInvalidUtf8(field.length_delimited());
      if (bad != std::string_view::npos)
        return InvalidArgument(name + " is not valid UTF-8 (at byte " + std::to_string(bad) + ")");
    } else if (descriptor->type() == google::protobuf::FieldDescriptor::TYPE_MESSAGE && depth < 16) {
      // Depth bound: requests nest one level; a hostile message cannot make this recurse far.
      if (Status s =
              FindBadString(field.length_delimited(), *descriptor->message_type(), name + ".", depth + 1);
          !s.ok())
        return s;
    }
  }
  return Status::Ok();
}

// Fills `out` with the fields of `bytes` that are readable (drops string
// fields that are not UTF-8), so that an error can echo the event's id.
void KeepReadableFields(std::string_view bytes, google::protobuf::Message& out) {
  out.Clear();
  google::protobuf::UnknownFieldSet fields;
  if (!fields.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) return;
  google::protobuf::UnknownFieldSet kept;
  const auto& type = *out.GetDescriptor();
  for (int i = 0; i < fields.field_count(); ++i) {
    const auto& field = fields.field(i);
    const auto* descriptor = type.FindFieldByNumber(field.number());
    const bool bad_string = descriptor != nullptr &&
                            field.type() == google::protobuf::UnknownField::TYPE_LENGTH_DELIMITED &&
                            descriptor->type() == google::protobuf::FieldDescriptor::TYPE_STRING &&
                            text::FirstInvalidUtf8(field.length_delimited()) != std::string_view::npos;
    if (!bad_string) kept.AddField(field);
  }
  std::string readable;
  if (!kept.SerializeToString(&readable) || !out.ParseFromString(readable)) out.Clear();
}

}  // namespace

Status ExplainParseFailure(std::string_view bytes, const google::protobuf::Descriptor& type) {
  if (Status s = FindBadString(bytes, type, "", 0); !s.ok()) return s;
  return InvalidArgument("the request could not be parsed as a " + type.full_name() + " protobuf message");
}

Status DecodeRequest(grpc::ByteBuffer& bytes, google::protobuf::Message& out) {
  out.Clear();
  {
    grpc::ProtoBufferReader reader(&bytes);
    if (reader.status().ok() && out.ParseFromZeroCopyStream(&reader)) return Status::Ok();
  }
  // Slow path, malformed input only: look at the bytes once more to say why.
  std::vector<grpc::Slice> slices;
  if (!bytes.Dump(&slices).ok()) return InvalidArgument("the request could not be read");
  std::string flat;
  for (const auto& slice : slices) flat.append(reinterpret_cast<const char*>(slice.begin()), slice.size());
  KeepReadableFields(flat, out);
  return ExplainParseFailure(flat, *out.GetDescriptor());
}

}  // namespace locomem::prediction
