// Image list arguments of the stereo subcommands: a glob ("calib/left*.jpg"), a folder (all
// .png/.jpg/.jpeg/.bmp/.tif in it) or a comma-separated list of files; sorted by name.
#pragma once

#include <glob.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace sg::cli {

inline std::vector<std::string> expand_images(const std::string& spec, const std::string& what) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  if (spec.find(',') != std::string::npos) {
    size_t start = 0;
    while (start <= spec.size()) {
      const size_t end = std::min(spec.find(',', start), spec.size());
      if (end > start) out.push_back(spec.substr(start, end - start));
      start = end + 1;
    }
  } else if (fs::is_directory(spec)) {
    for (const auto& e : fs::directory_iterator(spec)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif")
        out.push_back(e.path().string());
    }
  } else {
    glob_t g{};
    if (::glob(spec.c_str(), 0, nullptr, &g) == 0)
      for (size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
    globfree(&g);
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) throw std::invalid_argument(what + " '" + spec + "': no image files match");
  return out;
}

}  // namespace sg::cli
