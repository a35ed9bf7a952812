#include "llctrack/util/xml.h"

#include <expat.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <system_error>

#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

struct ParseState {
  XML_Parser parser = nullptr;
  std::vector<XmlElement>* elements = nullptr;
  std::vector<int> open;  // indices of the elements not closed yet
};

void StartElement(void* user_data, const XML_Char* name, const XML_Char** attributes) {
  auto* state = static_cast<ParseState*>(user_data);
  XmlElement element;
  element.name = name;
  for (int i = 0; attributes[i] != nullptr; i += 2) {
    element.attributes.emplace_back(attributes[i], attributes[i + 1]);
  }
  element.line = static_cast<int>(XML_GetCurrentLineNumber(state->parser));
  element.parent = state->open.empty() ? -1 : state->open.back();
  state->open.push_back(static_cast<int>(state->elements->size()));
  state->elements->push_back(std::move(element));
}

void EndElement(void* user_data, const XML_Char* /*name*/) {
  static_cast<ParseState*>(user_data)->open.pop_back();
}

}  // namespace

const std::string* XmlElement::Attribute(const std::string& attribute) const {
  for (const auto& [key, value] : attributes) {
    if (key == attribute) return &value;
  }
  return nullptr;
}

std::vector<XmlElement> ReadXmlElements(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) ThrowFileError(path, "is a folder, not an XML file");
  if (!std::filesystem::is_regular_file(path, ec)) ThrowFileError(path, "no such XML file");
  const std::string text = ReadFileToString(path);
  if (text.empty()) ThrowFileError(path, "empty XML file");
  std::unique_ptr<std::remove_pointer_t<XML_Parser>, decltype(&XML_ParserFree)> parser(
      XML_ParserCreate(nullptr), &XML_ParserFree);
  if (!parser) ThrowFileError(path, "cannot create an XML parser");
  std::vector<XmlElement> elements;
  ParseState state;
  state.parser = parser.get();
  state.elements = &elements;
  XML_SetUserData(parser.get(), &state);
  XML_SetElementHandler(parser.get(), &StartElement, &EndElement);
  if (XML_Parse(parser.get(), text.data(), static_cast<int>(text.size()), /*isFinal=*/1) ==
      XML_STATUS_ERROR) {
    ThrowParseError(
        path, static_cast<int>(XML_GetCurrentLineNumber(parser.get())),
        static_cast<int>(XML_GetCurrentColumnNumber(parser.get())) + 1,
        std::string("malformed XML: ") + XML_ErrorString(XML_GetErrorCode(parser.get())));
  }
  return elements;
}

double XmlNumber(const XmlElement& element, const std::string& attribute, const std::string& path) {
  const std::string* value = element.Attribute(attribute);
  if (value == nullptr) {
    ThrowParseError(path, element.line,
                    "<" + element.name + "> needs attribute '" + attribute + "'");
  }
  const char* begin = value->c_str();
  char* end = nullptr;
  errno = 0;
  const double number = std::strtod(begin, &end);
  // Surrounding blanks are allowed; anything else after the number is not.
  while (end != nullptr && (*end == ' ' || *end == '\t')) ++end;
  if (end == begin || end == nullptr || *end != '\0' || errno == ERANGE || !std::isfinite(number)) {
    ThrowParseError(path, element.line,
                    "<" + element.name + "> attribute '" + attribute +
                        "' is not a finite number ('" + *value + "')");
  }
  return number;
}

}  // namespace llctrack
