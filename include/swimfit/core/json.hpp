// Serialising JSON: always valid UTF-8, whatever bytes the user's text holds.
#ifndef SWIMFIT_CORE_JSON_HPP_
#define SWIMFIT_CORE_JSON_HPP_

#include <nlohmann/json.hpp>
#include <string>

namespace swimfit {

// `doc` as text (indent < 0: one line; else pretty, with a final newline).
// A string holding invalid UTF-8 (a Latin-1 athlete's name) has each bad byte
// replaced by U+FFFD, and an object then gets the member
// "invalid_utf8_replaced": true. *replaced (when given) says whether any was.
std::string DumpJson(const nlohmann::json& doc, int indent, bool* replaced = nullptr);

}  // namespace swimfit

#endif  // SWIMFIT_CORE_JSON_HPP_
