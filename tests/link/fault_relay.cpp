// sg-fault-relay — a serial line with faults, between the host and a controller.
//
//   sg-fault-relay --target /dev/pts/N [--ber 1e-3] [--loss 0.01] [--dup 0.005]
//                  [--delay 0.01] [--max-delay-ms 60] [--seed S]
// Opens the controller's serial device (--target) and offers a new pseudo-terminal to the
// host, whose path is printed as the first line of stdout. In both directions, frames
// (0x00-delimited) are dropped with probability --loss, duplicated with --dup, held back
// with --delay for up to --max-delay-ms, and every byte has a bit flipped with probability
// --ber. Statistics go to stderr on exit (SIGTERM/SIGINT).
#include <CLI/CLI.hpp>

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <random>
#include <string>
#include <vector>

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

int open_raw(const std::string& path) {
  const int fd = open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return -1;
  termios t{};
  if (tcgetattr(fd, &t) == 0) {
    cfmakeraw(&t);
    tcsetattr(fd, TCSANOW, &t);
  }
  return fd;
}

struct Faults {
  double ber = 1e-3, loss = 0.01, dup = 0.005, delay = 0.01;
  int max_delay_ms = 60;
};

struct Stats {
  uint64_t frames = 0, dropped = 0, duplicated = 0, delayed = 0, flipped_bits = 0;
};

using Clock = std::chrono::steady_clock;

// One direction: gathers frames from `in`, decides their fate, queues them for `out`.
class Direction {
 public:
  Direction(int in, int out, const Faults& f, uint32_t seed)
      : in_(in), out_(out), f_(f), rng_(seed) {}

  void pump() {
    uint8_t buf[512];
    const ssize_t n = read(in_, buf, sizeof buf);
    for (ssize_t i = 0; i < n; ++i) {
      frame_.push_back(buf[i]);
      if (buf[i] == 0) finish_frame();
    }
    flush_due();
  }
  int in_fd() const { return in_; }
  const Stats& stats() const { return st_; }

 private:
  double u() { return std::uniform_real_distribution<double>(0, 1)(rng_); }

  void finish_frame() {
    std::vector<uint8_t> f;
    f.swap(frame_);
    if (f.size() <= 1) {  // lone delimiter
      enqueue(std::move(f), Clock::now());
      return;
    }
    ++st_.frames;
    if (u() < f_.loss) {
      ++st_.dropped;
      return;
    }
    for (auto& b : f) {
      if (u() < f_.ber) {
        b ^= uint8_t(1u << (rng_() % 8));
        ++st_.flipped_bits;
      }
    }
    auto when = Clock::now();
    if (u() < f_.delay) {
      ++st_.delayed;
      when += std::chrono::milliseconds(1 + rng_() % f_.max_delay_ms);
    }
    if (u() < f_.dup) {
      ++st_.duplicated;
      enqueue(f, when);
    }
    enqueue(std::move(f), when);
  }

  void enqueue(std::vector<uint8_t> f, Clock::time_point when) {
    // A held-back frame holds back what follows it too: the line stays in order.
    if (!q_.empty() && q_.back().first > when) when = q_.back().first;
    q_.emplace_back(when, std::move(f));
  }

  void flush_due() {
    const auto now = Clock::now();
    while (!q_.empty() && q_.front().first <= now) {
      const auto& f = q_.front().second;
      size_t done = 0;
      for (int spins = 0; done < f.size() && spins < 50; ++spins) {
        const ssize_t w = write(out_, f.data() + done, f.size() - done);
        if (w > 0)
          done += size_t(w);
        else
          usleep(200);
      }
      q_.pop_front();
    }
  }

  int in_, out_;
  Faults f_;
  std::mt19937 rng_;
  std::vector<uint8_t> frame_;
  std::deque<std::pair<Clock::time_point, std::vector<uint8_t>>> q_;
  Stats st_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sg-fault-relay — a faulty serial line between host and controller"};
  std::string target;
  Faults f;
  uint32_t seed = 1;
  app.add_option("--target", target, "controller's serial device (e.g. the pty of armfw-emu)")
      ->required();
  app.add_option("--ber", f.ber, "probability of a bit flip per byte");
  app.add_option("--loss", f.loss, "probability of losing a frame");
  app.add_option("--dup", f.dup, "probability of duplicating a frame");
  app.add_option("--delay", f.delay, "probability of delaying a frame");
  app.add_option("--max-delay-ms", f.max_delay_ms, "longest delay")->check(CLI::Range(1, 5000));
  app.add_option("--seed", seed, "random seed");
  CLI11_PARSE(app, argc, argv);

  const int dev = open_raw(target);
  if (dev < 0) {
    std::fprintf(stderr, "sg-fault-relay: cannot open %s\n", target.c_str());
    return 1;
  }
  const int m = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (m < 0 || grantpt(m) != 0 || unlockpt(m) != 0) {
    std::fprintf(stderr, "sg-fault-relay: cannot create a pseudo-terminal\n");
    return 1;
  }
  const std::string host_path = ptsname(m);
  const int keep = open_raw(host_path);  // keep the slave alive and raw until the host opens it
  std::printf("%s\n", host_path.c_str());
  std::fflush(stdout);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  Direction to_dev(m, dev, f, seed), to_host(dev, m, f, seed * 2654435761u + 1);
  while (!g_stop) {
    pollfd p[2] = {{m, POLLIN, 0}, {dev, POLLIN, 0}};
    poll(p, 2, 2);
    to_dev.pump();
    to_host.pump();
  }
  const Stats& a = to_dev.stats();
  const Stats& b = to_host.stats();
  std::fprintf(
      stderr,
      "sg-fault-relay: host->dev frames %llu dropped %llu dup %llu delayed %llu bits %llu; "
      "dev->host frames %llu dropped %llu dup %llu delayed %llu bits %llu\n",
      (unsigned long long)a.frames, (unsigned long long)a.dropped, (unsigned long long)a.duplicated,
      (unsigned long long)a.delayed, (unsigned long long)a.flipped_bits,
      (unsigned long long)b.frames, (unsigned long long)b.dropped, (unsigned long long)b.duplicated,
      (unsigned long long)b.delayed, (unsigned long long)b.flipped_bits);
  close(keep);
  return 0;
}
