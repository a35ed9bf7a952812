#include "llctrack/eval/person_boxes.h"

#include <algorithm>
#include <cmath>

#include "llctrack/util/error.h"
#include "llctrack/util/xml.h"

namespace llctrack {
namespace {

int Integer(const XmlElement& element, const std::string& attribute, const std::string& path) {
  const double value = XmlNumber(element, attribute, path);
  if (!(value == std::floor(value) && value >= 0 && value <= 1e9)) {
    ThrowParseError(path, element.line,
                    "<" + element.name + "> attribute '" + attribute +
                        "' must be an integer from 0 to 1000000000");
  }
  return static_cast<int>(value);
}

double Quantile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  const size_t above = std::min(below + 1, values.size() - 1);
  return values[below] + (position - below) * (values[above] - values[below]);
}

}  // namespace

std::vector<PersonBox> ReadPersonBoxes(const std::string& path) {
  const std::vector<XmlElement> elements = ReadXmlElements(path);
  if (elements.front().name != "dataset") {
    ThrowParseError(
        path, elements.front().line,
        "not a PETS box file (root element <" + elements.front().name + ">, expected <dataset>)");
  }
  // The nearest enclosing element named `name`, or -1.
  const auto enclosing = [&](int index, const std::string& name) {
    for (int i = elements[index].parent; i >= 0; i = elements[i].parent) {
      if (elements[i].name == name) return i;
    }
    return -1;
  };
  std::vector<PersonBox> boxes;
  for (int i = 0; i < static_cast<int>(elements.size()); ++i) {
    const XmlElement& element = elements[i];
    if (element.name != "box") continue;
    const int object = enclosing(i, "object");
    const int frame = object < 0 ? -1 : enclosing(object, "frame");
    if (frame < 0) ThrowParseError(path, element.line, "<box> outside <frame><object>");
    PersonBox box;
    box.frame = Integer(elements[frame], "number", path);
    box.person = Integer(elements[object], "id", path);
    box.center_x_px = XmlNumber(element, "xc", path);
    box.center_y_px = XmlNumber(element, "yc", path);
    box.width_px = XmlNumber(element, "w", path);
    box.height_px = XmlNumber(element, "h", path);
    if (!(box.width_px > 0.0 && box.height_px > 0.0)) {
      ThrowParseError(path, element.line, "<box> needs positive w and h");
    }
    boxes.push_back(box);
  }
  return boxes;
}

BoxHeightCheck CheckBoxHeights(const Camera& camera, const std::vector<PersonBox>& boxes,
                               double person_height_mm) {
  if (!camera.ground_plane) throw Error("box height check: the camera has no ground plane");
  const Eigen::Vector3d up = camera.ground_plane->head<3>();
  std::vector<double> errors, ratios;
  for (const PersonBox& box : boxes) {
    const Eigen::Vector2d foot_px(box.center_x_px, box.center_y_px + 0.5 * box.height_px);
    const std::optional<Eigen::Vector3d> foot = GroundPointAtPixel(camera, foot_px);
    if (!foot) continue;
    const Eigen::Vector3d head = *foot + person_height_mm * up;
    if (!((camera.R * head + camera.t).z() > 0.0)) continue;
    const double projected = (camera.Project(head) - camera.Project(*foot)).norm();
    errors.push_back(projected - box.height_px);
    ratios.push_back(projected / box.height_px);
  }
  if (errors.empty()) throw Error("box height check: no box's foot point is on the ground in view");
  BoxHeightCheck check;
  check.boxes = static_cast<int>(errors.size());
  check.median_error_px = Quantile(errors, 0.5);
  double sum_abs = 0.0;
  for (double e : errors) sum_abs += std::abs(e);
  check.mean_abs_error_px = sum_abs / static_cast<double>(errors.size());
  check.p10_error_px = Quantile(errors, 0.1);
  check.p90_error_px = Quantile(errors, 0.9);
  check.median_ratio = Quantile(ratios, 0.5);
  return check;
}

}  // namespace llctrack
