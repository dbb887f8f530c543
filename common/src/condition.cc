#include "locomem/condition.h"

#include "locomem/text.h"

namespace locomem {

// ConditionName and AcceptedConditionNames rely on the canonical names coming first, in enum order.
static_assert(kConditionSpellings[0].value == Condition::kNoMem &&
              kConditionSpellings[1].value == Condition::kStmOnly &&
              kConditionSpellings[2].value == Condition::kStmLtm);

std::string_view ConditionName(Condition c) {
  for (const ConditionSpelling& s : kConditionSpellings)
    if (s.value == c) return s.name;  // the first spelling of a value is its canonical name
  return "stm+ltm";
}

std::optional<Condition> ConditionFromName(std::string_view name) {
  const std::string n = text::AsciiLower(text::Trim(name));
  for (const ConditionSpelling& s : kConditionSpellings)
    if (s.name == n) return s.value;
  return std::nullopt;
}

std::string AcceptedConditionNames() {
  std::string canonical;
  std::string aliases;
  for (std::size_t i = 0; i < kConditionSpellings.size(); ++i) {
    std::string& out = i < kConditionCount ? canonical : aliases;
    if (!out.empty()) out += ", ";
    out += kConditionSpellings[i].name;
  }
  return aliases.empty() ? canonical : canonical + " (aliases, any case: " + aliases + ")";
}

Result<Condition> ParseCondition(std::string_view name, std::string_view what) {
  if (const auto c = ConditionFromName(name)) return *c;
  return InvalidArgument(std::string(what) + ": unknown value '" + std::string(name.substr(0, 32)) +
                         "'; accepted: " + AcceptedConditionNames());
}

}  // namespace locomem
