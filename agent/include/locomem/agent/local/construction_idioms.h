// The local backend's construction-site idioms as plain text, for the
// components that hear commands rather than read them: the speech
// recogniser's domain language model adds them to its corpus, so that what
// the backend understands can also be heard.
#pragma once

#include <string>
#include <vector>

namespace locomem::agent::local {

/// The built-in construction phrases (the local backend's phrase table), each
/// as its lower-case words joined by single spaces ("take a seat", "cat ladder").
std::vector<std::string> ConstructionIdiomTexts();

}  // namespace locomem::agent::local
