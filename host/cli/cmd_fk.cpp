// stereograsp fk --arm FILE --joints Q1..Q6 [--json]: TCP pose (base frame) of a joint vector.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

#include "arm_args.hpp"

namespace {

struct FkOptions {
  std::string arm;
  std::vector<double> joints;
  bool json = false;
  bool flange = false;
};

void run_fk(const FkOptions& o) {
  const sg::cli::LoadedArm a = sg::cli::load_arm(o.arm);
  double q[armfw::kMaxJoints];
  sg::cli::joints_from(o.joints, "--joints", q);
  const armfw::Transform<double> t =
      o.flange ? armfw::fk_flange(a.model, q) : armfw::fk_tcp(a.model, q);
  const armfw::Quat<double> r = armfw::to_quat(t.R);
  if (o.json) {
    nlohmann::json j;
    j["position"] = {t.p.x, t.p.y, t.p.z};
    j["quaternion"] = {r.w, r.x, r.y, r.z};
    std::cout << j.dump() << "\n";
  } else {
    std::printf("position   %.9f %.9f %.9f m\nquaternion %.9f %.9f %.9f %.9f (w x y z)\n", t.p.x,
                t.p.y, t.p.z, r.w, r.x, r.y, r.z);
  }
}

void add_fk(CLI::App& app) {
  auto o = std::make_shared<FkOptions>();
  CLI::App* c =
      app.add_subcommand("fk", "Forward kinematics: TCP pose in the base frame (m, w x y z)");
  c->group("Arm");
  c->add_option("--arm", o->arm, "arm file (firmware/arms/*.yaml)")->required();
  c->add_option("--joints", o->joints, "six joint angles, rad")->required()->expected(6);
  c->add_flag("--flange", o->flange, "report the flange instead of the TCP");
  c->add_flag("--json", o->json, "print JSON");
  c->callback([o] { run_fk(*o); });
}

}  // namespace

SG_CLI_COMMAND(fk, add_fk);
