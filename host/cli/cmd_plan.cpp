// stereograsp plan --arm FILE --from Q1..Q6 --to Q1..Q6 [--speed S] [--csv FILE|-] [--json]:
// the synchronised jerk-limited joint trajectory the firmware would run, with its duration
// and optionally its samples (default 1 kHz) as CSV.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "arm_args.hpp"
#include "core/motion/joint_trajectory.hpp"

namespace {

struct PlanOptions {
  std::string arm;
  std::vector<double> from, to;
  double speed = 1.0;
  double rate_hz = 1000;
  std::string csv;
  bool json = false;
};

void write_csv(std::ostream& out, const armfw::JointTrajectory<double>& tr, double rate_hz) {
  out << "t";
  for (const char* k : {"q", "v", "a"})
    for (int i = 1; i <= armfw::kMaxJoints; ++i) out << "," << k << i;
  out << "\n";
  const long n = static_cast<long>(tr.duration() * rate_hz) + 1;
  char buf[64];
  for (long k = 0; k <= n; ++k) {
    const double t = k / rate_hz;
    double q[armfw::kMaxJoints], v[armfw::kMaxJoints], a[armfw::kMaxJoints];
    tr.sample(t, q, v, a);
    std::snprintf(buf, sizeof buf, "%.6f", t);
    out << buf;
    for (const double* arr : {q, v, a})
      for (int i = 0; i < armfw::kMaxJoints; ++i) {
        std::snprintf(buf, sizeof buf, ",%.9g", arr[i]);
        out << buf;
      }
    out << "\n";
  }
}

void run_plan(const PlanOptions& o) {
  const sg::cli::LoadedArm a = sg::cli::load_arm(o.arm);
  double q0[armfw::kMaxJoints], q1[armfw::kMaxJoints];
  sg::cli::joints_from(o.from, "--from", q0);
  sg::cli::joints_from(o.to, "--to", q1);
  if (!(o.speed > 0 && o.speed <= 1)) throw sg::cli::Failure("--speed: must be in (0, 1]", 2);
  if (!(o.rate_hz >= 1 && o.rate_hz <= 100000))
    throw sg::cli::Failure("--rate: must be 1..100000 Hz", 2);
  for (int i = 0; i < armfw::kMaxJoints; ++i) {
    const armfw::JointConfig& j = a.config.joints[i];
    for (const double* q : {q0, q1})
      if (q[i] < j.q_min || q[i] > j.q_max)
        throw sg::cli::Failure(std::string(q == q0 ? "--from" : "--to") + ": joint " +
                                   std::to_string(i + 1) + " = " + std::to_string(q[i]) +
                                   " outside its limits [" + std::to_string(j.q_min) + ", " +
                                   std::to_string(j.q_max) + "]",
                               3);
  }
  armfw::JointLimits<double> lim[armfw::kMaxJoints];
  for (int i = 0; i < armfw::kMaxJoints; ++i)
    lim[i] = {a.config.joints[i].v_max, a.config.joints[i].a_max, a.config.joints[i].j_max};
  armfw::JointTrajectory<double> tr;
  if (!tr.plan(armfw::kMaxJoints, q0, nullptr, nullptr, q1, lim, o.speed))
    throw sg::cli::Failure("planning failed: inputs or limits not usable", 1);
  long samples = 0;
  if (!o.csv.empty()) {
    samples = static_cast<long>(tr.duration() * o.rate_hz) + 2;
    if (o.csv == "-") {
      write_csv(std::cout, tr, o.rate_hz);
    } else {
      std::ofstream f(o.csv);
      if (!f) throw sg::cli::Failure(o.csv + ": cannot be written", 1);
      write_csv(f, tr, o.rate_hz);
    }
  }
  if (o.json) {
    nlohmann::json j;
    j["duration"] = tr.duration();
    j["joints"] = armfw::kMaxJoints;
    if (!o.csv.empty()) {
      j["samples"] = samples;
      j["rate_hz"] = o.rate_hz;
    }
    (o.csv == "-" ? std::cerr : std::cout) << j.dump() << "\n";
  } else if (o.csv != "-") {
    std::printf("duration %.6f s\n", tr.duration());
  }
}

void add_plan(CLI::App& app) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* c =
      app.add_subcommand("plan", "Synchronised jerk-limited joint trajectory: duration, samples");
  c->group("Arm");
  c->add_option("--arm", o->arm, "arm file (firmware/arms/*.yaml)")->required();
  c->add_option("--from", o->from, "start joints at rest, rad")->required()->expected(6);
  c->add_option("--to", o->to, "target joints, rad")->required()->expected(6);
  c->add_option("--speed", o->speed, "speed scale (0, 1]");
  c->add_option("--rate", o->rate_hz, "CSV sample rate, Hz (default 1000)");
  c->add_option("-o,--csv", o->csv, "write samples t,q1..q6,v1..v6,a1..a6 to FILE ('-' = stdout)");
  c->add_flag("--json", o->json, "print JSON (to stderr when the CSV goes to stdout)");
  c->callback([o] { run_plan(*o); });
}

}  // namespace

SG_CLI_COMMAND(plan, add_plan);
