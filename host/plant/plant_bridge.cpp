#include "plant/plant_bridge.hpp"

#include <mosquitto.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "plant/mqtt_session.hpp"
#include "plant/outbox.hpp"
#include "plant/plant_messages.hpp"

namespace sg::plant {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

constexpr size_t kMaxInflight = 20;  // QoS-1 messages sent and not yet acknowledged
constexpr auto kConnackTimeout = 10s;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

std::string client_id(const std::string& cell) {
  static std::atomic<unsigned> n{0};
  return "stereograsp-" + cell + "-" + std::to_string(::getpid()) + "-" + std::to_string(n++);
}

}  // namespace

struct PlantBridge::Impl {
  enum class Link { down, connecting, up };
  struct Waiting {
    PlantCommand cmd;
    std::future<daemon::CommandReply> reply;
    Clock::time_point deadline;
  };

  ClientSettings settings;
  std::string cell;
  CellTopics topics;
  PlantOptions opt;
  daemon::JsonLog* log;
  Outbox box;

  std::mutex handler_mu;
  CommandFn handler;
  std::mutex status_mu;
  nlohmann::json last_status, last_state;  // full CellStatus JSON (for /metrics), state message
  mutable std::mutex counters_mu;
  BridgeCounters c;
  std::atomic<bool> stopping{false}, drop_requested{false};
  std::mutex stop_mu;
  std::thread thread;

  // Publisher thread only.
  MosqPtr mosq;
  Link link = Link::down;
  std::string lost;  // set by the callbacks: the connection must be torn down, and why
  std::map<int, uint64_t> inflight;  // mid -> Outbox seq
  int final_mid = -1;
  bool final_acked = false;
  std::vector<Waiting> waiting;
  double backoff_s;
  Clock::time_point next_attempt, connect_started, next_metrics;
  bool outage_logged = false;
  unsigned attempts = 0;

  Impl(const daemon::MqttConfig& cfg, PlantOptions o, daemon::JsonLog* l)
      : settings(client_settings(cfg)),
        cell(cfg.cell),
        topics(cfg.cell),
        opt(o),
        log(l),
        box(o.queue_capacity, o.pose_queue),
        backoff_s(o.reconnect_min_s) {
    check_cell_name(cell);
    settings.keepalive_s = opt.keepalive_s;
    new_client(settings, "check", nullptr);  // refuses a bad TLS setup here, not in the thread
    next_attempt = Clock::now();
    thread = std::thread([this] { run(); });
  }

  void note(const std::function<void(BridgeCounters&)>& f) {
    std::lock_guard<std::mutex> lk(counters_mu);
    f(c);
  }

  // --- libmosquitto callbacks (on the publisher thread, inside mosquitto_loop) ---
  static void on_connect(mosquitto* m, void* obj, int rc) {
    auto* self = static_cast<Impl*>(obj);
    if (rc != 0) {
      self->lost = std::string("broker refused the connection: ") + mosquitto_connack_string(rc);
      return;
    }
    self->link = Link::up;
    mosquitto_subscribe(m, nullptr, self->topics.cmd.c_str(), 1);
    self->box.state_again();
    self->backoff_s = self->opt.reconnect_min_s;
    self->next_metrics = Clock::now() + seconds(self->opt.metrics_period_s);
    self->note([](BridgeCounters& k) {
      k.connected = true;
      ++k.connects;
    });
    if (self->log)
      self->log->info("mqtt_connected", {{"broker", self->settings.broker.to_string()},
                                         {"cell", self->cell},
                                         {"attempts", self->attempts},
                                         {"queued", self->box.queued()}});
    self->attempts = 0;
    self->outage_logged = false;
  }
  static void on_disconnect(mosquitto*, void* obj, int rc) {
    auto* self = static_cast<Impl*>(obj);
    if (self->lost.empty())
      self->lost = rc == 0 ? "disconnected" : "connection lost: " + mosq_error(rc);
  }
  static void on_publish(mosquitto*, void* obj, int mid) {
    auto* self = static_cast<Impl*>(obj);
    if (mid == self->final_mid) self->final_acked = true;
    const auto it = self->inflight.find(mid);
    if (it == self->inflight.end()) return;
    self->box.acked(it->second);
    self->inflight.erase(it);
    self->note([](BridgeCounters& k) { ++k.acked; });
  }
  static void on_message(mosquitto*, void* obj, const mosquitto_message* msg) {
    auto* self = static_cast<Impl*>(obj);
    if (msg->topic && self->topics.cmd == msg->topic)
      self->command(std::string(static_cast<const char*>(msg->payload), size_t(msg->payloadlen)));
  }

  // --- commands ---
  void reply(const PlantCommand& cmd, bool ok, const std::string& message) {
    box.push_reliable({topics.reply, reply_message(cell, cmd, ok, message, unix_time()).dump()});
  }
  void command(const std::string& payload) {
    note([](BridgeCounters& k) { ++k.commands; });
    PlantCommand cmd = parse_command(payload);
    if (!cmd.error.empty()) return reply(cmd, false, cmd.error);
    CommandFn fn;
    {
      std::lock_guard<std::mutex> lk(handler_mu);
      fn = handler;
    }
    if (!fn) return reply(cmd, false, "the cell is not ready");
    try {
      waiting.push_back({cmd, fn(cmd.line), Clock::now() + seconds(opt.command_timeout_s)});
    } catch (const std::exception& e) {
      reply(cmd, false, e.what());
    }
  }
  void poll_replies() {
    for (auto it = waiting.begin(); it != waiting.end();) {
      if (it->reply.wait_for(0s) == std::future_status::ready) {
        const daemon::CommandReply r = it->reply.get();
        reply(it->cmd, r.ok, r.message);
      } else if (Clock::now() > it->deadline) {
        reply(it->cmd, false, "no reply from the cell within the command timeout");
      } else {
        ++it;
        continue;
      }
      it = waiting.erase(it);
    }
  }

  // --- connection ---
  void connect() {
    ++attempts;
    try {
      mosq = new_client(settings, client_id(cell), this);
    } catch (const std::exception& e) {
      return teardown(e.what());
    }
    mosquitto_connect_callback_set(mosq.get(), &Impl::on_connect);
    mosquitto_disconnect_callback_set(mosq.get(), &Impl::on_disconnect);
    mosquitto_publish_callback_set(mosq.get(), &Impl::on_publish);
    mosquitto_message_callback_set(mosq.get(), &Impl::on_message);
    const std::string will = offline_will();
    mosquitto_will_set(mosq.get(), topics.state.c_str(), int(will.size()), will.data(), 1, true);
    lost.clear();
    const int rc = mosquitto_connect_async(mosq.get(), settings.broker.host.c_str(),
                                           settings.broker.port, settings.keepalive_s);
    if (rc != MOSQ_ERR_SUCCESS) return teardown(mosq_error(rc));
    link = Link::connecting;
    connect_started = Clock::now();
  }

  void teardown(const std::string& why) {
    const bool was_up = link == Link::up;
    mosq.reset();
    link = Link::down;
    inflight.clear();
    box.resend_all();
    next_attempt = Clock::now() + seconds(backoff_s);
    if (log && (!outage_logged || was_up))
      log->warn(lost.rfind("broker refused", 0) == 0 ? "mqtt_refused" : "mqtt_down",
                {{"broker", settings.broker.to_string()},
                 {"reason", why},
                 {"retry_s", backoff_s},
                 {"queued", box.queued()}});
    outage_logged = true;
    backoff_s = std::min(backoff_s * 2, opt.reconnect_max_s);
    note([&](BridgeCounters& k) {
      k.connected = false;
      k.last_error = why;
    });
  }

  int publish(const std::string& topic, const std::string& payload, int qos, bool retain) {
    int mid = 0;
    const int rc = mosquitto_publish(mosq.get(), &mid, topic.c_str(), int(payload.size()),
                                     payload.data(), qos, retain);
    if (rc != MOSQ_ERR_SUCCESS) {
      if (lost.empty()) lost = "publish failed: " + mosq_error(rc);
      return -1;
    }
    note([](BridgeCounters& k) { ++k.published; });
    return mid;
  }

  void flush() {
    if (auto s = box.take_state()) publish(s->topic, s->payload, 1, true);
    if (inflight.size() < kMaxInflight)
      for (Outbox::Pending& p : box.take_unsent(kMaxInflight - inflight.size())) {
        const int mid = publish(p.msg.topic, p.msg.payload, 1, false);
        if (mid < 0) return;
        inflight[mid] = p.seq;
      }
    for (const OutMessage& m : box.take_fast())
      if (publish(m.topic, m.payload, 0, false) < 0) return;
    if (Clock::now() >= next_metrics) {
      publish(topics.metrics, metrics().dump(), 0, false);
      next_metrics += seconds(opt.metrics_period_s);
      if (next_metrics < Clock::now()) next_metrics = Clock::now() + seconds(opt.metrics_period_s);
    }
  }

  nlohmann::json metrics() {
    nlohmann::json s;
    {
      std::lock_guard<std::mutex> lk(status_mu);
      s = last_status;
    }
    const BridgeCounters k = counters();
    nlohmann::json m = {{"cell", cell}, {"time", unix_time()}};
    if (s.is_object()) {
      m["uptime_s"] = s["t"];
      for (const char* key : {"state", "frames", "frames_captured", "frames_dropped", "fps",
                              "grasps", "link", "stages"})
        m[key] = s[key];
    }
    m["mqtt"] = {{"connects", k.connects},
                 {"published", k.published},
                 {"acked", k.acked},
                 {"queued", k.queued},
                 {"queue_capacity", box.capacity()},
                 {"dropped", k.dropped},
                 {"poses_dropped", k.poses_dropped},
                 {"commands", k.commands}};
    return m;
  }

  // One turn of the network loop on a connected client: poll the socket and the Outbox's
  // eventfd, then read, write and keep alive (mosquitto_loop_read / _write / _misc).
  int step(int timeout_ms) {
    const int sock = mosquitto_socket(mosq.get());
    if (sock < 0) return MOSQ_ERR_NO_CONN;
    const short want = mosquitto_want_write(mosq.get()) ? POLLIN | POLLOUT : POLLIN;
    pollfd fds[2] = {{sock, want, 0}, {box.wake_fd(), POLLIN, 0}};
    if (::poll(fds, 2, timeout_ms) < 0 && errno != EINTR) return MOSQ_ERR_ERRNO;
    if (fds[1].revents & POLLIN) box.drain_wake();
    // Read on every turn, not only on POLLIN: with TLS, a record may hold more than the one
    // packet a read takes; on a socket with nothing to read it returns at once (EAGAIN).
    int rc = mosquitto_loop_read(mosq.get(), 1);
    if (rc == MOSQ_ERR_SUCCESS && mosquitto_want_write(mosq.get()))
      rc = mosquitto_loop_write(mosq.get(), 1);
    if (rc == MOSQ_ERR_SUCCESS) rc = mosquitto_loop_misc(mosq.get());
    return rc;
  }

  void run() {
    while (!stopping) {
      poll_replies();
      if (!mosq) {
        box.take_fast();  // QoS 0: nothing is promised while there is no broker
        const auto now = Clock::now();
        if (now < next_attempt) {
          box.wait(std::min(
              std::chrono::duration_cast<std::chrono::milliseconds>(next_attempt - now) + 1ms,
              std::chrono::milliseconds(100)));
          continue;
        }
        connect();
        if (!mosq) continue;
      }
      // Until the CONNACK, libmosquitto's own loop (it completes the non-blocking connect); then
      // step(), which also wakes up at once when the daemon queues something.
      const int rc =
          link == Link::up ? step(waiting.empty() ? 100 : 10) : mosquitto_loop(mosq.get(), 20, 1);
      if (drop_requested.exchange(false) && link == Link::up)
        ::shutdown(mosquitto_socket(mosq.get()), SHUT_RDWR);
      if (rc != MOSQ_ERR_SUCCESS && lost.empty()) lost = mosq_error(rc);
      if (link == Link::connecting && lost.empty() &&
          Clock::now() - connect_started > kConnackTimeout)
        lost = "no CONNACK within 10 s";
      if (!lost.empty()) {
        teardown(lost);
        continue;
      }
      if (link == Link::up) flush();
    }
    finish();
  }

  // The last words: the offline state (retained), what is still queued, a clean DISCONNECT.
  void finish() {
    if (!mosq || link != Link::up) return;
    nlohmann::json off;
    {
      std::lock_guard<std::mutex> lk(status_mu);
      off = last_state.is_object() ? last_state : nlohmann::json{{"cell", cell}};
    }
    off["state"] = "offline";
    off["online"] = false;
    off["time"] = unix_time();
    box.take_state();
    final_mid = publish(topics.state, off.dump(), 1, true);
    const auto until = Clock::now() + 2s;
    while (Clock::now() < until && lost.empty()) {
      flush();
      if (final_acked && box.queued() == 0) break;
      if (mosquitto_loop(mosq.get(), 20, 1) != MOSQ_ERR_SUCCESS) break;
    }
    mosquitto_disconnect(mosq.get());
    mosquitto_loop(mosq.get(), 20, 1);
    mosq.reset();
    note([](BridgeCounters& k) { k.connected = false; });
  }

  BridgeCounters counters() const {
    BridgeCounters k;
    {
      std::lock_guard<std::mutex> lk(counters_mu);
      k = c;
    }
    k.queued = box.queued();
    k.dropped = box.dropped();
    k.poses_dropped = box.fast_dropped();
    return k;
  }
};

PlantBridge::PlantBridge(const daemon::MqttConfig& cfg, PlantOptions opt, daemon::JsonLog* log)
    : impl_(std::make_unique<Impl>(cfg, opt, log)) {}

PlantBridge::~PlantBridge() {
  stop();
}

void PlantBridge::set_command_handler(CommandFn fn) {
  std::lock_guard<std::mutex> lk(impl_->handler_mu);
  impl_->handler = std::move(fn);
}

void PlantBridge::stop() {
  std::lock_guard<std::mutex> lk(impl_->stop_mu);
  set_command_handler(nullptr);
  impl_->stopping = true;
  impl_->box.wake();
  if (impl_->thread.joinable()) impl_->thread.join();
}

void PlantBridge::on_status(const daemon::CellStatus& s) {
  const double now = unix_time();
  nlohmann::json state = state_message(impl_->cell, s, now);
  std::string payload = state.dump();
  {
    std::lock_guard<std::mutex> lk(impl_->status_mu);
    impl_->last_status = s.to_json();
    impl_->last_state = std::move(state);
  }
  impl_->box.set_state({impl_->topics.state, std::move(payload)});
}

void PlantBridge::on_pose(const daemon::PoseEvent& p) {
  impl_->box.push_fast({impl_->topics.pose, pose_message(impl_->cell, p, unix_time()).dump()});
}

void PlantBridge::on_event(const nlohmann::json& e) {
  impl_->box.push_reliable(
      {impl_->topics.event, event_message(impl_->cell, e, unix_time()).dump()});
}

BridgeCounters PlantBridge::counters() const {
  return impl_->counters();
}

const std::string& PlantBridge::cell() const {
  return impl_->cell;
}

void PlantBridge::drop_connection() {
  impl_->drop_requested = true;
  impl_->box.wake();
}

}  // namespace sg::plant
