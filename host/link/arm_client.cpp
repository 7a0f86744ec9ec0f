#include "link/arm_client.hpp"

#include <random>

#include "codec/crc32c.hpp"
#include "codec/packet.hpp"
#include "core/config_wire.hpp"

namespace sg::link {

const char* nack_name(armlink_NackReason r) {
  switch (r) {
    case armlink_NackReason_NACK_NONE:
      return "none";
    case armlink_NackReason_NACK_MALFORMED:
      return "malformed";
    case armlink_NackReason_NACK_BAD_STATE:
      return "bad_state";
    case armlink_NackReason_NACK_OUT_OF_LIMITS:
      return "out_of_limits";
    case armlink_NackReason_NACK_UNREACHABLE:
      return "unreachable";
    case armlink_NackReason_NACK_ORIENTATION:
      return "orientation_unreachable";
    case armlink_NackReason_NACK_ALL_BRANCHES_LIMITED:
      return "all_branches_out_of_limits";
    case armlink_NackReason_NACK_BAD_QUATERNION:
      return "bad_quaternion";
    case armlink_NackReason_NACK_BAD_CONFIG:
      return "bad_config";
    case armlink_NackReason_NACK_UNSUPPORTED_ARM:
      return "unsupported_arm";
    case armlink_NackReason_NACK_SINGULAR_PATH:
      return "singular_path";
    case armlink_NackReason_NACK_BUSY:
      return "busy";
    case armlink_NackReason_NACK_FLASH:
      return "flash_write_failed";
    case armlink_NackReason_NACK_NOT_CONNECTED:
      return "not_connected";
    case armlink_NackReason_NACK_CANCELLED:
      return "cancelled";
  }
  return "unknown";
}

const char* state_name(armlink_ArmState s) {
  static const char* n[] = {"disconnected", "idle",  "moving", "stopping",
                            "stopped",      "fault", "estop"};
  return (s >= 0 && s <= 6) ? n[s] : "unknown";
}

const char* phase_name(armlink_MotionPhase p) {
  static const char* n[] = {"none",    "joint_move", "to_pregrasp", "approach", "grip",
                            "retreat", "to_place",   "release",     "homing",   "done"};
  return (p >= 0 && p <= 9) ? n[p] : "unknown";
}

const char* fault_name(armlink_FaultCode f) {
  static const char* n[] = {"none",  "host_timeout", "hard_fault", "watchdog_reset",
                            "limit", "ik_lost",      "rx_overflow"};
  return (f >= 0 && f <= 6) ? n[f] : "unknown";
}

std::string Result::error_text() const {
  if (ok) return "ok";
  std::string s = std::string("NACK ") + nack_name(reason);
  if (!detail.empty()) s += ": " + detail;
  return s;
}

ArmClient::ArmClient(const std::string& port, ClientOptions opt)
    : port_(port),
      opt_(opt),
      tx_(std::make_unique<SerialTransport>(port, opt.baud)),
      t0_(std::chrono::steady_clock::now()),
      window_(opt.ack_timeout_ms, uint8_t(opt.max_tries)) {
  io_ = std::thread([this] { io_loop(); });
}

ArmClient::~ArmClient() {
  stop_ = true;
  if (io_.joinable()) io_.join();
}

uint32_t ArmClient::now_ms() const {
  return uint32_t(
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0_)
          .count());
}

void ArmClient::send_frame(const uint8_t* f, size_t n) {
  std::lock_guard<std::mutex> lk(write_mu_);
  tx_->write(f, n);
  frames_tx_.fetch_add(1);
}

void ArmClient::send_heartbeat() {
  armlink_Packet p = armlink_Packet_init_zero;
  p.which_body = armlink_Packet_heartbeat_tag;
  p.body.heartbeat.uptime_ms = now_ms();
  uint8_t f[64];
  const size_t n = armlink::packet_to_frame(p, f, sizeof f);
  send_frame(f, n);
}

void ArmClient::io_loop() {
  armlink::Deframer deframer;
  uint8_t buf[512];
  uint32_t last_hb = 0;
  try {
    while (!stop_) {
      const size_t n = tx_->read(buf, sizeof buf, 10);
      for (size_t i = 0; i < n; ++i) {
        if (deframer.push(buf[i])) handle_payload(deframer.payload(), deframer.size());
      }
      const uint32_t now = now_ms();
      {
        std::lock_guard<std::mutex> lk(mu_);
        stats_.rx_errors = deframer.errors();
        // Retransmit what has not been answered in time, oldest first.
        while (armlink::HostWindow::Slot* s = window_.due(now)) {
          if (s->tries > window_.max_tries()) {
            given_up_[s->seq] = true;
            window_.release(s);
            cv_.notify_all();
            continue;
          }
          ++stats_.retransmits;
          std::vector<uint8_t> copy(s->frame, s->frame + s->len);
          send_frame(copy.data(), copy.size());
        }
        if (hello_ && rx_seen_ && now > last_rx_ms_ && now - last_rx_ms_ > opt_.mcu_silence_ms) {
          failure_ = "serial port " + port_ + ": the controller fell silent for " +
                     std::to_string(opt_.mcu_silence_ms) + " ms";
          failed_ = true;
          cv_.notify_all();
        }
      }
      if (session_id_ != 0 && now - last_hb >= opt_.heartbeat_ms) {
        send_heartbeat();
        last_hb = now;
      }
    }
  } catch (const LinkError& e) {
    std::lock_guard<std::mutex> lk(mu_);
    failure_ = e.what();
    failed_ = true;
    cv_.notify_all();
  }
}

void ArmClient::handle_payload(const uint8_t* payload, size_t len) {
  armlink_Packet p;
  if (!armlink::packet_from_payload(payload, len, &p)) return;
  // Unsolicited telemetry goes to the callback first, so that whoever waits on it (wait_idle)
  // wakes only after the callback has seen the same frame.
  if (p.which_body == armlink_Packet_reply_tag &&
      p.body.reply.which_body == armlink_Reply_telemetry_tag && p.ack == 0) {
    std::function<void(const armlink_Telemetry&)> cb;
    {
      std::lock_guard<std::mutex> lk(mu_);
      cb = telemetry_cb_;
    }
    if (cb) cb(p.body.reply.body.telemetry);
  }
  {
    std::lock_guard<std::mutex> lk(mu_);
    ++stats_.frames_rx;
    last_rx_ms_ = now_ms();
    rx_seen_ = true;
    switch (p.which_body) {
      case armlink_Packet_hello_reply_tag: {
        const armlink_HelloReply& h = p.body.hello_reply;
        if (h.session_id == 0) {
          ready_seen_ = true;  // READY banner (reset) or version refusal
          if (session_id_ != 0 && hello_) {
            failure_ = "serial port " + port_ + ": the controller reset during the session";
            failed_ = true;
          }
        } else if (h.session_id == session_id_) {
          hello_ = HelloInfo{h.protocol_version, h.firmware_build, h.arm_model,
                             h.joint_count,      h.last_fault,     h.heartbeat_timeout_ms};
          if (h.heartbeat_timeout_ms != 0 && h.heartbeat_timeout_ms < 2 * opt_.heartbeat_ms) {
            failure_ = "controller on " + port_ + " applies a host watchdog of " +
                       std::to_string(h.heartbeat_timeout_ms) +
                       " ms, shorter than two heartbeat periods (2 x " +
                       std::to_string(opt_.heartbeat_ms) +
                       " ms): ask for a longer watchdog or send heartbeats more often";
            failed_ = true;
          }
        }
        if (h.protocol_version != armlink_ProtocolVersion_PROTOCOL_VERSION_CURRENT) {
          failure_ = "controller on " + port_ + " speaks protocol version " +
                     std::to_string(h.protocol_version) + ", this host speaks " +
                     std::to_string(armlink_ProtocolVersion_PROTOCOL_VERSION_CURRENT);
          failed_ = true;
        }
        cv_.notify_all();
        return;
      }
      case armlink_Packet_reply_tag: {
        const armlink_Reply& r = p.body.reply;
        if (r.which_body == armlink_Reply_telemetry_tag) {
          telemetry_ = r.body.telemetry;
          ++telemetry_count_;
          ++stats_.telemetry;
        }
        if (p.ack != 0) {
          if (!window_.complete(p.ack)) {
            ++stats_.duplicate_replies;  // answer to a retransmission already answered
            break;
          }
          Result res;
          res.seq = p.ack;
          res.reply = r;
          res.ok = r.which_body != armlink_Reply_nack_tag;
          if (!res.ok) {
            res.reason = r.body.nack.reason;
            res.detail = r.body.nack.detail;
          }
          done_[p.ack] = res;
          cv_.notify_all();
        } else {
          cv_.notify_all();
        }
        break;
      }
      default:
        break;  // heartbeats only refresh last_rx_ms_
    }
  }
}

HelloInfo ArmClient::connect() {
  std::random_device rd;
  uint32_t sid = 0;
  while (sid == 0) sid = rd();
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(opt_.handshake_timeout_ms);
  {
    std::lock_guard<std::mutex> lk(mu_);
    session_id_ = sid;
    digest_ = 0;
    sent_commands_ = 0;
    hello_.reset();
    window_.reset(1);
  }
  armlink_Packet p = armlink_Packet_init_zero;
  p.which_body = armlink_Packet_hello_tag;
  p.body.hello.protocol_version = armlink_ProtocolVersion_PROTOCOL_VERSION_CURRENT;
  p.body.hello.session_id = sid;
  p.body.hello.heartbeat_timeout_ms = opt_.watchdog_ms;
  uint8_t f[64];
  const size_t n = armlink::packet_to_frame(p, f, sizeof f);
  std::unique_lock<std::mutex> lk(mu_);
  while (!hello_) {
    if (failed_) throw LinkError(failure_);
    lk.unlock();
    send_frame(f, n);  // Hello is idempotent: resend until answered
    lk.lock();
    if (cv_.wait_for(lk, std::chrono::milliseconds(200),
                     [&] { return hello_.has_value() || failed_.load(); }))
      continue;
    if (std::chrono::steady_clock::now() > deadline)
      throw LinkError("serial port " + port_ + ": no answer from the controller within " +
                      std::to_string(opt_.handshake_timeout_ms) + " ms (wrong port or baud rate?)");
  }
  if (failed_) throw LinkError(failure_);
  return *hello_;
}

Result ArmClient::command(const armlink_Command& cmd) {
  armlink_Packet p = armlink_Packet_init_zero;
  p.which_body = armlink_Packet_command_tag;
  p.body.command = cmd;
  std::unique_lock<std::mutex> lk(mu_);
  if (failed_) throw LinkError(failure_);
  if (!hello_) throw LinkError("serial port " + port_ + ": not connected (no handshake)");
  cv_.wait(lk, [&] { return !window_.full() || failed_.load(); });
  if (failed_) throw LinkError(failure_);
  const uint32_t seq = window_.next_seq();
  p.seq = seq;
  uint8_t payload[armlink::kMaxPayload];
  const size_t plen = armlink::packet_encode(p, payload, sizeof payload);
  uint8_t f[armlink::kMaxFrame];
  const size_t n = plen ? armlink::frame_encode(payload, plen, f, sizeof f) : 0;
  if (n == 0) throw LinkError("command does not fit in a frame");
  digest_ = armlink::crc32c(payload, plen, digest_);
  ++sent_commands_;
  window_.add(seq, f, n, now_ms());
  lk.unlock();
  send_frame(f, n);
  lk.lock();
  cv_.wait(lk, [&] { return done_.count(seq) || given_up_.count(seq) || failed_.load(); });
  if (auto it = done_.find(seq); it != done_.end()) {
    Result r = it->second;
    done_.erase(it);
    return r;
  }
  if (failed_) throw LinkError(failure_);
  given_up_.erase(seq);
  throw LinkError("serial port " + port_ + ": command " + std::to_string(seq) +
                  " unanswered after " + std::to_string(opt_.max_tries) + " tries");
}

Result ArmClient::move_joints(const std::vector<float>& q, float speed_scale) {
  armlink_Command c = armlink_Command_init_zero;
  c.which_body = armlink_Command_move_joints_tag;
  if (q.size() > 6)
    throw LinkError("move_joints: at most 6 joint values, got " + std::to_string(q.size()));
  c.body.move_joints.q_count = pb_size_t(q.size());
  for (size_t i = 0; i < q.size(); ++i) c.body.move_joints.q[i] = q[i];
  c.body.move_joints.speed_scale = speed_scale;
  return command(c);
}

Result ArmClient::move_to_pose(const armfw::Pose3& target, float approach, float retreat, bool grip,
                               const std::optional<armfw::Pose3>& place, float speed_scale) {
  armlink_Command c = armlink_Command_init_zero;
  c.which_body = armlink_Command_move_to_pose_tag;
  armlink_MoveToPose& m = c.body.move_to_pose;
  m.has_target = true;
  armfw::pose_to_wire(target, &m.target);
  m.approach = approach;
  m.retreat = retreat;
  m.grip = grip;
  if (place) {
    m.has_place = true;
    armfw::pose_to_wire(*place, &m.place);
  }
  m.speed_scale = speed_scale;
  return command(c);
}

#define SG_SIMPLE_COMMAND(fn, tag)                 \
  Result ArmClient::fn() {                         \
    armlink_Command c = armlink_Command_init_zero; \
    c.which_body = tag;                            \
    return command(c);                             \
  }
SG_SIMPLE_COMMAND(home, armlink_Command_home_tag)
SG_SIMPLE_COMMAND(stop, armlink_Command_stop_tag)
SG_SIMPLE_COMMAND(estop, armlink_Command_estop_tag)
SG_SIMPLE_COMMAND(reset, armlink_Command_reset_tag)
#undef SG_SIMPLE_COMMAND

Result ArmClient::grip(bool close) {
  armlink_Command c = armlink_Command_init_zero;
  c.which_body = armlink_Command_grip_tag;
  c.body.grip.close = close;
  return command(c);
}

Result ArmClient::set_config(const armfw::ArmConfig& cfg, bool persist) {
  armlink_Command c = armlink_Command_init_zero;
  c.which_body = armlink_Command_set_config_tag;
  c.body.set_config.has_config = true;
  armfw::config_to_wire(cfg, &c.body.set_config.config);
  c.body.set_config.persist = persist;
  return command(c);
}

std::optional<armfw::ArmConfig> ArmClient::get_config() {
  armlink_Command c = armlink_Command_init_zero;
  c.which_body = armlink_Command_get_config_tag;
  const Result r = command(c);
  if (!r.ok || r.reply.which_body != armlink_Reply_config_tag) return std::nullopt;
  armfw::ArmConfig cfg;
  if (!armfw::config_from_wire(r.reply.body.config, &cfg).ok) return std::nullopt;
  return cfg;
}

std::optional<armlink_Telemetry> ArmClient::status() {
  armlink_Command c = armlink_Command_init_zero;
  c.which_body = armlink_Command_get_status_tag;
  const Result r = command(c);
  if (!r.ok || r.reply.which_body != armlink_Reply_telemetry_tag) return std::nullopt;
  return r.reply.body.telemetry;
}

void ArmClient::on_telemetry(std::function<void(const armlink_Telemetry&)> cb) {
  std::lock_guard<std::mutex> lk(mu_);
  telemetry_cb_ = std::move(cb);
}

std::optional<armlink_Telemetry> ArmClient::last_telemetry() const {
  std::lock_guard<std::mutex> lk(mu_);
  return telemetry_;
}

std::optional<armlink_Telemetry> ArmClient::wait_idle(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lk(mu_);
  // Only telemetry newer than this call counts: the one before may predate the command.
  const uint64_t start = telemetry_count_;
  const bool ok = cv_.wait_for(lk, timeout, [&] {
    if (failed_) return true;
    if (telemetry_count_ <= start || !telemetry_) return false;
    const armlink_ArmState s = telemetry_->state;
    return s != armlink_ArmState_STATE_MOVING && s != armlink_ArmState_STATE_STOPPING;
  });
  if (failed_) throw LinkError(failure_);
  if (!ok) return std::nullopt;
  return telemetry_;
}

LinkStats ArmClient::stats() const {
  std::lock_guard<std::mutex> lk(mu_);
  LinkStats s = stats_;
  s.frames_tx = frames_tx_.load();
  return s;
}

}  // namespace sg::link
