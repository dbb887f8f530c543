// The OpenAI-compatible chat-completions backend.
#include "locomem/agent/openai_backend.h"

#include <spdlog/spdlog.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "http_client.h"
#include "locomem/agent/perception_json.h"
#include "prompts.h"
#include "text_util.h"

namespace locomem::agent {
namespace {

using nlohmann::json;

/// The grid as a data URL: the caller's grid bytes when one came, otherwise
/// the nine frames composed and JPEG-encoded.
Result<std::string> GridDataUrl(const Frames& frames) {
  if (frames.from_grid && frames.encoded.size() == 1) {
    auto info = ProbeImage(frames.encoded[0]);
    if (info.ok()) {
      return "data:image/" + info->format + ";base64," + text::Base64Encode(frames.encoded[0]);
    }
  }
  // Frames decoded at the working scale are decoded again at full
  // resolution: the model should see what the glasses sent.
  cv::Mat grid;
  if (frames.reduced() && frames.encoded.size() == static_cast<std::size_t>(kFrameCount)) {
    FrameLimits full;
    full.working_side = 0;
    LOCOMEM_ASSIGN_OR_RETURN(Frames original, DecodeFrames(frames.encoded, full));
    grid = ComposeGrid(original);
  } else {
    grid = ComposeGrid(frames);
  }
  if (grid.empty())
    return InvalidArgument("frames cannot be composed into a grid (missing or unequal frames)");
  std::vector<unsigned char> buf;
  if (!cv::imencode(".jpg", grid, buf, {cv::IMWRITE_JPEG_QUALITY, 90}))
    return Internal("JPEG encoding failed");
  return "data:image/jpeg;base64," +
         text::Base64Encode(std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

/// Some servers wrap JSON in a Markdown fence despite response_format.
std::string StripFences(std::string s) {
  const std::string_view t = text::Trim(s);
  if (t.size() >= 6 && t.substr(0, 3) == "```") {
    std::size_t start = t.find('\n');
    std::size_t end = t.rfind("```");
    if (start != std::string_view::npos && end != std::string_view::npos && end > start) {
      return std::string(t.substr(start + 1, end - start - 1));
    }
  }
  return std::string(t);
}

class OpenAiBackend final : public PerceptionBackend {
 public:
  explicit OpenAiBackend(OpenAiConfig cfg) : cfg_(std::move(cfg)) {}

  [[nodiscard]] std::string_view name() const override { return "openai"; }

  Result<PerceptionOutput> Perceive(const Event& event, const PerceptionContext& ctx) override {
    return Call(event, ctx, prompts::PerceiveUser(cfg_.prompt_version, event, ctx),
                cfg_.temperature_perceive);
  }

  Result<PerceptionOutput> Refine(const Event& event, const PerceptionContext& ctx,
                                  const std::vector<LtmHit>& ltm, const Perception& initial) override {
    return Call(event, ctx, prompts::RefineUser(cfg_.prompt_version, event, ctx, ltm, initial),
                cfg_.temperature_refine);
  }

 private:
  json ResponseFormat() const {
    if (cfg_.response_format == "json_object") return json{{"type", "json_object"}};
    return json{{"type", "json_schema"},
                {"json_schema",
                 {{"name", "locomotion_perception"}, {"strict", true}, {"schema", PerceptionJsonSchema()}}}};
  }

  /// One chat completion; returns the message content and adds the usage.
  Result<std::string> Complete(const json& messages, double temperature, const PerceptionContext& ctx,
                               Usage& usage) {
    const json body = {{"model", cfg_.model},
                       {"messages", messages},
                       {"temperature", temperature},
                       {"max_tokens", cfg_.max_tokens},
                       {"response_format", ResponseFormat()}};
    http::Request req;
    req.url = http::JoinUrl(cfg_.base_url, "chat/completions");
    req.headers = {"Content-Type: application/json", "Accept: application/json"};
    if (!cfg_.api_key.empty()) req.headers.push_back("Authorization: Bearer " + cfg_.api_key);
    for (const std::string& h : cfg_.extra_headers) req.headers.push_back(h);
    req.body = body.dump(-1, ' ', false, json::error_handler_t::replace);
    req.timeout = cfg_.timeout;
    req.connect_timeout = cfg_.connect_timeout;
    http::RetryPolicy policy;
    policy.max_attempts = cfg_.max_attempts;
    policy.initial_backoff = cfg_.initial_backoff;
    policy.max_backoff = cfg_.max_backoff;
    policy.max_retry_after = cfg_.max_retry_after;
    const http::RetryOutcome out = http::PostWithRetry(std::move(req), policy, ctx.deadline);
    const http::Upstream upstream{"LLM call", "LLM server"};
    LOCOMEM_RETURN_IF_ERROR(http::UpstreamStatus(out, upstream));
    const http::Response& resp = *out.last;
    const json j = json::parse(resp.body, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return http::MalformedReply(upstream, "is not JSON", resp.body);
    if (const auto u = j.find("usage"); u != j.end() && u->is_object()) {
      if (u->contains("prompt_tokens") && (*u)["prompt_tokens"].is_number_integer()) {
        usage.prompt_tokens += (*u)["prompt_tokens"].get<std::int64_t>();
      }
      if (u->contains("completion_tokens") && (*u)["completion_tokens"].is_number_integer()) {
        usage.completion_tokens += (*u)["completion_tokens"].get<std::int64_t>();
      }
    }
    const auto choices = j.find("choices");
    if (choices == j.end() || !choices->is_array() || choices->empty() || !(*choices)[0].is_object()) {
      return http::MalformedReply(upstream, "has no choices", resp.body);
    }
    const json& msg = (*choices)[0].value("message", json::object());
    if (msg.is_object() && msg.contains("refusal") && msg["refusal"].is_string()) {
      return FailedPrecondition("the model refused: " + http::Snippet(msg["refusal"].get<std::string>()));
    }
    if (!msg.is_object() || !msg.contains("content") || !msg["content"].is_string()) {
      return std::string();  // an empty content is a reply to repair, not a transport failure
    }
    return StripFences(msg["content"].get<std::string>());
  }

  Result<PerceptionOutput> Call(const Event& event, const PerceptionContext& ctx,
                                const std::string& user_prompt, double temperature) {
    LOCOMEM_ASSIGN_OR_RETURN(std::string image_url, GridDataUrl(event.frames));
    json image = {{"url", std::move(image_url)}};
    if (!cfg_.image_detail.empty()) image["detail"] = cfg_.image_detail;
    json messages =
        json::array({{{"role", "system"}, {"content", prompts::System(cfg_.prompt_version)}},
                     {{"role", "user"},
                      {"content", json::array({{{"type", "text"}, {"text", user_prompt}},
                                               {{"type", "image_url"}, {"image_url", image}}})}}});
    PerceptionOutput out;
    out.model_id = cfg_.model + " (prompts " + cfg_.prompt_version + ")";
    Status last_error;
    for (int round = 0; round <= cfg_.repair_attempts; ++round) {
      LOCOMEM_ASSIGN_OR_RETURN(std::string content, Complete(messages, temperature, ctx, out.usage));
      auto parsed = content.empty() ? Result<Perception>(InvalidArgument("the reply was empty"))
                                    : ParsePerceptionJson(content);
      if (parsed.ok()) {
        out.perception = std::move(parsed).value();
        return out;
      }
      last_error = parsed.status();
      spdlog::debug("openai backend: reply rejected ({}), repair round {}", last_error.message(), round + 1);
      messages.push_back({{"role", "assistant"}, {"content", content}});
      messages.push_back(
          {{"role", "user"}, {"content", prompts::Repair(cfg_.prompt_version, last_error.message())}});
    }
    return InvalidArgument("LLM reply is not a valid perception record after " +
                           std::to_string(cfg_.repair_attempts) +
                           " repair attempt(s): " + last_error.message());
  }

  OpenAiConfig cfg_;
};

}  // namespace

Status ValidateOpenAiConfig(const OpenAiConfig& cfg) {
  if (cfg.base_url.empty()) return InvalidArgument("llm.base_url is empty");
  if (cfg.base_url.rfind("http://", 0) != 0 && cfg.base_url.rfind("https://", 0) != 0) {
    return InvalidArgument("llm.base_url must start with http:// or https://");
  }
  if (cfg.model.empty()) return InvalidArgument("llm.model is empty");
  for (double t : {cfg.temperature_perceive, cfg.temperature_refine}) {
    if (!(t >= 0.0 && t <= 2.0)) return InvalidArgument("llm temperature must be in [0, 2]");
  }
  if (cfg.max_tokens < 1 || cfg.max_tokens > 32768)
    return InvalidArgument("llm.max_tokens must be in [1, 32768]");
  if (cfg.timeout.count() < 1) return InvalidArgument("llm.timeout_ms must be positive");
  if (cfg.max_attempts < 1 || cfg.max_attempts > 10)
    return InvalidArgument("llm.max_attempts must be in [1, 10]");
  if (cfg.repair_attempts < 0 || cfg.repair_attempts > 3)
    return InvalidArgument("llm.repair_attempts must be in [0, 3]");
  if (cfg.image_detail != "auto" && cfg.image_detail != "low" && cfg.image_detail != "high") {
    return InvalidArgument("llm.image_detail must be auto, low or high");
  }
  if (cfg.response_format != "json_schema" && cfg.response_format != "json_object") {
    return InvalidArgument("llm.response_format must be json_schema or json_object");
  }
  if (!prompts::HasVersion(cfg.prompt_version)) {
    return InvalidArgument("llm.prompt_version '" + cfg.prompt_version +
                           "' has no prompts under agent/prompts");
  }
  return Status::Ok();
}

Result<std::shared_ptr<PerceptionBackend>> MakeOpenAiBackend(const OpenAiConfig& cfg) {
  LOCOMEM_RETURN_IF_ERROR(ValidateOpenAiConfig(cfg));
  return std::shared_ptr<PerceptionBackend>(std::make_shared<OpenAiBackend>(cfg));
}

}  // namespace locomem::agent
