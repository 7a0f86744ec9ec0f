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
  }
  return "none";
}

}  // namespace sg::locate
