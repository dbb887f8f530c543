// The perception record's JSON form, validation and the strict schema.
#include "locomem/agent/perception_json.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "locomem/agent/perception_backend.h"
#include "support/fake_openai_server.h"

namespace locomem::agent {
namespace {

using locomem::testing::FakeOpenAiServer;
using nlohmann::json;

TEST(PerceptionJsonTest, ParsesAValidRecord) {
  auto p = ParsePerceptionJson(
      FakeOpenAiServer::Perception("Vertical Ladder Up Climbing", 0.8, 0.2, 0.3, 0.9).dump());
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->mode, Mode::kVerticalLadderUp);
  EXPECT_DOUBLE_EQ(p->scores.confidence, 0.8);
  EXPECT_DOUBLE_EQ(p->scores.vagueness, 0.2);
  EXPECT_DOUBLE_EQ(p->scores.discrepancy, 0.3);
  EXPECT_DOUBLE_EQ(p->scores.importance, 0.9);
  EXPECT_EQ(p->environment, "construction");
  EXPECT_EQ(p->primary_object, "ladder");
  EXPECT_EQ(p->secondary_objects, (std::vector<std::string>{"scaffold", "bucket"}));
  EXPECT_TRUE(p->mode_probabilities.empty());
}

TEST(PerceptionJsonTest, RoundTripsThroughTheSerializer) {
  Perception p;
  p.mode = Mode::kSteppingOverPipe;
  p.chain_of_thought = "pipe in the lower field";
  p.scores = {0.6, 0.4, 0.2, 0.3};
  p.environment = "industrial";
  p.primary_object = "pipe";
  p.secondary_objects = {"floor"};
  p.spatial_relationship = "ahead";
  p.short_summary = "stepping over a pipe";
  p.mode_probabilities.assign(12, 0.0);
  p.mode_probabilities[ModeIndex(Mode::kSteppingOverPipe)] = 0.7;
  p.mode_probabilities[ModeIndex(Mode::kLevelGround)] = 0.3;
  auto back = ParsePerceptionJson(SerializePerception(p));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->mode, p.mode);
  EXPECT_EQ(back->chain_of_thought, p.chain_of_thought);
  EXPECT_EQ(back->mode_probabilities, p.mode_probabilities);
  EXPECT_EQ(PerceptionToJson(*back), PerceptionToJson(p));
}

TEST(PerceptionJsonTest, RejectsAnUnknownModeNamingIt) {
  json j = FakeOpenAiServer::Perception("Flying");
  auto p = PerceptionFromJson(j);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(p.status().message(), "locomotion_mode 'Flying' is not one of the 12 modes");
  j["locomotion_mode"] = "level-ground navigation";  // case matters: exact strings
  EXPECT_FALSE(PerceptionFromJson(j).ok());
}

TEST(PerceptionJsonTest, RejectsScoresOutsideTheUnitIntervalNamingTheField) {
  for (const char* field : {"confidence", "vagueness", "discrepancy", "importance"}) {
    json j = FakeOpenAiServer::Perception();
    j[field] = 1.5;
    auto p = PerceptionFromJson(j);
    ASSERT_FALSE(p.ok()) << field;
    EXPECT_EQ(p.status().code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(p.status().message(), std::string(field) + " is 1.5, outside [0,1]");
    j[field] = -0.01;
    EXPECT_FALSE(PerceptionFromJson(j).ok()) << field;
    j[field] = "0.5";
    EXPECT_EQ(PerceptionFromJson(j).status().message(),
              std::string("field '") + field + "' must be a number");
  }
}

TEST(PerceptionJsonTest, RejectsMissingFieldsAndWrongTypes) {
  for (const char* field : {"chain_of_thought", "locomotion_mode", "confidence", "environment",
                            "primary_object", "secondary_objects", "spatial_relationship", "short_summary"}) {
    json j = FakeOpenAiServer::Perception();
    j.erase(field);
    EXPECT_EQ(PerceptionFromJson(j).status().message(), std::string("missing field '") + field + "'");
  }
  json j = FakeOpenAiServer::Perception();
  j["secondary_objects"] = json::array({1, 2});
  EXPECT_EQ(PerceptionFromJson(j).status().message(),
            "field 'secondary_objects' must be an array of strings");
  j = FakeOpenAiServer::Perception();
  j["environment"] = 3;
  EXPECT_EQ(PerceptionFromJson(j).status().message(), "field 'environment' must be a string");
}

TEST(PerceptionJsonTest, RejectsMalformedModeProbabilities) {
  json j = FakeOpenAiServer::Perception();
  j["mode_probabilities"] = json::array({0.5, 0.5});
  EXPECT_EQ(PerceptionFromJson(j).status().message(), "mode_probabilities has 2 entries, expected 12");
  j["mode_probabilities"] = std::vector<double>(12, 0.5);
  EXPECT_NE(PerceptionFromJson(j).status().message().find("sum to 6"), std::string::npos);
  j["mode_probabilities"] = "uniform";
  EXPECT_FALSE(PerceptionFromJson(j).ok());
}

TEST(PerceptionJsonTest, IsTotalOnGarbage) {
  for (std::string s : {std::string(""), std::string("{"), std::string("[]"), std::string("null"),
                        std::string("{\"locomotion_mode\": null}"), std::string("\xff\xfe"),
                        std::string(1000, '['), std::string("{\"confidence\": 1e999}"), std::string("42")}) {
    auto p = ParsePerceptionJson(s);
    EXPECT_FALSE(p.ok());
    EXPECT_EQ(p.status().code(), StatusCode::kInvalidArgument);
  }
  EXPECT_EQ(ParsePerceptionJson("not json").status().message(), "perception is not valid JSON");
}

TEST(PerceptionJsonTest, IgnoresUnknownKeys) {
  json j = FakeOpenAiServer::Perception();
  j["extra"] = "ignored";
  EXPECT_TRUE(PerceptionFromJson(j).ok());
}

TEST(PerceptionJsonTest, SchemaIsStrict) {
  const json s = PerceptionJsonSchema();
  EXPECT_EQ(s["type"], "object");
  EXPECT_EQ(s["additionalProperties"], false);
  ASSERT_TRUE(s["properties"].is_object());
  std::vector<std::string> props, required;
  for (const auto& [k, v] : s["properties"].items()) props.push_back(k);
  for (const auto& r : s["required"]) required.push_back(r.get<std::string>());
  std::sort(props.begin(), props.end());
  std::sort(required.begin(), required.end());
  EXPECT_EQ(props, required);
  EXPECT_EQ(props.size(), 11u);
  EXPECT_EQ(s["properties"]["locomotion_mode"]["enum"].size(), 12u);
  EXPECT_EQ(s["properties"]["locomotion_mode"]["enum"][0], "Construction Ladder Down Climbing");
}

TEST(ValidatePerceptionTest, RejectsNaNAndOutOfRangeEnumValues) {
  Perception p;
  p.scores.confidence = std::nan("");
  EXPECT_EQ(ValidatePerception(p).message(), "confidence is not a finite number");
  p.scores.confidence = 0.5;
  p.mode = static_cast<Mode>(13);
  EXPECT_EQ(ValidatePerception(p).message(), "locomotion_mode 13 is not one of the 12 modes");
  p.mode = Mode::kLevelGround;
  EXPECT_TRUE(ValidatePerception(p).ok());
}

}  // namespace
}  // namespace locomem::agent
