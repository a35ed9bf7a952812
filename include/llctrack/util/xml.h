// A minimal XML reader for small calibration and annotation files: the
// elements and their attributes, in document order (text content is not
// kept). Parsing uses expat; external entities are never loaded.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace llctrack {

struct XmlElement {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;  // in file order
  int line = 0;                                                 // 1-based line of the start tag
  int parent = -1;  // index of the enclosing element in the list; -1 for the root

  // The attribute's value, or nullptr when the element has none of that name.
  const std::string* Attribute(const std::string& attribute) const;
};

// Every element of the XML file at `path`, in document order (the root first).
// Throws llctrack::Error "path: problem" for a missing or empty file and
// "path:line:column: problem" for malformed XML.
std::vector<XmlElement> ReadXmlElements(const std::string& path);

// The attribute as a finite number (the whole value must parse, e.g.
// "5.11e-03"). Throws llctrack::Error "path:line: <name> needs attribute 'a'"
// when missing and "path:line: <name> attribute 'a' is not a finite number"
// when it does not parse.
double XmlNumber(const XmlElement& element, const std::string& attribute, const std::string& path);

}  // namespace llctrack
