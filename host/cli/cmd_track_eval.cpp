// `stereograsp track-eval --track OURS.csv --reference REF.csv [--degree 4] [--plot out.png]
// [--no-bias] [--json]`: the lateral deviation of a tracked path from a polynomial fit of a
// reference track (the IATS paper's sec. 4), with the systematic offset estimated by least
// squares (host/track/track_eval.hpp). Exit status: 0 done, 2 bad input (a missing or malformed
// file, no overlap in time), 1 the plot could not be written.
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "track/track_eval.hpp"

namespace {

namespace st = sg::track;
using sg::cli::Failure;

struct EvalArgs {
  std::string track, reference, plot;
  int degree = 4;
  bool no_bias = false, json = false;
};

// Two panels: the tracks seen across the main direction (u against the larger lateral axis,
// the reference grey, the fitted curve blue, ours red) and the lateral deviation along u (mm).
void draw_plot(const std::string& path, const st::TrackEvaluation& ev,
               const std::vector<st::TimedPoint>& track, const std::vector<st::TimedPoint>& ref) {
  const int W = 1000, H = 700, m = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar::all(255));
  double umin = 1e300, umax = -1e300, amin = 1e300, amax = -1e300;
  auto coords = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - ev.centroid;
    return cv::Point2d(d.dot(ev.direction), d.dot(ev.e1));
  };
  for (const auto& r : ref) {
    const cv::Point2d q = coords(r.p);
    umin = std::min(umin, q.x);
    umax = std::max(umax, q.x);
    amin = std::min(amin, q.y);
    amax = std::max(amax, q.y);
  }
  const double pad = std::max(0.005, 0.2 * (amax - amin));
  amin -= pad;
  amax += pad;
  auto top = [&](const cv::Point2d& q) {
    return cv::Point(cvRound(m + (q.x - umin) / (umax - umin) * (W - 2 * m)),
                     cvRound(m + (amax - q.y) / (amax - amin) * (H / 2 - 2 * m)));
  };
  for (const auto& r : ref) cv::circle(img, top(coords(r.p)), 1, cv::Scalar(160, 160, 160), -1);
  for (int i = 0; i <= 200; ++i) {
    const double u0 = umin + (umax - umin) * i / 200, u1 = umin + (umax - umin) * (i + 1) / 200;
    if (i < 200)
      cv::line(img, top(coords(ev.curve(u0))), top(coords(ev.curve(u1))), cv::Scalar(200, 0, 0), 2);
  }
  const Eigen::Vector3d b = ev.bias_removed ? ev.bias_m : Eigen::Vector3d::Zero();
  for (const auto& p : track) cv::circle(img, top(coords(p.p - b)), 3, cv::Scalar(0, 0, 220), -1);
  cv::putText(img, "tracks across the main direction (grey: reference, blue: fit, red: ours)",
              {m, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar::all(0), 1, cv::LINE_AA);
  const double dmax = std::max(1e-4, ev.lateral_max_m * 1.1);
  auto bottom = [&](double u, double d) {
    return cv::Point(cvRound(m + (u - umin) / (umax - umin) * (W - 2 * m)),
                     cvRound(H - m - d / dmax * (H / 2 - 2 * m)));
  };
  cv::line(img, bottom(umin, 0), bottom(umax, 0), cv::Scalar::all(0), 1);
  for (size_t i = 0; i < ev.u.size(); ++i)
    cv::line(img, bottom(ev.u[i], 0), bottom(ev.u[i], ev.lateral[i]), cv::Scalar(0, 0, 220), 2);
  char text[200];
  std::snprintf(text, sizeof text,
                "lateral deviation along the track: mean %.2f mm, rms %.2f mm, max %.2f mm",
                ev.lateral_mean_m * 1e3, ev.lateral_rms_m * 1e3, ev.lateral_max_m * 1e3);
  cv::putText(img, text, {m, H / 2 + 30}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar::all(0), 1,
              cv::LINE_AA);
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception&) {
  }
  if (!ok) throw Failure("cannot write plot " + path, 1);
}

void run(const EvalArgs& a) {
  std::vector<st::TimedPoint> track, ref;
  st::TrackEvaluation ev;
  try {
    track = st::read_points_csv(a.track);
    ref = st::read_points_csv(a.reference);
    st::EvalOptions o;
    o.degree = a.degree;
    o.remove_bias = !a.no_bias;
    ev = st::evaluate_track(track, ref, o);
  } catch (const std::runtime_error& e) {
    throw Failure(e.what(), 2);
  }
  if (!a.plot.empty()) draw_plot(a.plot, ev, track, ref);
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
  nlohmann::json j{{"points", ev.points},
                   {"lateral_mean_m", ev.lateral_mean_m},
                   {"lateral_rms_m", ev.lateral_rms_m},
                   {"lateral_max_m", ev.lateral_max_m},
                   {"bias_m", vec(ev.bias_m)},
                   {"bias_sigma_m", vec(ev.bias_sigma_m)},
                   {"bias_along_observable", ev.bias_along_observable},
                   {"bias_removed", ev.bias_removed},
                   {"direction", vec(ev.direction)},
                   {"degree", a.degree}};
  if (a.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%d points: lateral deviation mean %.3f mm, rms %.3f mm, max %.3f mm\n", ev.points,
              ev.lateral_mean_m * 1e3, ev.lateral_rms_m * 1e3, ev.lateral_max_m * 1e3);
  std::printf("bias %.3f %.3f %.3f mm (+- %.3f %.3f %.3f mm)%s%s\n", ev.bias_m.x() * 1e3,
              ev.bias_m.y() * 1e3, ev.bias_m.z() * 1e3, ev.bias_sigma_m.x() * 1e3,
              ev.bias_sigma_m.y() * 1e3, ev.bias_sigma_m.z() * 1e3,
              ev.bias_along_observable ? "" : ", none along the (straight) track",
              ev.bias_removed ? ", removed" : ", kept (--no-bias)");
}

void add_track_eval(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  auto* c = app.add_subcommand(
      "track-eval", "Lateral deviation of a tracked path from a reference track, bias estimated");
  c->group("Station");
  c->add_option("--track", a->track, "our track: CSV with t,x,y,z (track run's log)")->required();
  c->add_option("--reference", a->reference, "reference track: CSV t,x,y,z (s, m)")->required();
  c->add_option("--degree", a->degree, "degree of the reference's polynomial fit (the paper: 4)")
      ->check(CLI::Range(1, 10));
  c->add_option("--plot", a->plot, "write a plot of both tracks and the deviations (PNG)");
  c->add_flag("--no-bias", a->no_bias, "keep the systematic offset (it is still estimated)");
  c->add_flag("--json", a->json, "print the result as JSON");
  c->callback([a] { run(*a); });
}

}  // namespace

SG_CLI_COMMAND(track_eval, add_track_eval);
