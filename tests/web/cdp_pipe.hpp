// Headless Chromium driven over the DevTools protocol on a pipe (--remote-debugging-pipe: the
// browser reads commands on its fd 3 and writes replies on fd 4, JSON messages ended by '\0').
//
//   sg::test::Chromium b("/usr/bin/chromium", "http://127.0.0.1:8080/", profile_dir);
//   std::string session = b.attach_page();
//   nlohmann::json v = b.eval(session, "document.title");
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace sg::test {

// The Chromium executable ($SG_CHROMIUM, else chromium / chromium-browser on PATH); "" if none.
inline std::string find_chromium() {
  if (const char* e = std::getenv("SG_CHROMIUM"); e && *e) return e;
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "/usr/bin:/bin";
  size_t i = 0;
  while (i <= p.size()) {
    const size_t j = std::min(p.find(':', i), p.size());
    for (const char* name : {"chromium", "chromium-browser"}) {
      const std::filesystem::path f = std::filesystem::path(p.substr(i, j - i)) / name;
      if (::access(f.c_str(), X_OK) == 0) return f.string();
    }
    i = j + 1;
  }
  return "";
}

class Chromium {
 public:
  Chromium(const std::string& exe, const std::string& url, const std::string& profile) {
    int to[2], from[2];
    if (pipe(to) != 0 || pipe(from) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      const int r = dup(to[0]), w = dup(from[1]);
      const int null = open("/dev/null", O_RDWR);
      dup2(null, 0);
      dup2(null, 1);
      dup2(null, 2);
      dup2(r, 3);
      dup2(w, 4);
      for (int fd = 5; fd < 256; ++fd) close(fd);
      std::vector<std::string> a{exe,
                                 "--headless=new",
                                 "--no-sandbox",
                                 "--disable-gpu",
                                 "--remote-debugging-pipe",
                                 "--user-data-dir=" + profile,
                                 "--no-first-run",
                                 "--no-default-browser-check",
                                 "--disable-extensions",
                                 "--disable-background-networking",
                                 "--disable-component-update",
                                 "--window-size=1280,1000",
                                 url};
      std::vector<char*> argv;
      for (auto& s : a) argv.push_back(s.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(to[0]);
    close(from[1]);
    out_ = to[1];
    in_ = from[0];
  }
  ~Chromium() {
    if (out_ >= 0) close(out_);
    if (in_ >= 0) close(in_);
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      for (int i = 0; i < 250; ++i) {
        if (waitpid(pid_, nullptr, WNOHANG) == pid_) return;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  Chromium(const Chromium&) = delete;
  Chromium& operator=(const Chromium&) = delete;

  // Sends one command and returns its "result"; throws on an error reply or after `limit`.
  nlohmann::json call(const std::string& method,
                      const nlohmann::json& params = nlohmann::json::object(),
                      const std::string& session = "",
                      std::chrono::milliseconds limit = std::chrono::seconds(30)) {
    const int id = ++id_;
    nlohmann::json m = {{"id", id}, {"method", method}, {"params", params}};
    if (!session.empty()) m["sessionId"] = session;
    const std::string s = m.dump() + std::string(1, '\0');
    if (::write(out_, s.data(), s.size()) != static_cast<ssize_t>(s.size()))
      throw std::runtime_error("chromium: cannot write to the DevTools pipe");
    const auto until = std::chrono::steady_clock::now() + limit;
    for (;;) {
      nlohmann::json r = next(until);
      if (r.value("id", -1) != id) continue;  // an event, or a reply to someone else
      if (r.contains("error"))
        throw std::runtime_error("chromium: " + method + ": " + r["error"].dump());
      return r["result"];
    }
  }

  // Attaches to the first page target (flat session) and returns the session id.
  std::string attach_page(std::chrono::milliseconds limit = std::chrono::seconds(60)) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      const nlohmann::json t = call("Target.getTargets");
      for (const auto& i : t["targetInfos"])
        if (i["type"] == "page")
          return call("Target.attachToTarget",
                      {{"targetId", i["targetId"]}, {"flatten", true}})["sessionId"];
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    throw std::runtime_error("chromium: no page target");
  }

  // Evaluates a JavaScript expression in the page; returns its value (promises awaited).
  nlohmann::json eval(const std::string& session, const std::string& expr) {
    const nlohmann::json r =
        call("Runtime.evaluate",
             {{"expression", expr}, {"returnByValue", true}, {"awaitPromise", true}}, session);
    if (r.contains("exceptionDetails"))
      throw std::runtime_error("page: " + r["exceptionDetails"].dump());
    return r["result"].value("value", nlohmann::json());
  }

 private:
  nlohmann::json next(std::chrono::steady_clock::time_point until) {
    for (;;) {
      if (const size_t z = buf_.find('\0'); z != std::string::npos) {
        const std::string msg = buf_.substr(0, z);
        buf_.erase(0, z + 1);
        return nlohmann::json::parse(msg);
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          until - std::chrono::steady_clock::now());
      if (left.count() <= 0) throw std::runtime_error("chromium: no reply in time");
      pollfd p{in_, POLLIN, 0};
      if (poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char tmp[65536];
      const ssize_t n = ::read(in_, tmp, sizeof tmp);
      if (n <= 0) throw std::runtime_error("chromium: the DevTools pipe closed (browser exited)");
      buf_.append(tmp, static_cast<size_t>(n));
    }
  }

  pid_t pid_ = -1;
  int out_ = -1, in_ = -1;
  int id_ = 0;
  std::string buf_;
};

}  // namespace sg::test
