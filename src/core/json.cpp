#include "swimfit/core/json.hpp"

namespace swimfit {

std::string DumpJson(const nlohmann::json& doc, int indent, bool* replaced) {
  std::string text;
  bool any = false;
  try {
    text = doc.dump(indent, ' ', false, nlohmann::json::error_handler_t::strict);
  } catch (const nlohmann::json::type_error&) {
    // 316: invalid UTF-8. Rare, so the strict pass costs nothing in practice.
    // An object says so in the document itself.
    nlohmann::json marked = doc;
    if (marked.is_object()) marked["invalid_utf8_replaced"] = true;
    text = marked.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
    any = true;
  }
  if (replaced) *replaced = any;
  if (indent >= 0) text += '\n';
  return text;
}

}  // namespace swimfit
