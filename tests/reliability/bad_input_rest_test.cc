// Bad input over REST, table-driven: malformed JSON and multipart requests
// against the real locomem-prediction gateway. Each case must get its HTTP
// status, the one JSON error shape with its canonical status name, and a
// message that names the problem; afterwards both services are up and
// STM/LTM are exactly as before (see bad_input_cases.h).
#include <gtest/gtest.h>
#include <httplib.h>

#include <functional>
#include <nlohmann/json.hpp>

#include "bad_input_cases.h"

namespace locomem::testing::bad_input {
namespace {

using nlohmann::json;

struct RestCase {
  std::string name;
  int http_status;
  std::string status_name;  ///< error.status of the JSON body ("" for a success)
  std::string message;      ///< substring of error.message
  std::function<httplib::Result(httplib::Client&, const Services&)> send;
};

json ValidBody() {
  return {{"session_id", "bad-rest"},
          {"command", "I'm walking forward on the slab"},
          {"timestamp", 6000.0},
          {"grid", Base64(ValidGridJpeg())}};
}

// POST /v1/predict with a valid JSON body changed by `mutate`.
RestCase JsonCase(std::string name, int http, std::string status, std::string message,
                  std::function<void(json&)> mutate) {
  return {std::move(name), http, std::move(status), std::move(message),
          [mutate = std::move(mutate)](httplib::Client& c, const Services&) {
            json body = ValidBody();
            mutate(body);
            return c.Post("/v1/predict", body.dump(-1, ' ', false, json::error_handler_t::replace),
                          "application/json");
          }};
}

// POST /v1/predict with a raw body.
RestCase RawCase(std::string name, int http, std::string status, std::string message, std::string path,
                 std::function<std::string()> body, std::string content_type = "application/json") {
  return {std::move(name), http, std::move(status), std::move(message),
          [path = std::move(path), body = std::move(body), content_type = std::move(content_type)](
              httplib::Client& c, const Services&) { return c.Post(path, body(), content_type); }};
}

httplib::MultipartFormDataItems ValidForm() {
  return {{"session_id", "bad-rest-form", "", ""},
          {"command", "I'm walking forward on the slab", "", ""},
          {"timestamp", "7000", "", ""},
          {"grid", ValidGridJpeg(), "grid.jpg", "image/jpeg"}};
}

void SetPart(httplib::MultipartFormDataItems& items, const std::string& name, std::string content) {
  for (auto& item : items) {
    if (item.name == name) {
      item.content = std::move(content);
      return;
    }
  }
  items.push_back({name, std::move(content), "", ""});
}

void RemovePart(httplib::MultipartFormDataItems& items, const std::string& name) {
  std::erase_if(items, [&](const auto& item) { return item.name == name; });
}

void UseFrameParts(httplib::MultipartFormDataItems& items, const std::vector<std::string>& frames,
                   bool numbered) {
  RemovePart(items, "grid");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string name = numbered ? "frame" + std::to_string(i + 1) : "frames";
    items.push_back({name, frames[i], "f" + std::to_string(i + 1) + ".png", "image/png"});
  }
}

// POST /v1/predict as multipart/form-data, a valid form changed by `mutate`.
RestCase FormCase(std::string name, int http, std::string status, std::string message,
                  std::function<void(httplib::MultipartFormDataItems&)> mutate) {
  return {std::move(name), http, std::move(status), std::move(message),
          [mutate = std::move(mutate)](httplib::Client& c, const Services&) {
            auto items = ValidForm();
            mutate(items);
            return c.Post("/v1/predict", items);
          }};
}

RestCase FeedbackCase(std::string name, int http, std::string status, std::string message,
                      std::function<json(const Services&)> body) {
  return {std::move(name), http, std::move(status), std::move(message),
          [body = std::move(body)](httplib::Client& c, const Services& s) {
            return c.Post("/v1/feedback", body(s).dump(), "application/json");
          }};
}

std::string Multipart(const std::string& boundary, const std::string& parts) {
  return "--" + boundary + "\r\n" + parts;
}

std::vector<RestCase> Cases() {
  const std::string IA = "INVALID_ARGUMENT";
  std::vector<RestCase> cases = {
      // Images.
      JsonCase("json_grid_corrupt_jpeg_markers", 400, IA, "JPEG marker structure is corrupt",
               [](json& b) { b["grid"] = Base64(CorruptJpegMarkers()); }),
      JsonCase("json_grid_corrupt_jpeg_tables", 400, IA, "grid is not a decodable JPEG/PNG image",
               [](json& b) { b["grid"] = Base64(CorruptJpegTables()); }),
      JsonCase("json_grid_truncated_jpeg", 400, IA, "truncated",
               [](json& b) { b["grid"] = Base64(TruncatedJpeg(0.7)); }),
      JsonCase("json_grid_png_bomb", 400, IA, "the largest side allowed is 4096",
               [](json& b) { b["grid"] = Base64(PngBomb(65535, 65535)); }),
      FormCase("form_grid_png_bomb_too_many_pixels", 400, IA, "pixels, more than the limit of",
               [](auto& f) { SetPart(f, "grid", PngBomb(4000, 4096)); }),
      FormCase("form_grid_wrong_size", 400, IA, "smaller than the minimum frame side",
               [](auto& f) { SetPart(f, "grid", JpegOfSize(90, 600)); }),
      FormCase("form_grid_empty_file", 400, IA, "grid: empty file", [](auto& f) { SetPart(f, "grid", ""); }),
      FormCase("form_session_id_missing", 400, IA, "missing field 'session_id': session_id is required",
               [](auto& f) { std::erase_if(f, [](const auto& item) { return item.name == "session_id"; }); }),
      JsonCase("json_base64_invalid", 400, IA, "grid: invalid base64 character at offset 4",
               [](json& b) { b["grid"] = "AAAA!!!!"; }),
      JsonCase("json_base64_truncated", 400, IA, "grid: truncated base64 data",
               [](json& b) { b["grid"] = "QUJDR"; }),
      // Frame counts.
      JsonCase("json_zero_frames", 400, IA, "missing image",
               [](json& b) {
                 b.erase("grid");
                 b["frames"] = json::array();
               }),
      JsonCase("json_ten_frames", 400, IA, "expected 9 frames, got 10",
               [](json& b) {
                 b.erase("grid");
                 b["frames"] = json::array();
                 const auto frames = ValidFramesPng();
                 for (const auto& f : frames) b["frames"].push_back(Base64(f));
                 b["frames"].push_back(Base64(frames[0]));
               }),
      FormCase("form_ten_frames", 400, IA, "expected 9 frames, got 10",
               [](auto& f) {
                 auto frames = ValidFramesPng();
                 frames.push_back(frames[0]);
                 UseFrameParts(f, frames, false);
               }),
      FormCase("form_frame10_part", 400, IA, "frame10: frame parts are named frame1..frame9",
               [](auto& f) {
                 auto frames = ValidFramesPng();
                 frames.push_back(frames[0]);
                 UseFrameParts(f, frames, true);
               }),
      FormCase("form_missing_frame5", 400, IA, "frame5: missing",
               [](auto& f) {
                 UseFrameParts(f, ValidFramesPng(), true);
                 RemovePart(f, "frame5");
               }),
      // Size. One image over the per-image limit (8 MiB) in a body under the 32 MiB
      // body limit is 413 like an oversized body, not the 429 of a rate limit.
      JsonCase("json_grid_over_image_limit", 413, "RESOURCE_EXHAUSTED",
               "grid is 9437184 bytes, more than the per-image limit of 8388608 bytes",
               [](json& b) { b["grid"] = Base64(OversizedImage(kImageLimitBytes + (1u << 20))); }),
      FormCase("form_frame_3_over_image_limit", 413, "RESOURCE_EXHAUSTED",
               "frame 3 of 9 is 8388609 bytes, more than the per-image limit of 8388608 bytes",
               [](auto& f) {
                 auto frames = ValidFramesPng();
                 frames[2] = OversizedImage(kImageLimitBytes + 1);
                 UseFrameParts(f, frames, true);
               }),
      RawCase("json_body_50mb", 413, "RESOURCE_EXHAUSTED",
              "larger than the configured limit of 33554432 bytes (server.http_max_body_bytes)",
              "/v1/predict",
              [] {
                json b = ValidBody();
                b["grid"] = std::string(50u << 20, 'A');
                return b.dump();
              }),
      FormCase("form_body_50mb", 413, "RESOURCE_EXHAUSTED",
               "larger than the configured limit of 33554432 bytes",
               [](auto& f) { SetPart(f, "grid", std::string(50u << 20, '\x01')); }),
      // Command.
      RawCase("json_command_invalid_utf8", 400, IA, "ill-formed UTF-8 byte", "/v1/predict",
              [] {
                std::string body = ValidBody().dump();
                const std::string marker = "I'm walking";
                body.replace(body.find(marker), marker.size(), InvalidUtf8Command());
                return body;
              }),
      FormCase("form_command_invalid_utf8", 400, IA, "command is not valid UTF-8",
               [](auto& f) { SetPart(f, "command", InvalidUtf8Command()); }),
      JsonCase("json_command_100kb", 400, IA, "more than the limit of 2000",
               [](json& b) { b["command"] = std::string(100 * 1024, 'w'); }),
      JsonCase("json_command_missing", 400, IA, "missing field 'command'",
               [](json& b) { b.erase("command"); }),
      // Timestamps.
      JsonCase("json_timestamp_negative", 400, IA, "timestamp: must be a finite number >= 0",
               [](json& b) { b["timestamp"] = -20.0; }),
      JsonCase("json_timestamp_nan_string", 400, IA, "finite number of seconds >= 0",
               [](json& b) { b["timestamp"] = "NaN"; }),
      RawCase("json_timestamp_overflowing_number", 400, IA, "number overflow parsing '1e999'", "/v1/predict",
              [] {
                std::string body = ValidBody().dump();
                const std::string marker = "\"timestamp\":6000.0";
                body.replace(body.find(marker), marker.size(), "\"timestamp\":1e999");
                return body;
              }),
      FormCase("form_timestamp_negative", 400, IA, "finite number of seconds >= 0",
               [](auto& f) { SetPart(f, "timestamp", "-5"); }),
      JsonCase("json_timestamp_not_a_time", 400, IA, "is neither seconds nor an RFC 3339 time",
               [](json& b) { b["timestamp"] = "yesterday"; }),
      JsonCase("json_timestamp_backwards_in_session", 400, "FAILED_PRECONDITION", "goes backwards",
               [](json& b) {
                 b["session_id"] = Services::kSeedSession;
                 b["timestamp"] = Services::kSeedNewest - 250.0;
               }),
      // Wrong JSON types.
      JsonCase("json_wrong_type_command", 400, IA, "command: expected a string, got number",
               [](json& b) { b["command"] = 5; }),
      JsonCase("json_wrong_type_timestamp", 400, IA,
               "timestamp: expected seconds or an RFC 3339 string, got boolean",
               [](json& b) { b["timestamp"] = true; }),
      JsonCase("json_wrong_type_frames", 400, IA, "frames: expected an array of nine base64 strings",
               [](json& b) {
                 b.erase("grid");
                 b["frames"] = "abc";
               }),
      JsonCase("json_wrong_type_frame_entry", 400, IA, "frames[2]: expected a string, got object",
               [](json& b) {
                 b.erase("grid");
                 b["frames"] = json::array({"QUJD", "QUJD", json::object()});
               }),
      JsonCase("json_wrong_type_grid", 400, IA, "grid: expected a string, got number",
               [](json& b) { b["grid"] = 123; }),
      JsonCase("json_wrong_type_disable_guard", 400, IA, "disable_guard: expected true or false",
               [](json& b) { b["disable_guard"] = "yes"; }),
      JsonCase("json_wrong_type_session_id", 400, IA, "session_id: expected a string, got array",
               [](json& b) {
                 b["session_id"] = json::array({1, 2});
               }),
      // Structure.
      RawCase("json_deep_nesting_100k", 400, IA, "must be a JSON object", "/v1/predict",
              [] { return DeepJsonArray(100000); }),
      RawCase("json_deep_nesting_in_field", 400, IA, "command: expected a string, got array", "/v1/predict",
              [] {
                std::string body = ValidBody().dump();
                const std::string marker = "\"command\":\"I'm walking forward on the slab\"";
                body.replace(body.find(marker), marker.size(), "\"command\":" + DeepJsonArray(100000));
                return body;
              }),
      RawCase("json_not_json", 400, IA, "request body is not valid JSON", "/v1/predict",
              [] { return std::string("session_id=abc&command=walk"); }),
      RawCase("json_unterminated", 400, IA, "request body is not valid JSON", "/v1/predict",
              [] { return std::string(R"({"session_id": "abc", "command": "walk)"); }),
      RawCase("json_top_level_array", 400, IA, "request body must be a JSON object", "/v1/predict",
              [] { return std::string(R"([{"session_id": "abc"}])"); }),
      RawCase("json_empty_body", 400, IA, "request body is not valid JSON", "/v1/predict",
              [] { return std::string(); }),
      JsonCase("json_unknown_field", 400, IA, "unknown field 'colour'", [](json& b) { b["colour"] = "red"; }),
      JsonCase("json_condition_unknown", 400, IA, "condition: unknown value 'maybe'",
               [](json& b) { b["condition"] = "maybe"; }),
      JsonCase("json_session_id_empty", 400, IA, "session_id is required",
               [](json& b) { b["session_id"] = ""; }),
      JsonCase("json_session_id_missing", 400, IA, "missing field 'session_id': session_id is required",
               [](json& b) { b.erase("session_id"); }),
      JsonCase("json_session_id_oversized", 400, IA, "more than 128",
               [](json& b) { b["session_id"] = std::string(4096, 'x'); }),
      RawCase(
          "unsupported_content_type", 415, IA, "unsupported Content-Type 'text/plain'", "/v1/predict",
          [] { return ValidBody().dump(); }, "text/plain"),
      // Multipart.
      RawCase(
          "form_bad_boundary", 400, IA, "multipart/form-data", "/v1/predict",
          [] { return Multipart("other", "Content-Disposition: form-data; name=\"command\"\r\n\r\nwalk\r\n"); },
          "multipart/form-data; boundary=expected"),
      RawCase(
          "form_unterminated_part", 400, IA, "multipart/form-data", "/v1/predict",
          [] { return Multipart("xyz", "Content-Disposition: form-data; name=\"command\"\r\n\r\nwalk"); },
          "multipart/form-data; boundary=xyz"),
      RawCase(
          "form_no_boundary", 400, IA, "multipart/form-data", "/v1/predict",
          [] { return std::string("--\r\nContent-Disposition: form-data; name=\"a\"\r\n\r\nb\r\n----\r\n"); },
          "multipart/form-data"),
      FormCase("form_unknown_field", 400, IA, "unknown form field 'colour'",
               [](auto& f) { SetPart(f, "colour", "red"); }),
      FormCase("form_grid_twice", 400, IA, "grid: given more than once",
               [](auto& f) {
                 f.push_back({"grid", ValidGridJpeg(2), "g2.jpg", "image/jpeg"});
               }),
      // Sessions.
      {"get_session_unknown", 404, "NOT_FOUND", "has no short-term memory",
       [](httplib::Client& c, const Services&) { return c.Get("/v1/sessions/never-seen"); }},
      {"get_session_oversized_id", 400, IA, "more than 128",
       [](httplib::Client& c, const Services&) { return c.Get("/v1/sessions/" + std::string(300, 'q')); }},
      {"delete_session_unknown_is_idempotent", 200, "", "",
       [](httplib::Client& c, const Services&) { return c.Delete("/v1/sessions/never-seen"); }},
      // Feedback.
      FeedbackCase("feedback_unknown_event", 404, "NOT_FOUND", "ev-does-not-exist",
                   [](const Services&) {
                     return json{{"event_id", "ev-does-not-exist"}, {"confirmed_mode", "STAIR_ASCENSION"}};
                   }),
      FeedbackCase("feedback_unknown_mode_name", 400, IA, "'Flying' is not one of the 12 modes",
                   [](const Services& s) {
                     return json{{"event_id", s.seeded_event_ids().front()}, {"confirmed_mode", "Flying"}};
                   }),
      FeedbackCase("feedback_mode_out_of_range", 400, IA, "confirmed_mode: 99 is not a mode (1..12)",
                   [](const Services& s) {
                     return json{{"event_id", s.seeded_event_ids().front()}, {"confirmed_mode", 99}};
                   }),
      FeedbackCase("feedback_missing_event_id", 400, IA, "missing field 'event_id'",
                   [](const Services&) {
                     return json{{"confirmed_mode", "STAIR_ASCENSION"}};
                   }),
      FeedbackCase("feedback_missing_mode", 400, IA, "missing field 'confirmed_mode'",
                   [](const Services& s) {
                     return json{{"event_id", s.seeded_event_ids().front()}};
                   }),
      FeedbackCase("feedback_wrong_type_event_id", 400, IA, "event_id: expected a string, got number",
                   [](const Services&) {
                     return json{{"event_id", 5}, {"confirmed_mode", "STAIR_ASCENSION"}};
                   }),
      FeedbackCase("feedback_unknown_field", 400, IA, "unknown field 'mode'",
                   [](const Services& s) {
                     return json{{"event_id", s.seeded_event_ids().front()}, {"mode", "STAIR_ASCENSION"}};
                   }),
      RawCase("feedback_deep_nesting", 400, IA, "request body must be a JSON object", "/v1/feedback",
              [] { return DeepJsonArray(100000); }),
      RawCase("feedback_not_json", 400, IA, "request body is not valid JSON", "/v1/feedback",
              [] { return std::string("{event_id: x}"); }),
      {"unknown_route", 404, "NOT_FOUND", "no such route",
       [](httplib::Client& c,
          const Services&) { return c.Post("/v1/predictions", "{}", "application/json"); }},
  };
  return cases;
}

// gtest prints a parameter of a failing test; the name is what matters.
void PrintTo(const RestCase& c, std::ostream* os) {
  *os << c.name;
}

using RestBadInputTest = BadInputTest<RestCase>;

TEST_P(RestBadInputTest, IsRejectedWithItsStatusAndChangesNothing) {
  const RestCase& c = GetParam();
  Services& s = services();
  ExpectRejectedAndUnchanged(s, c.name, [&] {
    httplib::Client client("127.0.0.1", s.http_port());
    client.set_read_timeout(120, 0);
    client.set_write_timeout(120, 0);
    const httplib::Result r = c.send(client, s);
    ASSERT_TRUE(r) << c.name << ": no response (" << httplib::to_string(r.error()) << ")";
    EXPECT_EQ(r->status, c.http_status) << c.name << ": " << r->body.substr(0, 500);
    if (c.status_name.empty()) return;
    const json body = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(body.is_object() && body.contains("error")) << c.name << ": " << r->body.substr(0, 500);
    EXPECT_EQ(body["error"]["code"], c.http_status);
    EXPECT_EQ(body["error"]["status"], c.status_name) << c.name;
    const std::string message = body["error"]["message"].get<std::string>();
    EXPECT_NE(message.find(c.message), std::string::npos)
        << c.name << ": message '" << message << "' does not contain '" << c.message << "'";
  });
}

INSTANTIATE_TEST_SUITE_P(Cases, RestBadInputTest, ::testing::ValuesIn(Cases()), CaseName());

}  // namespace
}  // namespace locomem::testing::bad_input
