// The memory condition of the ablation (docs/METHOD.md: NoMem, STMOnly,
// STM+LTM) and the one table of the names it is given by: in agent configs,
// REST bodies, `locomem predict --condition`, `locomem eval --conditions` and
// `locomem-loadgen --condition`. Every reader of a condition name calls
// ConditionFromName / ParseCondition here, so all of them accept the same
// spellings; transports convert the typed value (e.g. to v1::Condition).
//
// It lives in locomem_common, not in the agent, because the load generator
// does not link the agent but must accept the same names.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "locomem/status.h"

namespace locomem {

/// Which memory an event may use: none, short-term only, short- and long-term.
enum class Condition { kNoMem, kStmOnly, kStmLtm };

/// One accepted spelling of a condition (lower case).
struct ConditionSpelling {
  std::string_view name;
  Condition value;
};

/// Number of conditions; the first kConditionCount entries of
/// kConditionSpellings are their canonical names, in enum order.
inline constexpr std::size_t kConditionCount = 3;

/// Every accepted spelling. A name is matched without regard to ASCII case and
/// surrounding blanks, so the aliases also cover the proto enum names
/// (NO_MEM, STM_ONLY, STM_LTM) and the report display names (NoMem, STMOnly,
/// STM+LTM), which the docs and tests use.
inline constexpr std::array<ConditionSpelling, 7> kConditionSpellings = {{
    {"nomem", Condition::kNoMem},
    {"stm", Condition::kStmOnly},
    {"stm+ltm", Condition::kStmLtm},
    {"no_mem", Condition::kNoMem},
    {"stm_only", Condition::kStmOnly},
    {"stm_ltm", Condition::kStmLtm},
    {"stmonly", Condition::kStmOnly},
}};

/// The canonical name: "nomem", "stm" or "stm+ltm".
std::string_view ConditionName(Condition c);

/// The condition a spelling of kConditionSpellings names; nullopt otherwise.
std::optional<Condition> ConditionFromName(std::string_view name);

/// The accepted names for messages, from the table:
/// "nomem, stm, stm+ltm (aliases, any case: no_mem, stm_only, stm_ltm, stmonly)".
std::string AcceptedConditionNames();

/// ConditionFromName, or INVALID_ARGUMENT
/// "<what>: unknown value '<name>'; accepted: <AcceptedConditionNames()>".
/// The echoed name is cut to 32 bytes: it may come from a request body.
Result<Condition> ParseCondition(std::string_view name, std::string_view what = "condition");

}  // namespace locomem
