// armfw-selftest: board bring-up checks run under QEMU (netduinoplus2) with semihosting.
// Prints one line per check and exits with the number of failed checks (0 = all passed).
//
// Stage 1 checks start-up (data/bss/constructors/FPU), clocks, SysTick, PWM and the
// configuration record, then provokes a usage fault. The fault handler records it and resets;
// stage 2 (after the reset) checks that the fault was reported, then exits.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "armlink.pb.h"
#include "board/stm32f4/clock.hpp"
#include "board/stm32f4/config_store.hpp"
#include "board/stm32f4/fault_record.hpp"
#include "board/stm32f4/pwm.hpp"
#include "board/stm32f4/registers.hpp"
#include "board/stm32f4/semihost.hpp"
#include "board/stm32f4/systick.hpp"
#include "board/stm32f4/usart.hpp"

namespace {

using namespace armfw::board;  // stm32:: registers
using armfw::board::semihost::exit_with;
using armfw::board::semihost::put;

uint32_t g_failed = 0;
void check(bool ok, const char* what) {
  put(ok ? "PASS " : "FAIL ");
  put(what);
  put("\n");
  if (!ok) ++g_failed;
}

// Start-up evidence: an initialised datum, a zeroed one and a constructor that ran.
volatile uint32_t g_data_word = 0xC0FFEE42u;
volatile uint32_t g_bss_word;
struct Constructed {
  Constructed() { value = 0x5EED; }
  volatile uint32_t value = 0;
};
Constructed g_constructed;

// Which stage we are in survives the reset that the provoked fault causes.
struct Stage {
  uint32_t magic, stage;
};
__attribute__((section(".noinit"))) Stage g_stage;
constexpr uint32_t kStageMagic = 0x57A6E000u;

void stage_one() {
  check(g_data_word == 0xC0FFEE42u, ".data copied from flash");
  check(g_bss_word == 0, ".bss zeroed");
  check(g_constructed.value == 0x5EED, "static constructor ran");
  const uint32_t cpacr = *reinterpret_cast<volatile uint32_t*>(stm32::kCPACR);
  check(((cpacr >> 20) & 0xF) == 0xF, "FPU enabled (CPACR CP10/CP11 full access)");
  volatile float x = 2.0f;
  check(std::fabs(std::sqrt(x) - 1.41421356f) < 1e-6f, "single-precision float works");

  const armfw::board::Clocks c = armfw::board::clock_init();
  check(c.sysclk_hz == armfw::board::kSysclkHz,
        "clock_init returns (every ready-poll has a timeout)");
  check(c.apb2_hz == c.sysclk_hz / 2 && c.apb1_timer_hz == c.sysclk_hz / 2, "bus clocks derived");

  armfw::board::systick_init(c.sysclk_hz);
  const uint32_t t0 = armfw::board::systick_ms();
  for (int i = 0; i < 20; ++i) stm32::wait_for_interrupt();
  const uint32_t dt = armfw::board::systick_ms() - t0;
  check(dt >= 19 && dt <= 21, "SysTick interrupts at 1 kHz (20 sleeps = 20 ms)");

  armfw::board::usart1_init(c.apb2_hz, armfw::board::kUsartBaud);
  const uint8_t hello[] = "armfw-selftest usart1\n";
  check(armfw::board::usart1_write(hello, sizeof hello - 1) == sizeof hello - 1,
        "usart1 accepts TX bytes");
  for (int i = 0; i < 5 && !armfw::board::usart1_tx_idle(); ++i) stm32::wait_for_interrupt();
  check(armfw::board::usart1_tx_idle(), "usart1 TX ring drained by the interrupt");

  armfw::board::pwm_init(c.apb1_timer_hz, 50);
  const float in[armfw::board::kPwmChannels] = {1500.0f, 500.0f, 2500.0f, 0.0f, -3.0f, NAN, 1e9f};
  armfw::board::pwm_set_us(in);
  uint32_t out[armfw::board::kPwmChannels];
  armfw::board::pwm_get_us(out);
  check(out[0] == 1500 && out[1] == 500 && out[2] == 2500, "PWM compare values in microseconds");
  check(out[3] == 0 && out[4] == 0 && out[5] == 0, "PWM 0/negative/NaN give no pulse");
  check(out[6] == 20000, "PWM clamps to the 50 Hz period");

  uint8_t rec[sizeof(armfw::board::ConfigRecordHeader) + 8];
  const uint8_t payload[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  const armfw::board::ConfigRecordHeader h =
      armfw::board::config_record_header(payload, sizeof payload);
  std::memcpy(rec, &h, sizeof h);
  std::memcpy(rec + sizeof h, payload, sizeof payload);
  check(armfw::board::config_record_check(rec, sizeof rec) == 8,
        "config record accepted when intact");
  rec[sizeof h + 3] ^= 0x10;
  check(armfw::board::config_record_check(rec, sizeof rec) == -1,
        "config record refused on a payload CRC error");
  rec[sizeof h + 3] ^= 0x10;
  rec[4] = uint8_t(armfw::board::kConfigFormatVersion + 1);
  check(armfw::board::config_record_check(rec, sizeof rec) == -1,
        "config record refused for another format version");
  check(armfw::board::config_record_check(rec, 10) == -1, "config record refused when truncated");
  check(!armfw::board::config_store_save(payload, 0), "empty configuration refused");

  g_stage = {kStageMagic, 2};
  put("provoking a usage fault\n");
  asm volatile("udf #0");
  check(false, "the fault handler took over");
}

void stage_two() {
  g_stage = {0, 0};
  const armfw::board::LastReset r = armfw::board::take_last_reset();
  check(r.fault_code == armlink_FaultCode_FAULT_HARD_FAULT, "fault reported after the reset");
  check(r.kind == armfw::board::kFaultKindUsage, "fault kind is a usage fault");
  check(r.pc >= 0x08000000u && r.pc < 0x08100000u, "faulting PC recorded (in flash)");
  check((r.cfsr & (1u << 16)) != 0, "CFSR.UNDEFINSTR recorded");
  const armfw::board::LastReset again = armfw::board::take_last_reset();
  check(again.fault_code == 0, "fault record cleared once read");
}

}  // namespace

int main() {
  if (g_stage.magic == kStageMagic && g_stage.stage == 2) {
    stage_two();
    exit_with(g_failed);
  }
  stage_one();
  exit_with(g_failed + 100);
}
