#include "web/web_server.hpp"

#include <httplib.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include "web/calibration_json.hpp"
#include "web/live_frame.hpp"
#include "web/pages.hpp"
#include "web/prometheus_text.hpp"

namespace sg::web {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

namespace {

constexpr size_t kSseRing = 256;     // messages kept for clients that lag a little
constexpr size_t kLogTail = 50;      // log lines a new viewer gets
constexpr size_t kEventTail = 20;    // daemon events a new viewer gets
constexpr size_t kPending = 64;      // log lines / events waiting for the web thread
constexpr double kArmPeriodS = 0.1;  // arm events at most 10 Hz
constexpr double kSamplePeriodS = 0.05;

bool same(const std::string& a, const std::string& b) {  // constant time in the content
  if (a.size() != b.size()) return false;
  unsigned char d = 0;
  for (size_t i = 0; i < a.size(); ++i) d |= static_cast<unsigned char>(a[i] ^ b[i]);
  return d == 0;
}

std::string cookie_value(const std::string& cookies, const std::string& name) {
  size_t i = 0;
  while (i < cookies.size()) {
    while (i < cookies.size() && (cookies[i] == ' ' || cookies[i] == ';')) ++i;
    const size_t end = std::min(cookies.find(';', i), cookies.size());
    const std::string kv = cookies.substr(i, end - i);
    if (kv.compare(0, name.size() + 1, name + "=") == 0) return kv.substr(name.size() + 1);
    i = end;
  }
  return "";
}

std::string sse(const char* event, const json& data) {
  return std::string("event: ") + event +
         "\ndata: " + data.dump(-1, ' ', false, json::error_handler_t::replace) + "\n\n";
}

void send_json(httplib::Response& res, int status, const json& j) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(j.dump(-1, ' ', false, json::error_handler_t::replace), "application/json");
}

json arm_json(const armlink_Telemetry& t) {
  daemon::CellStatus s;
  s.arm = t;
  return s.to_json()["arm"];
}

struct Sample {
  double t = 0;
  std::array<float, 6> q{};
  bool gripper = false;
};

}  // namespace

WebOptions web_options(const daemon::CellConfig& cfg, const daemon::CellDeps& deps,
                       const std::string& listen_override) {
  WebOptions o;
  o.listen = listen_override.empty() ? cfg.web.listen : listen_override;
  if (!cfg.web.token_file.empty()) o.token = read_token_file(cfg.web.token_file);
  o.calibration_file = cfg.calibration;
  o.K1 = deps.K1;
  o.D1 = deps.D1;
  return o;
}

struct WebServer::Impl {
  WebOptions opt;
  ListenAddress addr;
  int bound_port = 0;
  httplib::Server svr;
  std::thread listen_thread, worker;
  std::atomic<bool> stopping{false};
  bool started = false;
  CommandFn commands;
  json calibration;
  const Clock::time_point t0 = Clock::now();

  // What the daemon's callbacks hand over (in_mu; held only to copy).
  std::mutex in_mu;
  std::condition_variable in_cv;
  std::optional<daemon::CellStatus> status;
  std::optional<daemon::PoseEvent> pose;
  std::optional<LiveFrame> frame;
  std::optional<armlink_Telemetry> tel;
  bool status_dirty = false, pose_dirty = false, frame_dirty = false, tel_dirty = false;
  std::deque<Sample> history;
  std::deque<json> logs_in, events_in, log_tail, event_tail;

  // What the clients read (out_mu).
  std::mutex out_mu;
  std::condition_variable sse_cv, jpeg_cv;
  std::deque<std::pair<uint64_t, std::shared_ptr<const std::string>>> ring;
  uint64_t sse_seq = 0;
  std::shared_ptr<const std::string> jpeg;  // the latest multipart part (headers + JPEG)
  uint64_t jpeg_seq = 0;

  std::atomic<int> stream_clients{0}, event_clients{0};
  std::atomic<uint64_t> jpeg_frames{0}, requests{0};

  double now() const { return std::chrono::duration<double>(Clock::now() - t0).count(); }

  // ---- access rules
  std::string bearer(const httplib::Request& r) const {
    const std::string h = r.get_header_value("Authorization");
    return h.rfind("Bearer ", 0) == 0 ? h.substr(7) : "";
  }
  bool token_given(const httplib::Request& r) const {
    if (opt.token.empty()) return false;
    return same(bearer(r), opt.token) ||
           same(cookie_value(r.get_header_value("Cookie"), "sg_token"), opt.token) ||
           (r.has_param("token") && same(r.get_param_value("token"), opt.token));
  }
  bool may_read(const httplib::Request& r, httplib::Response& res) {
    ++requests;
    if (addr.loopback() || token_given(r)) {
      if (!addr.loopback() && r.has_param("token"))
        res.set_header("Set-Cookie",
                       "sg_token=" + opt.token + "; Path=/; HttpOnly; SameSite=Strict");
      return true;
    }
    res.set_header("WWW-Authenticate", "Bearer");
    send_json(res, 401,
              {{"ok", false},
               {"message", "this web view listens on " + addr.host +
                               ": give the token (Authorization: Bearer TOKEN, or ?token=TOKEN)"}});
    return false;
  }
  bool may_command(const httplib::Request& r, httplib::Response& res) {
    if (opt.token.empty() || same(bearer(r), opt.token)) return true;
    res.set_header("WWW-Authenticate", "Bearer");
    send_json(res, 401,
              {{"ok", false},
               {"message", bearer(r).empty() ? "commands need Authorization: Bearer TOKEN"
                                             : "wrong bearer token"}});
    return false;
  }

  // ---- snapshots (copied under in_mu, serialised outside)
  json status_json() {
    daemon::CellStatus s;
    bool have = false;
    {
      std::lock_guard<std::mutex> lk(in_mu);
      if (status) {
        s = *status;
        have = true;
      }
      if (pose) s.pose = pose;
      if (tel) s.arm = tel;
    }
    if (!have) {
      s.state = "starting";
      s.running = false;
    }
    json j = s.to_json();
    j["web"] = {{"stream_clients", stream_clients.load()},
                {"event_clients", event_clients.load()},
                {"token_required_for_commands", !opt.token.empty()}};
    return j;
  }
  json pose_json() {
    std::optional<daemon::PoseEvent> p;
    {
      std::lock_guard<std::mutex> lk(in_mu);
      p = pose;
    }
    return {{"t", now()}, {"pose", p ? p->to_json() : json(nullptr)}};
  }
  json history_json() {
    std::deque<Sample> h;
    {
      std::lock_guard<std::mutex> lk(in_mu);
      h = history;
    }
    json a = json::array();
    for (const Sample& s : h) {
      json row = {std::round(s.t * 1000) / 1000};
      for (float q : s.q) row.push_back(std::round(q * 1e4) / 1e4);
      row.push_back(s.gripper);
      a.push_back(row);
    }
    return {{"now", now()}, {"window_s", opt.history_s}, {"samples", a}};
  }
  std::string hello() {
    std::string m = "retry: 2000\n\n" + sse("status", status_json());
    const json p = pose_json();
    if (!p["pose"].is_null()) m += sse("pose", p["pose"]);
    m += sse("history", history_json());
    std::deque<json> logs, events;
    {
      std::lock_guard<std::mutex> lk(in_mu);
      logs = log_tail;
      events = event_tail;
    }
    for (const json& l : logs) m += sse("log", l);
    for (const json& e : events) m += sse("event", e);
    return m;
  }

  void publish(std::vector<std::string> msgs) {
    if (msgs.empty()) return;
    std::lock_guard<std::mutex> lk(out_mu);
    for (std::string& m : msgs) {
      ring.emplace_back(++sse_seq, std::make_shared<const std::string>(std::move(m)));
      if (ring.size() > kSseRing) ring.pop_front();
    }
    sse_cv.notify_all();
  }

  // ---- the web view's thread: serialise what changed, encode the frame when due
  void work() {
    double next_arm = 0, next_jpeg = 0;
    const double jpeg_period = opt.stream_fps > 0 ? 1.0 / opt.stream_fps : 0.1;
    while (!stopping) {
      std::optional<daemon::CellStatus> st;
      std::optional<daemon::PoseEvent> po;
      std::optional<LiveFrame> fr;
      std::optional<armlink_Telemetry> te;
      std::deque<json> logs, events;
      {
        std::unique_lock<std::mutex> lk(in_mu);
        const auto ready = [&] {
          const double t = now();
          return stopping || status_dirty || pose_dirty || !logs_in.empty() || !events_in.empty() ||
                 (tel_dirty && t >= next_arm) ||
                 (frame_dirty && stream_clients > 0 && t >= next_jpeg);
        };
        in_cv.wait_for(lk, std::chrono::milliseconds(20), ready);
        if (stopping) break;
        const double t = now();
        if (status_dirty) st = status;
        if (pose_dirty) po = pose;
        if (tel_dirty && t >= next_arm) {
          te = tel;
          tel_dirty = false;
          next_arm = t + kArmPeriodS;
        }
        if (frame_dirty && stream_clients > 0 && t >= next_jpeg) {
          fr = frame;
          frame_dirty = false;
          next_jpeg = t + jpeg_period;
        }
        status_dirty = pose_dirty = false;
        logs.swap(logs_in);
        events.swap(events_in);
      }
      std::vector<std::string> msgs;
      if (st) msgs.push_back(sse("status", status_json()));
      if (po) msgs.push_back(sse("pose", po->to_json()));
      if (te) {
        json a = arm_json(*te);
        a["t"] = now();
        msgs.push_back(sse("arm", a));
      }
      for (const json& l : logs) msgs.push_back(sse("log", l));
      for (const json& e : events) msgs.push_back(sse("event", e));
      if (fr) {
        std::vector<uchar> bytes = encode_live_frame(*fr, opt.K1, opt.D1, opt.jpeg_quality);
        if (!bytes.empty()) {
          // The whole multipart part, built once: each client sends it in one write.
          std::string part = "--sgframe\r\nContent-Type: image/jpeg\r\nContent-Length: " +
                             std::to_string(bytes.size()) + "\r\n\r\n";
          part.append(bytes.begin(), bytes.end());
          part += "\r\n";
          auto j = std::make_shared<const std::string>(std::move(part));
          uint64_t seq = 0;
          {
            std::lock_guard<std::mutex> lk(out_mu);
            jpeg = std::move(j);
            seq = ++jpeg_seq;
          }
          jpeg_cv.notify_all();
          ++jpeg_frames;
          msgs.push_back(sse("frame", {{"frame", fr->frame}, {"jpeg", seq}, {"found", fr->found}}));
        }
      }
      publish(std::move(msgs));
    }
  }

  // ---- routes
  void routes();
  void serve_events(const httplib::Request& req, httplib::Response& res);
  void serve_stream(const httplib::Request& req, httplib::Response& res);
  void serve_command(const httplib::Request& req, httplib::Response& res);
  bool admit(httplib::Response& res) {
    if (stream_clients + event_clients < opt.max_streams) return true;
    send_json(res, 503, {{"ok", false}, {"message", "too many viewers"}});
    return false;
  }
};

void WebServer::Impl::serve_events(const httplib::Request& req, httplib::Response& res) {
  if (!may_read(req, res) || !admit(res)) return;
  struct Sub {
    uint64_t last = 0;
    std::string hello;
  };
  auto sub = std::make_shared<Sub>();
  {
    std::lock_guard<std::mutex> lk(out_mu);
    sub->last = sse_seq;
  }
  sub->hello = hello();
  ++event_clients;
  res.set_header("Cache-Control", "no-store");
  res.set_header("X-Accel-Buffering", "no");
  res.set_content_provider(
      "text/event-stream",
      [this, sub](size_t, httplib::DataSink& sink) {
        if (!sub->hello.empty()) {
          std::string h;
          h.swap(sub->hello);
          return sink.write(h.data(), h.size());
        }
        std::vector<std::shared_ptr<const std::string>> batch;
        {
          std::unique_lock<std::mutex> lk(out_mu);
          sse_cv.wait_for(lk, std::chrono::seconds(10),
                          [&] { return stopping || sse_seq > sub->last; });
          if (stopping) return false;
          for (const auto& [seq, m] : ring)
            if (seq > sub->last) batch.push_back(m);
          sub->last = sse_seq;
        }
        if (batch.empty()) return sink.write(": keep-alive\n\n", 14);
        if (batch.size() == 1) return sink.write(batch[0]->data(), batch[0]->size());
        std::string all;
        for (const auto& m : batch) all += *m;
        return sink.write(all.data(), all.size());
      },
      [this](bool) { --event_clients; });
}

void WebServer::Impl::serve_stream(const httplib::Request& req, httplib::Response& res) {
  if (!may_read(req, res) || !admit(res)) return;
  auto last = std::make_shared<uint64_t>(0);
  ++stream_clients;
  {
    std::lock_guard<std::mutex> lk(in_mu);
    if (frame) frame_dirty = true;  // a first image for the newcomer
  }
  in_cv.notify_one();
  res.set_header("Cache-Control", "no-store");
  res.set_content_provider(
      "multipart/x-mixed-replace; boundary=sgframe",
      [this, last](size_t, httplib::DataSink& sink) {
        std::shared_ptr<const std::string> j;
        {
          std::unique_lock<std::mutex> lk(out_mu);
          jpeg_cv.wait_for(lk, std::chrono::seconds(2),
                           [&] { return stopping || jpeg_seq > *last; });
          if (stopping) return false;
          if (jpeg_seq <= *last || !jpeg) return true;
          j = jpeg;
          *last = jpeg_seq;
        }
        return sink.write(j->data(), j->size());
      },
      [this](bool) { --stream_clients; });
}

void WebServer::Impl::serve_command(const httplib::Request& req, httplib::Response& res) {
  ++requests;
  if (!may_command(req, res)) return;
  json body;
  try {
    body = json::parse(req.body);
  } catch (const std::exception& e) {
    send_json(res, 400, {{"ok", false}, {"message", std::string("bad JSON: ") + e.what()}});
    return;
  }
  if (!body.is_object() || !body.contains("cmd") || !body["cmd"].is_string()) {
    send_json(
        res, 400,
        {{"ok", false}, {"message", "expected {\"cmd\": \"start\"|\"stop\"|\"estop\"|\"reset\"}"}});
    return;
  }
  const std::string cmd = body["cmd"];
  std::string line;
  if (cmd == "start" || cmd == "stop" || cmd == "estop" || cmd == "reset") {
    line = cmd;
  } else if (cmd == "model" && body.contains("name") && body["name"].is_string() &&
             !body["name"].get<std::string>().empty() &&
             body["name"].get<std::string>().find_first_of(" \t\r\n") == std::string::npos) {
    line = "model " + body["name"].get<std::string>();
  } else {
    send_json(res, 400,
              {{"ok", false},
               {"message", "unknown command '" + cmd +
                               "' (start, stop, estop, reset, or model with a \"name\")"}});
    return;
  }
  if (!commands) {
    send_json(res, 503, {{"ok", false}, {"message", "no cell to command"}});
    return;
  }
  std::future<daemon::CommandReply> f = commands(line);
  if (f.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
    send_json(res, 504, {{"ok", false}, {"message", "no reply from the cell within 10 s"}});
    return;
  }
  const daemon::CommandReply r = f.get();
  send_json(res, r.ok ? 200 : 409, r.to_json());
}

void WebServer::Impl::routes() {
  using httplib::Request;
  using httplib::Response;
  svr.Get("/", [this](const Request& q, Response& r) {
    if (may_read(q, r)) r.set_content(index_html(), "text/html; charset=utf-8");
  });
  svr.Get("/calibration", [this](const Request& q, Response& r) {
    if (may_read(q, r)) r.set_content(calibration_html(), "text/html; charset=utf-8");
  });
  svr.Get("/api/status", [this](const Request& q, Response& r) {
    if (may_read(q, r)) send_json(r, 200, status_json());
  });
  svr.Get("/api/pose", [this](const Request& q, Response& r) {
    if (may_read(q, r)) send_json(r, 200, pose_json());
  });
  svr.Get("/api/calibration", [this](const Request& q, Response& r) {
    if (may_read(q, r)) send_json(r, 200, calibration);
  });
  svr.Get("/api/frame.jpg", [this](const Request& q, Response& r) {
    if (!may_read(q, r)) return;
    std::optional<LiveFrame> f;
    {
      std::lock_guard<std::mutex> lk(in_mu);
      f = frame;
    }
    const std::vector<uchar> b =
        f ? encode_live_frame(*f, opt.K1, opt.D1, opt.jpeg_quality) : std::vector<uchar>{};
    if (b.empty()) {
      send_json(r, 503, {{"ok", false}, {"message", "no frame yet"}});
      return;
    }
    r.set_header("Cache-Control", "no-store");
    r.set_content(std::string(b.begin(), b.end()), "image/jpeg");
  });
  svr.Get("/metrics", [this](const Request& q, Response& r) {
    if (!may_read(q, r)) return;
    daemon::CellStatus s;
    {
      std::lock_guard<std::mutex> lk(in_mu);
      if (status) s = *status;
    }
    const WebCounters c{stream_clients.load(), event_clients.load(), jpeg_frames.load(),
                        requests.load()};
    r.set_content(prometheus_text(s, c), "text/plain; version=0.0.4; charset=utf-8");
  });
  svr.Get("/events", [this](const Request& q, Response& r) { serve_events(q, r); });
  svr.Get("/stream.mjpg", [this](const Request& q, Response& r) { serve_stream(q, r); });
  svr.Post("/api/cmd", [this](const Request& q, Response& r) { serve_command(q, r); });
}

WebServer::WebServer(WebOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.opt = std::move(options);
  m.addr = parse_listen(m.opt.listen);
  if (!m.addr.loopback() && m.opt.token.empty())
    throw WebConfigError("web view on " + m.opt.listen +
                         ": a non-loopback address needs web.token_file (refusing to serve "
                         "the cell's commands without a token)");
  if (!m.opt.calibration_file.empty())
    m.calibration = load_calibration_json(m.opt.calibration_file);
  else
    m.calibration = {{"file", ""}, {"error", "no calibration file configured"}};
  const size_t threads = static_cast<size_t>(std::max(1, m.opt.max_streams)) + 8;
  m.svr.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  m.svr.set_keep_alive_timeout(2);
  m.svr.set_read_timeout(5, 0);
  m.svr.set_write_timeout(2, 0);
  m.routes();
  if (m.addr.port == 0) {
    m.bound_port = m.svr.bind_to_any_port(m.addr.host);
  } else {
    m.bound_port = m.svr.bind_to_port(m.addr.host, m.addr.port) ? m.addr.port : -1;
  }
  if (m.bound_port <= 0)
    throw std::runtime_error("web view: cannot listen on " + m.opt.listen +
                             " (address in use, or not an address of this machine)");
}

WebServer::~WebServer() {
  stop();
}

void WebServer::start(CommandFn commands) {
  Impl& m = *impl_;
  if (m.started || m.stopping) return;
  m.started = true;
  m.commands = std::move(commands);
  m.worker = std::thread([&m] { m.work(); });
  m.listen_thread = std::thread([&m] { m.svr.listen_after_bind(); });
}

void WebServer::stop() {
  Impl& m = *impl_;
  if (m.stopping.exchange(true)) return;
  { std::lock_guard<std::mutex> lk(m.in_mu); }
  m.in_cv.notify_all();
  { std::lock_guard<std::mutex> lk(m.out_mu); }
  m.sse_cv.notify_all();
  m.jpeg_cv.notify_all();
  if (m.started) {
    // The listener may not have entered its loop yet: stop() only acts on a running server.
    for (int i = 0; i < 1000 && !m.svr.is_running(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    m.svr.stop();
    if (m.listen_thread.joinable()) m.listen_thread.join();
    if (m.worker.joinable()) m.worker.join();
  }
}

int WebServer::port() const {
  return impl_->bound_port;
}

std::string WebServer::url() const {
  return impl_->addr.url(impl_->bound_port);
}

// ---- the daemon's callbacks: copy, mark, wake; nothing else.

void WebServer::on_status(const daemon::CellStatus& s) {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lk(m.in_mu);
    m.status = s;
    m.status_dirty = true;
  }
  m.in_cv.notify_one();
}

void WebServer::on_pose(const daemon::PoseEvent& p) {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lk(m.in_mu);
    m.pose = p;
    m.pose_dirty = true;
  }
  m.in_cv.notify_one();
}

void WebServer::on_event(const json& e) {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lk(m.in_mu);
    m.events_in.push_back(e);
    if (m.events_in.size() > kPending) m.events_in.pop_front();
    m.event_tail.push_back(e);
    if (m.event_tail.size() > kEventTail) m.event_tail.pop_front();
  }
  m.in_cv.notify_one();
}

void WebServer::on_frame(const daemon::FrameEvent& f) {
  Impl& m = *impl_;
  LiveFrame lf = LiveFrame::from(f);
  std::lock_guard<std::mutex> lk(m.in_mu);
  m.frame = std::move(lf);
  m.frame_dirty = true;
  // No wake-up: the web thread looks every 20 ms and encodes at most stream_fps.
}

void WebServer::on_telemetry(const armlink_Telemetry& t) {
  Impl& m = *impl_;
  const double now = m.now();
  std::lock_guard<std::mutex> lk(m.in_mu);
  m.tel = t;
  m.tel_dirty = true;
  if (m.history.empty() || now - m.history.back().t >= kSamplePeriodS) {
    Sample s;
    s.t = now;
    for (pb_size_t i = 0; i < t.q_count && i < 6; ++i) s.q[i] = t.q[i];
    s.gripper = t.gripper_closed;
    m.history.push_back(s);
    while (!m.history.empty() && now - m.history.front().t > m.opt.history_s) m.history.pop_front();
  }
}

void WebServer::on_log(const json& line) {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lk(m.in_mu);
    m.logs_in.push_back(line);
    if (m.logs_in.size() > kPending) m.logs_in.pop_front();
    m.log_tail.push_back(line);
    if (m.log_tail.size() > kLogTail) m.log_tail.pop_front();
  }
  m.in_cv.notify_one();
}

}  // namespace sg::web
