// Internal: a spoken command as a sequence of lower-case words.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace locomem::agent::local {

/// Lower-cases the text, splits it into words (letters, digits, '\'' and
/// '-'; U+2019 is read as an apostrophe, other punctuation and non-ASCII
/// bytes separate words), expands contractions and informal spellings of
/// spoken English ("I'm" -> "i am", "gonna" -> "going to", "won't" -> "will
/// not", "goin" -> "going") and joins the spoken "A frame" / "A shaped" into
/// "a-frame". Pure and total: any byte string gives a (possibly empty) list.
std::vector<std::string> TokeniseCommand(std::string_view text);

}  // namespace locomem::agent::local
