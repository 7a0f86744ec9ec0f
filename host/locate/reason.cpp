// Names of locate's candidate refusals, as the JSON output and the logs spell them.
#include "locate/locate_stages.hpp"

namespace sg::locate {

const char* to_string(Reason r) {
  switch (r) {
    case Reason::none:
      return "none";
    case Reason::no_match:
      return "no_match";
    case Reason::too_few_inliers:
      return "too_few_inliers";
    case Reason::ambiguous:
      return "ambiguous";
    case Reason::out_of_depth_range:
      return "out_of_depth_range";
    case Reason::implausible_outline:
      return "implausible_outline";
    case Reason::left_alignment_failed:
      return "left_alignment_failed";
    case Reason::few_stereo_matches:
      return "few_stereo_matches";
    case Reason::no_pose:
      return "no_pose";
    case Reason::right_alignment_failed:
      return "right_alignment_failed";
    case Reason::stereo_disagreement:
      return "stereo_disagreement";
    case Reason::not_planar:
      return "not_planar";
    case Reason::high_reprojection:
      return "high_reprojection";
    case Reason::centre_mismatch:
      return "centre_mismatch";
    case Reason::uncertain_pose:
      return "uncertain_pose";
  }
  return "none";
}

}  // namespace sg::locate
