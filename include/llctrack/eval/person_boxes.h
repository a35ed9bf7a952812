// Per-person image boxes in the PETS 2009 annotation format
//   <dataset><frame number="N"><objectlist>
//     <object id="K"><box h= w= xc= yc=/></object> ...
// (pixels; xc, yc the box centre), and a check of a calibration against them:
// a person of known height standing at a box's foot point should look as tall
// as the box.
#pragma once

#include <string>
#include <vector>

#include "llctrack/camera/camera.h"

namespace llctrack {

struct PersonBox {
  int frame = 0;   // the file's frame number (the video's, from 0)
  int person = 0;  // the object id
  double center_x_px = 0.0;
  double center_y_px = 0.0;
  double width_px = 0.0;   // > 0
  double height_px = 0.0;  // > 0
};

// Every box of the file, in file order. Throws llctrack::Error
// "path[:line]: problem" for malformed XML, a root other than <dataset>, a
// <box> outside <object> or <object> outside <frame>, missing or non-numeric
// attributes, frame numbers or ids that are not integers from 0 to 10^9, and non-positive sizes.
std::vector<PersonBox> ReadPersonBoxes(const std::string& path);

struct BoxHeightCheck {
  int boxes = 0;                 // boxes whose foot point lies on the ground in view
  double median_error_px = 0.0;  // projected height - box height, pixels
  double mean_abs_error_px = 0.0;
  double p10_error_px = 0.0;  // 10th and 90th percentiles of the error
  double p90_error_px = 0.0;
  double median_ratio = 0.0;  // projected height / box height
};

// For each box, a vertical segment (along the ground normal) of
// `person_height_mm` standing on the ground point under the box's bottom
// centre, projected through `camera`; its image length is compared with the
// box height. Throws llctrack::Error when the camera has no ground plane or
// no box's foot point meets the ground.
BoxHeightCheck CheckBoxHeights(const Camera& camera, const std::vector<PersonBox>& boxes,
                               double person_height_mm);

}  // namespace llctrack
