// Semihosting for the test programs that run under QEMU or a debugger (armfw-selftest,
// armfw-bench), never for armfw itself: a BKPT 0xAB hands the request to the host ("Semihosting
// for AArch32 and AArch64": SYS_WRITE0 prints a string, SYS_EXIT_EXTENDED ends the run). On a
// board without a debugger attached BKPT faults, so only these programs include it.
#pragma once

#include <cstdint>

namespace armfw::board::semihost {

inline int call(int op, const void* arg) {
  register int r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

// SYS_WRITE0: a zero-terminated string to the host's console.
inline void put(const char* s) {
  call(0x04, s);
}

// SYS_EXIT_EXTENDED with ADP_Stopped_ApplicationExit: the host's exit status is `code`.
[[noreturn]] inline void exit_with(uint32_t code) {
  const uint32_t block[2] = {0x20026u, code};
  call(0x20, block);
  for (;;) {
  }
}

}  // namespace armfw::board::semihost
