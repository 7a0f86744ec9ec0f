#include "track/track_eval.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace sg::track {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) {
    c.erase(0, c.find_first_not_of(" \t\r"));
    c.erase(c.find_last_not_of(" \t\r") + 1);
    out.push_back(c);
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double poly(const std::vector<double>& c, double x) {
  double y = 0;
  for (size_t k = c.size(); k-- > 0;) y = y * x + c[k];
  return y;
}

double dpoly(const std::vector<double>& c, double x) {
  double y = 0;
  for (size_t k = c.size(); k-- > 1;) y = y * x + k * c[k];
  return y;
}

std::vector<double> fit_poly(const std::vector<double>& x, const std::vector<double>& y, int deg) {
  Eigen::MatrixXd A(x.size(), deg + 1);
  Eigen::VectorXd b(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    double p = 1;
    for (int k = 0; k <= deg; ++k, p *= x[i]) A(i, k) = p;
    b(i) = y[i];
  }
  const Eigen::VectorXd c = A.colPivHouseholderQr().solve(b);
  return std::vector<double>(c.data(), c.data() + c.size());
}

}  // namespace

std::vector<TimedPoint> read_points_csv(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read " + path);
  std::string line;
  if (!std::getline(f, line)) throw std::runtime_error(path + ": empty file");
  const std::vector<std::string> head = split(line);
  auto col = [&](const char* name) {
    const auto it = std::find(head.begin(), head.end(), name);
    return it == head.end() ? -1 : static_cast<int>(it - head.begin());
  };
  const int ct = col("t"), cx = col("x"), cy = col("y"), cz = col("z"), cf = col("found");
  if (ct < 0 || cx < 0 || cy < 0 || cz < 0)
    throw std::runtime_error(path + ": the header needs columns t, x, y, z (got '" + line + "')");
  std::vector<TimedPoint> out;
  for (int n = 2; std::getline(f, line); ++n) {
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> c = split(line);
    if (c.size() < head.size())
      throw std::runtime_error(path + ":" + std::to_string(n) + ": " + std::to_string(c.size()) +
                               " fields, the header has " + std::to_string(head.size()));
    if (cf >= 0 && c[cf] != "1") continue;
    if (c[cx].empty() || c[cy].empty() || c[cz].empty()) continue;  // no distance: no point
    try {
      size_t used = 0;
      auto num = [&](const std::string& s) {
        const double v = std::stod(s, &used);
        if (used != s.size() || !std::isfinite(v)) throw std::invalid_argument(s);
        return v;
      };
      out.push_back({num(c[ct]), {num(c[cx]), num(c[cy]), num(c[cz])}});
    } catch (const std::exception&) {
      throw std::runtime_error(path + ":" + std::to_string(n) + ": not a number in '" + line + "'");
    }
  }
  return out;
}

Eigen::Vector3d TrackEvaluation::curve(double uu) const {
  return centroid + uu * direction + poly(coeff1, uu / u_scale) * e1 +
         poly(coeff2, uu / u_scale) * e2;
}

TrackEvaluation evaluate_track(const std::vector<TimedPoint>& track,
                               const std::vector<TimedPoint>& ref, const EvalOptions& o) {
  if (o.degree < 1 || o.degree > 10) throw EvalError("--degree must be 1..10");
  if (static_cast<int>(ref.size()) < o.degree + 2)
    throw EvalError("the reference has " + std::to_string(ref.size()) + " points, a degree-" +
                    std::to_string(o.degree) + " fit needs at least " +
                    std::to_string(o.degree + 2));
  TrackEvaluation ev;
  ev.bias_removed = o.remove_bias;
  // 1. Main direction and the curve.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const TimedPoint& r : ref) c += r.p;
  c /= static_cast<double>(ref.size());
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const TimedPoint& r : ref) S += (r.p - c) * (r.p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  ev.direction = es.eigenvectors().col(2);
  ev.e1 = es.eigenvectors().col(1);
  ev.e2 = ev.direction.cross(ev.e1);
  ev.centroid = c;
  std::vector<double> ur, a1, a2;
  double umin = 1e300, umax = -1e300, tmin = 1e300, tmax = -1e300;
  for (const TimedPoint& r : ref) {
    const Eigen::Vector3d q = r.p - c;
    ur.push_back(q.dot(ev.direction));
    a1.push_back(q.dot(ev.e1));
    a2.push_back(q.dot(ev.e2));
    umin = std::min(umin, ur.back());
    umax = std::max(umax, ur.back());
    tmin = std::min(tmin, r.t);
    tmax = std::max(tmax, r.t);
  }
  ev.u_scale = std::max(std::abs(umin), std::abs(umax));
  if (!(ev.u_scale > 0)) throw EvalError("the reference does not move");
  for (double& u : ur) u /= ev.u_scale;
  ev.coeff1 = fit_poly(ur, a1, o.degree);
  ev.coeff2 = fit_poly(ur, a2, o.degree);

  // 2. The tracked points that overlap the reference in time.
  std::vector<Eigen::Vector3d> q;
  for (const TimedPoint& p : track)
    if (p.t >= tmin && p.t <= tmax) q.push_back(p.p);
  if (q.empty())
    throw EvalError("track and reference do not overlap in time (reference " +
                    std::to_string(tmin) + " .. " + std::to_string(tmax) + " s, track " +
                    (track.empty() ? std::string("empty")
                                   : std::to_string(track.front().t) + " .. " +
                                         std::to_string(track.back().t) + " s") +
                    ")");
  auto lateral = [&](const Eigen::Vector3d& p, Eigen::Vector2d& l, Eigen::Matrix<double, 2, 3>& J,
                     double& u) {
    const Eigen::Vector3d d = p - c;
    u = d.dot(ev.direction);
    const double x = u / ev.u_scale;
    l << d.dot(ev.e1) - poly(ev.coeff1, x), d.dot(ev.e2) - poly(ev.coeff2, x);
    // d l / d p (the bias enters as p - b: d l / d b = -J)
    J.row(0) = ev.e1.transpose() - dpoly(ev.coeff1, x) / ev.u_scale * ev.direction.transpose();
    J.row(1) = ev.e2.transpose() - dpoly(ev.coeff2, x) / ev.u_scale * ev.direction.transpose();
  };
  // Within the reference's extent along d (with a small margin).
  const double margin = 0.02 * (umax - umin);
  std::vector<Eigen::Vector3d> kept;
  for (const Eigen::Vector3d& p : q) {
    const double u = (p - c).dot(ev.direction);
    if (u >= umin - margin && u <= umax + margin) kept.push_back(p);
  }
  if (kept.size() < 3)
    throw EvalError("only " + std::to_string(kept.size()) +
                    " tracked points lie along the reference (need 3)");
  ev.points = static_cast<int>(kept.size());

  // 3. The bias: Gauss-Newton on sum |l(p_i - b)|^2.
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  double sq = 0;
  for (int it = 0; it < 5; ++it) {
    N.setZero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    sq = 0;
    for (const Eigen::Vector3d& p : kept) {
      Eigen::Vector2d l;
      Eigen::Matrix<double, 2, 3> J;
      double u;
      lateral(p - b, l, J, u);
      N += J.transpose() * J;  // l(b + db) ~ l - J db
      g += J.transpose() * l;
      sq += l.squaredNorm();
    }
    // Along d the information comes only from the curve's slope: fix it when too weak.
    const double along = ev.direction.dot(N * ev.direction);
    ev.bias_along_observable = along > 1e-3 * N.trace();
    Eigen::Matrix3d Nr = N;
    if (!ev.bias_along_observable) Nr += N.trace() * ev.direction * ev.direction.transpose();
    const Eigen::Vector3d db = Nr.ldlt().solve(g);
    b += db;
    if (db.norm() < 1e-12) break;
  }
  const int unknowns = ev.bias_along_observable ? 3 : 2;
  const double dof = std::max(1, 2 * ev.points - unknowns);
  const double sigma0_sq = sq / dof;
  Eigen::Matrix3d C;
  if (ev.bias_along_observable) {
    C = sigma0_sq * N.inverse();
  } else {
    Eigen::Matrix<double, 3, 2> E;
    E << ev.e1, ev.e2;
    const Eigen::Matrix2d N2 = E.transpose() * N * E;
    C = E * (sigma0_sq * N2.inverse()) * E.transpose();
  }
  ev.bias_m = b;
  ev.bias_sigma_m = C.diagonal().cwiseMax(0).cwiseSqrt();

  // 4. Deviations.
  const Eigen::Vector3d removed = o.remove_bias ? b : Eigen::Vector3d::Zero();
  double sum = 0, sum2 = 0;
  for (const Eigen::Vector3d& p : kept) {
    Eigen::Vector2d l;
    Eigen::Matrix<double, 2, 3> J;
    double u;
    lateral(p - removed, l, J, u);
    const double d = l.norm();
    ev.u.push_back(u);
    ev.lateral.push_back(d);
    sum += d;
    sum2 += d * d;
    ev.lateral_max_m = std::max(ev.lateral_max_m, d);
  }
  ev.lateral_mean_m = sum / ev.points;
  ev.lateral_rms_m = std::sqrt(sum2 / ev.points);
  return ev;
}

}  // namespace sg::track
