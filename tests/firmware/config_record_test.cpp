// The configuration store's flash write against a flash model with a power loss at every byte
// of the write: afterwards the old configuration or the new one is read, never a mix, never
// neither (QEMU's flash is read-only, so this is where the write path is tested).
//
// The model is NOR flash: an erase sets a slot to 0xFF, programming can only clear bits, a word
// is programmed byte by byte. A power loss stops everything at a given byte: that byte gets a
// random part of its bits, the rest of the write never happens; an erase cut short leaves its
// slot as random garbage.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "core/config_record.hpp"

namespace {

class NorFlash final : public armfw::ConfigFlash {
 public:
  static constexpr size_t kSlot = 4096;

  explicit NorFlash(uint32_t seed) : rng_(seed) {
    for (auto& s : mem_) s.assign(kSlot, 0xFF);
  }

  size_t slot_size() const override { return kSlot; }
  const uint8_t* slot(int i) const override { return mem_[i].data(); }
  bool erase(int i) override {
    if (cut()) {
      for (auto& b : mem_[i]) b = uint8_t(rng_());
      return false;
    }
    std::fill(mem_[i].begin(), mem_[i].end(), 0xFF);
    return true;
  }
  bool program(int i, size_t offset, uint32_t word) override {
    EXPECT_EQ(offset % 4, 0u);
    EXPECT_LE(offset + 4, kSlot);
    for (int k = 0; k < 4; ++k) {
      const uint8_t v = uint8_t(word >> (8 * k));
      if (cut()) {
        mem_[i][offset + k] &= uint8_t(v | rng_());  // torn: some of the bits got through
        return false;
      }
      mem_[i][offset + k] &= v;
    }
    return true;
  }

  // A power loss after `ops` more byte operations (-1 = never).
  void power_loss_after(long ops) { budget_ = ops; }
  long ops_done() const { return done_; }
  bool dead() const { return dead_; }
  void reboot() {
    dead_ = false;
    budget_ = -1;
  }

 private:
  bool cut() {
    if (dead_) return true;
    ++done_;
    if (budget_ >= 0 && budget_-- == 0) {
      dead_ = true;
      return true;
    }
    return false;
  }

  std::mt19937 rng_;
  std::vector<uint8_t> mem_[kSlots];
  long budget_ = -1;
  long done_ = 0;
  bool dead_ = false;
};

std::vector<uint8_t> payload(uint8_t tag, size_t n) {
  std::vector<uint8_t> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = uint8_t(tag * 31 + i * 7);
  return p;
}

bool is(const armfw::ConfigBlob& b, const std::vector<uint8_t>& p) {
  return b.data && b.size == p.size() && std::memcmp(b.data, p.data(), p.size()) == 0;
}

TEST(ConfigRecord, SaveThenLoad) {
  NorFlash f(1);
  EXPECT_FALSE(armfw::config_store_load(f).data);
  const auto a = payload(1, 333), b = payload(2, 401), c = payload(3, 7);
  ASSERT_TRUE(armfw::config_store_save(f, a.data(), a.size()));
  EXPECT_TRUE(is(armfw::config_store_load(f), a));
  ASSERT_TRUE(armfw::config_store_save(f, b.data(), b.size()));
  EXPECT_TRUE(is(armfw::config_store_load(f), b));
  ASSERT_TRUE(armfw::config_store_save(f, c.data(), c.size()));
  EXPECT_TRUE(is(armfw::config_store_load(f), c));
  EXPECT_FALSE(armfw::config_store_save(f, c.data(), 0));
  EXPECT_FALSE(armfw::config_store_save(f, c.data(), armfw::kConfigMaxPayload + 1));
  EXPECT_TRUE(is(armfw::config_store_load(f), c)) << "a refused save changes nothing";
}

// For k earlier saves (so the current record sits in either slot, with an older one in the
// other), a power loss at every byte operation of the next save: old or new, never a mix.
TEST(ConfigRecord, PowerLossAtEveryByteLeavesOldOrNew) {
  for (int history = 0; history <= 3; ++history) {
    std::vector<std::vector<uint8_t>> saved;
    // How many byte operations a whole save takes from this history.
    long total = 0;
    {
      NorFlash f(7);
      for (int h = 0; h < history; ++h) {
        saved.push_back(payload(uint8_t(10 + h), 200 + 37 * size_t(h)));
        ASSERT_TRUE(armfw::config_store_save(f, saved.back().data(), saved.back().size()));
      }
      const long before = f.ops_done();
      const auto next = payload(99, 389);
      ASSERT_TRUE(armfw::config_store_save(f, next.data(), next.size()));
      total = f.ops_done() - before;
    }
    ASSERT_GT(total, 389);
    const auto next = payload(99, 389);
    int old_seen = 0, new_seen = 0;
    for (long cut = 0; cut <= total; ++cut) {
      NorFlash f(uint32_t(1000 + cut));
      for (const auto& p : saved) ASSERT_TRUE(armfw::config_store_save(f, p.data(), p.size()));
      f.power_loss_after(cut);
      const bool ok = armfw::config_store_save(f, next.data(), next.size());
      EXPECT_EQ(ok, cut == total) << "history " << history << " cut " << cut;
      f.reboot();
      const armfw::ConfigBlob b = armfw::config_store_load(f);
      if (is(b, next)) {
        ++new_seen;
      } else if (!saved.empty() && is(b, saved.back())) {
        ++old_seen;
        EXPECT_LT(cut, total);
      } else if (saved.empty() && !b.data) {
        ++old_seen;  // there was nothing before: still nothing
      } else {
        ADD_FAILURE() << "history " << history << ", power loss at byte operation " << cut << " of "
                      << total << ": neither the old nor the new configuration ("
                      << (b.data ? "a different record" : "none") << ")";
      }
      // A later save after the interrupted one still works and wins.
      const auto after = payload(55, 120);
      ASSERT_TRUE(armfw::config_store_save(f, after.data(), after.size()));
      EXPECT_TRUE(is(armfw::config_store_load(f), after));
    }
    EXPECT_GT(old_seen, 0);
    EXPECT_GT(new_seen, 0);
  }
}

TEST(ConfigRecord, FormatOneRecordStillReadAndReplaced) {
  // What earlier firmware wrote to sector 11 (slot 1): a 16-byte header without a generation.
  NorFlash f(3);
  const auto p = payload(4, 90);
  const armfw::ConfigRecordHeader h2 = armfw::config_record_header(p.data(), p.size());
  std::vector<uint8_t> rec(16 + p.size());
  const uint32_t magic = armfw::kConfigMagic, vl = 1u | uint32_t(p.size()) << 16, crc = h2.crc;
  const uint32_t check = ~(magic ^ (1u << 16) ^ uint32_t(p.size()) ^ crc);
  const uint32_t words[4] = {magic, vl, crc, check};
  std::memcpy(rec.data(), words, 16);
  std::memcpy(rec.data() + 16, p.data(), p.size());
  for (size_t i = 0; i < rec.size(); i += 4) {
    uint32_t w = 0xFFFFFFFFu;
    std::memcpy(&w, rec.data() + i, std::min<size_t>(4, rec.size() - i));
    ASSERT_TRUE(f.program(1, i, w));
  }
  EXPECT_TRUE(is(armfw::config_store_load(f), p));
  EXPECT_EQ(armfw::config_record_check(rec.data(), rec.size()), int(p.size()));
  const auto q = payload(5, 60);
  ASSERT_TRUE(armfw::config_store_save(f, q.data(), q.size()));
  const armfw::ConfigBlob b = armfw::config_store_load(f);
  EXPECT_TRUE(is(b, q));
  EXPECT_EQ(b.slot, 0) << "the format-1 record's slot is kept until the new one is whole";
}

TEST(ConfigRecord, GenerationWrapsInSerialOrder) {
  // Two valid records with generations 0xFFFFFFFF and 0 (after a wrap): 0 is the newer.
  NorFlash f(4);
  const auto a = payload(6, 40), b = payload(7, 44);
  auto write = [&f](int slot, const std::vector<uint8_t>& p, uint32_t gen) {
    const armfw::ConfigRecordHeader h = armfw::config_record_header(p.data(), p.size(), gen);
    std::vector<uint8_t> rec(sizeof h + p.size() + 3, 0xFF);
    std::memcpy(rec.data(), &h, sizeof h);
    std::memcpy(rec.data() + sizeof h, p.data(), p.size());
    for (size_t i = 0; i + 4 <= rec.size(); i += 4) {
      uint32_t w;
      std::memcpy(&w, rec.data() + i, 4);
      ASSERT_TRUE(f.program(slot, i, w));
    }
  };
  write(0, a, 0xFFFFFFFFu);
  write(1, b, 0);
  EXPECT_TRUE(is(armfw::config_store_load(f), b));
}

TEST(ConfigRecord, CorruptionIsRefused) {
  const auto p = payload(8, 64);
  const armfw::ConfigRecordHeader h = armfw::config_record_header(p.data(), p.size(), 5);
  std::vector<uint8_t> rec(sizeof h + p.size());
  std::memcpy(rec.data(), &h, sizeof h);
  std::memcpy(rec.data() + sizeof h, p.data(), p.size());
  ASSERT_EQ(armfw::config_record_check(rec.data(), rec.size()), int(p.size()));
  for (size_t i = 0; i < rec.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      rec[i] ^= uint8_t(1u << bit);
      EXPECT_EQ(armfw::config_record_check(rec.data(), rec.size()), -1)
          << "byte " << i << " bit " << bit;
      rec[i] ^= uint8_t(1u << bit);
    }
  }
  EXPECT_EQ(armfw::config_record_check(rec.data(), rec.size() - 1), -1) << "truncated";
}

}  // namespace
