// Stage 3d of locate, its first half: quadrilaterals that may be the face's outline, from the
// straight edges of the image (OutlineOptions in locate_stages.hpp; outline_candidates.cpp ranks
// and verifies them).
#include "locate/outline_quads.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace sg::locate {
namespace {

struct Segment {
  cv::Point2f a, b;
  double length() const { return cv::norm(b - a); }
  // a x + b y + c = 0, (a, b) a unit normal
  cv::Vec3d line() const {
    const cv::Point2f d = b - a;
    const double n = std::max(1e-9, length());
    return {-d.y / n, d.x / n, (d.y * a.x - d.x * a.y) / n};
  }
};

double line_distance(const cv::Vec3d& l, cv::Point2f p) {
  return std::abs(l[0] * p.x + l[1] * p.y + l[2]);
}

// Segments on one line joined: within 8 deg of each other, the four ends within 1.5 px of the
// line through the outermost two, and a gap of at most the shorter one's length. A side that
// texture, a highlight or the sampling's staircase breaks is found in pieces.
std::vector<Segment> merge_collinear(std::vector<Segment> s) {
  const double cos_max = std::cos(8 * CV_PI / 180);
  bool merged = true;
  while (merged) {
    merged = false;
    std::vector<cv::Vec3d> line(s.size());
    for (size_t i = 0; i < s.size(); ++i) line[i] = s[i].line();
    for (size_t i = 0; i < s.size(); ++i)
      for (size_t j = i + 1; j < s.size(); ++j) {
        const cv::Vec3d &li = line[i], &lj = line[j];
        if (std::abs(li[0] * lj[0] + li[1] * lj[1]) < cos_max) continue;
        const cv::Point2f u = (s[i].b - s[i].a) * static_cast<float>(1.0 / s[i].length());
        auto along = [&](cv::Point2f p) { return (p - s[i].a).dot(u); };
        const double i1 = s[i].length();
        const double j0 = std::min(along(s[j].a), along(s[j].b));
        const double j1 = std::max(along(s[j].a), along(s[j].b));
        const double gap = std::max(j0 - i1, -j1);
        if (gap > std::min(s[i].length(), s[j].length())) continue;
        const cv::Point2f ends[4] = {s[i].a, s[i].b, s[j].a, s[j].b};
        const cv::Point2f* lo = &ends[0];
        const cv::Point2f* hi = &ends[0];
        for (const cv::Point2f& e : ends) {
          if (along(e) < along(*lo)) lo = &e;
          if (along(e) > along(*hi)) hi = &e;
        }
        const Segment joined{*lo, *hi};
        const cv::Vec3d l = joined.line();
        bool fits = true;
        for (const cv::Point2f& e : ends) fits = fits && line_distance(l, e) <= 1.5;
        if (!fits) continue;
        s[i] = joined;
        line[i] = joined.line();
        s.erase(s.begin() + static_cast<long>(j));
        line.erase(line.begin() + static_cast<long>(j));
        merged = true;
        --j;
      }
  }
  return s;
}

// At most this many quadrilaterals from one image (a cluttered 640 x 480 scene gives about 3600).
constexpr size_t kMaxQuads = 4000;

// Quadrilaterals from segments meeting end to end: where two segments' lines cross within a
// tolerance of an end of each (2 px + 25 % of the segment, at most 8 px) at 20-160 deg, a
// junction. Four junctions in a cycle through both ends of each segment, three sides (a "U") or
// two (an "L"), in that order (outline_quads.hpp).

std::vector<Quad> segment_quads(const std::vector<Segment>& s, const cv::Matx33d& K, double face_w,
                                double face_h, const OutlineOptions& o) {
  struct Junction {
    int seg, end;  // the other segment and its end there
    cv::Point2f at;
  };
  const size_t n = s.size();
  std::vector<std::vector<Junction>> at_end(2 * n);  // index 2 * segment + end
  const double min_sin = std::sin(20 * CV_PI / 180);
  std::vector<cv::Vec3d> line(n);
  std::vector<double> end_tol(n);
  for (size_t i = 0; i < n; ++i) {
    line[i] = s[i].line();
    end_tol[i] = std::min(o.max_junction_gap_px, 2 + 0.25 * s[i].length());
  }
  auto dist2 = [](cv::Point2f p, cv::Point2f q) { return (p - q).dot(p - q); };
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      const double ti = end_tol[i], tj = end_tol[j];
      // Both ends within their tolerance of one crossing: two ends within the sum of each other.
      const float reach = static_cast<float>((ti + tj) * (ti + tj));
      if (dist2(s[i].a, s[j].a) > reach && dist2(s[i].a, s[j].b) > reach &&
          dist2(s[i].b, s[j].a) > reach && dist2(s[i].b, s[j].b) > reach)
        continue;
      const cv::Vec3d &li = line[i], &lj = line[j];
      if (std::abs(li[0] * lj[1] - li[1] * lj[0]) < min_sin) continue;
      const cv::Vec3d x = li.cross(lj);
      const cv::Point2f X(static_cast<float>(x[0] / x[2]), static_cast<float>(x[1] / x[2]));
      for (int ei = 0; ei < 2; ++ei)
        for (int ej = 0; ej < 2; ++ej) {
          if (cv::norm(X - (ei ? s[i].b : s[i].a)) > ti) continue;
          if (cv::norm(X - (ej ? s[j].b : s[j].a)) > tj) continue;
          at_end[2 * i + static_cast<size_t>(ei)].push_back({static_cast<int>(j), ej, X});
          at_end[2 * j + static_cast<size_t>(ej)].push_back({static_cast<int>(i), ei, X});
        }
    }
  std::vector<Quad> out;
  // Four sides first (the strongest evidence, kept when the cap below is reached).
  for (size_t s1 = 0; s1 < n; ++s1)
    for (const Junction& j1 : at_end[2 * s1 + 1])
      for (const Junction& j2 :
           at_end[2 * static_cast<size_t>(j1.seg) + static_cast<size_t>(1 - j1.end)]) {
        if (j2.seg == static_cast<int>(s1)) continue;
        for (const Junction& j3 :
             at_end[2 * static_cast<size_t>(j2.seg) + static_cast<size_t>(1 - j2.end)]) {
          if (j3.seg == static_cast<int>(s1) || j3.seg == j1.seg) continue;
          for (const Junction& j4 :
               at_end[2 * static_cast<size_t>(j3.seg) + static_cast<size_t>(1 - j3.end)]) {
            if (j4.seg != static_cast<int>(s1) || j4.end != 0) continue;
            out.push_back({j4.at, j1.at, j2.at, j3.at});
            if (out.size() >= kMaxQuads) return out;
          }
        }
      }
  // Three sides (a "U": a segment with a junction at each end, both others going the same way):
  // the rectangle's fourth side follows from the calibration and the face's size, for each of
  // the two ways its sides can lie (the vanishing point of the two parallel sides gives their
  // 3-D direction; the base's is the one perpendicular to it in the base's plane of sight).
  const cv::Matx33d Ki = K.inv();
  auto unit = [](const cv::Vec3d& v) { return v * (1.0 / std::max(1e-12, cv::norm(v))); };
  auto project = [&](const cv::Vec3d& X) {
    const cv::Vec3d p = K * X;
    return cv::Point2f(static_cast<float>(p[0] / p[2]), static_cast<float>(p[1] / p[2]));
  };
  for (size_t s2 = 0; s2 < n; ++s2)
    for (const Junction& ja : at_end[2 * s2])
      for (const Junction& jb : at_end[2 * s2 + 1]) {
        if (ja.seg == jb.seg) continue;
        const Segment& g1 = s[static_cast<size_t>(ja.seg)];
        const Segment& g3 = s[static_cast<size_t>(jb.seg)];
        const cv::Point2f A = ja.at, B = jb.at;
        const cv::Point2f free1 = ja.end ? g1.a : g1.b, free3 = jb.end ? g3.a : g3.b;
        const cv::Point2f base = B - A;
        // Both legs on the same side of the base.
        if (base.cross(free1 - A) * base.cross(free3 - B) <= 0) continue;
        const cv::Vec3d l1 = g1.line(), l2 = s[s2].line(), l3 = g3.line();
        cv::Vec3d d1 = unit(Ki * l1.cross(l3));
        const cv::Vec3d rA = Ki * cv::Vec3d(A.x, A.y, 1), rB = Ki * cv::Vec3d(B.x, B.y, 1);
        // d1's sign: from A towards the leg's free end.
        const cv::Point2f step = project(rA + 1e-3 * d1) - A;
        if (step.dot(free1 - A) < 0) d1 = -d1;
        cv::Vec3d d2 = unit(d1.cross(K.t() * l2));
        if ((project(rA + 1e-3 * d2) - A).dot(base) < 0) d2 = -d2;
        for (int way = 0; way < 2; ++way) {
          const double L2 = way ? face_h : face_w, L1 = way ? face_w : face_h;
          // lambda rA + L2 d2 = mu rB (least squares in lambda, mu).
          const Eigen::Matrix<double, 3, 2> M =
              (Eigen::Matrix<double, 3, 2>() << rA[0], -rB[0], rA[1], -rB[1], rA[2], -rB[2])
                  .finished();
          const Eigen::Vector3d rhs(-L2 * d2[0], -L2 * d2[1], -L2 * d2[2]);
          const Eigen::Vector2d lm = M.colPivHouseholderQr().solve(rhs);
          if (!(lm[0] > 0) || !(lm[1] > 0)) continue;
          const cv::Vec3d A3 = lm[0] * rA, B3 = lm[1] * rB;
          const cv::Vec3d D3 = A3 + L1 * d1, C3 = B3 + L1 * d1;
          if (C3[2] <= 0 || D3[2] <= 0) continue;
          const cv::Point2f C = project(C3), D = project(D3);
          // A leg much longer than its side is another edge.
          const double tol = 3 + 0.15 * cv::norm(D - A);
          if (cv::norm(free1 - A) > cv::norm(D - A) + tol) continue;
          if (cv::norm(free3 - B) > cv::norm(C - B) + tol) continue;
          out.push_back({A, B, C, D});
          if (out.size() >= kMaxQuads) return out;
        }
      }
  // Two sides (an "L" whose legs end at the face's other corners): the right angle and the two
  // sides' lengths make it a P3P problem, up to four rectangles.
  if (o.corner_quads) {
    const std::vector<cv::Point3f> obj3[2] = {
        {{0, 0, 0}, {static_cast<float>(face_w), 0, 0}, {0, static_cast<float>(face_h), 0}},
        {{0, 0, 0}, {static_cast<float>(face_h), 0, 0}, {0, static_cast<float>(face_w), 0}}};
    for (size_t s1 = 0; s1 < n; ++s1)
      for (int e1 = 0; e1 < 2; ++e1)
        for (const Junction& j : at_end[2 * s1 + static_cast<size_t>(e1)]) {
          if (j.seg < static_cast<int>(s1)) continue;  // each corner once
          const Segment& g3 = s[static_cast<size_t>(j.seg)];
          const cv::Point2f A = j.at;
          const cv::Point2f D = e1 ? s[s1].a : s[s1].b, B = j.end ? g3.a : g3.b;
          const std::vector<cv::Point2f> img = {A, B, D};
          for (int way = 0; way < 2; ++way) {
            std::vector<cv::Mat> rv, tv;
            try {
              cv::solveP3P(obj3[way], img, K, cv::noArray(), rv, tv, cv::SOLVEPNP_AP3P);
            } catch (const cv::Exception&) {
              continue;
            }
            for (size_t k = 0; k < rv.size(); ++k) {
              cv::Matx33d R;
              cv::Rodrigues(rv[k], R);
              const cv::Vec3d t(tv[k].at<double>(0), tv[k].at<double>(1), tv[k].at<double>(2));
              const cv::Vec3d C3 = R * cv::Vec3d(obj3[way][1].x, obj3[way][2].y, 0) + t;
              if (C3[2] <= 0) continue;
              out.push_back({A, B, project(C3), D});
              if (out.size() >= kMaxQuads) return out;
            }
          }
        }
  }
  return out;
}

}  // namespace

std::vector<Quad> outline_quads(const cv::Mat& smooth, const cv::Matx33d& K, double face_w,
                                double face_h, double min_side_px, const OutlineOptions& o) {
  std::vector<Segment> segments;
  {
    std::vector<cv::Vec4f> found;
    cv::createLineSegmentDetector(cv::LSD_REFINE_STD, o.lsd_scale)->detect(smooth, found);
    for (const cv::Vec4f& l : found) {
      Segment g{{l[0], l[1]}, {l[2], l[3]}};
      if (g.length() >= o.min_segment_px) segments.push_back(g);
    }
  }
  segments = merge_collinear(std::move(segments));
  // Two sources of outlines: cycles of four segments meeting at their ends (a textured face's
  // inner edges may cross its inside), and closed contours of the segments drawn (each a little
  // longer at both ends), for a side that is two segments.
  std::vector<Quad> raw = segment_quads(segments, K, face_w, face_h, o);
  {
    cv::Mat drawn = cv::Mat::zeros(smooth.size(), CV_8U);
    for (const Segment& g : segments) {
      const cv::Point2f u = (g.b - g.a) * static_cast<float>(o.segment_extend_px / g.length());
      cv::line(drawn, g.a - u, g.b + u, 255, 1, cv::LINE_8);
    }
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(drawn, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
    for (const auto& c : contours) {
      std::vector<cv::Point> hull, approx;
      cv::convexHull(c, hull);
      const double hull_area = cv::contourArea(hull);
      if (hull_area < min_side_px * min_side_px) continue;
      // An open chain's contour runs along both of its sides and encloses almost nothing.
      if (cv::contourArea(c) < o.min_fill * hull_area) continue;
      for (double eps : {0.03, 0.05, 0.08}) {
        cv::approxPolyDP(hull, approx, eps * cv::arcLength(hull, true), true);
        if (approx.size() <= 4) break;
      }
      if (approx.size() != 4 || !cv::isContourConvex(approx)) continue;
      if (cv::contourArea(approx) < o.min_fill * hull_area) continue;
      Quad q;
      for (const cv::Point& p : approx)
        q.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
      raw.push_back(q);
    }
  }

  return raw;
}

namespace {

// The line (a, b, c), a x + b y + c = 0 with (a, b) a unit normal, through the edge pixels near
// side p-q: within `band` px of it and between 12 % and 88 % of its length (the corners are
// rounded by blur). False with fewer than 6 such pixels or a fit turned more than 10 deg.
bool fit_side(const std::vector<cv::Point>& edge, cv::Point2f p, cv::Point2f q, double band,
              cv::Vec3d& line) {
  const cv::Point2f d = q - p;
  const double len = std::hypot(d.x, d.y);
  if (len < 4) return false;
  const cv::Point2d u(d.x / len, d.y / len), n(-u.y, u.x);
  std::vector<cv::Point2f> near;
  for (const cv::Point& e : edge) {
    const cv::Point2d r(e.x - p.x, e.y - p.y);
    const double along = r.dot(u), off = r.dot(n);
    if (along > 0.12 * len && along < 0.88 * len && std::abs(off) <= band)
      near.emplace_back(static_cast<float>(e.x), static_cast<float>(e.y));
  }
  if (near.size() < 6) return false;
  cv::Vec4f l;
  cv::fitLine(near, l, cv::DIST_HUBER, 0, 0.01, 0.01);
  if (std::abs(l[0] * u.x + l[1] * u.y) < std::cos(10 * CV_PI / 180)) return false;
  line = cv::Vec3d(-l[1], l[0], l[1] * l[2] - l[0] * l[3]);
  return true;
}

}  // namespace

Quad refine_outline(const Quad& quad, const std::vector<cv::Point>& edge, double band) {
  cv::Vec3d lines[4];
  bool ok[4];
  for (int i = 0; i < 4; ++i) ok[i] = fit_side(edge, quad[i], quad[(i + 1) % 4], band, lines[i]);
  Quad out = quad;
  for (int i = 0; i < 4; ++i) {
    const int prev = (i + 3) % 4;  // corner i joins side prev (into it) and side i (out of it)
    if (!ok[prev] || !ok[i]) continue;
    const cv::Vec3d x = lines[prev].cross(lines[i]);
    if (std::abs(x[2]) < 1e-9) continue;
    const cv::Point2f c(static_cast<float>(x[0] / x[2]), static_cast<float>(x[1] / x[2]));
    if (cv::norm(c - quad[i]) <= 2 * band) out[i] = c;
  }
  return out;
}

}  // namespace sg::locate
