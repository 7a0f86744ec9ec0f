// USART1 (PA9 TX, PA10 RX, AF7), 8N1, interrupt-driven in both directions.
// RX: the interrupt moves every received byte into a ring; overruns and a full ring are counted.
// TX: bytes are queued in a ring and the TXE interrupt sends them. QEMU's USART model never
// raises TXE as an interrupt, so a write also pends the USART interrupt in the NVIC by software
// (harmless on silicon, where TXE would raise it anyway).
//
//   usart1_init(clocks.apb2_hz, 115200);
//   usart1_write(p, n);   size_t got = usart1_read(buf, sizeof buf);
#pragma once

#include <cstddef>
#include <cstdint>

namespace armfw::board {

constexpr size_t kUsartRxRing = 1024;  // > two largest frames: 10 ms of 1 Mbaud
constexpr size_t kUsartTxRing = 2048;  // a config reply plus telemetry without dropping
constexpr uint32_t kUsartBaud = 115200;

struct UsartStats {
  uint32_t rx_overruns;  // hardware overrun (ORE) or a full ring: bytes lost
  uint32_t rx_errors;    // framing / noise errors
  uint32_t tx_dropped;   // bytes refused because the TX ring was full
};

void usart1_init(uint32_t pclk_hz, uint32_t baud);

// Queues up to n bytes; returns how many were accepted. Never blocks.
size_t usart1_write(const uint8_t* data, size_t n);

// Takes up to n received bytes out of the RX ring.
size_t usart1_read(uint8_t* out, size_t n);

// True when no received byte waits in the RX ring.
bool usart1_rx_empty();

// True when every queued byte has left the TX ring.
bool usart1_tx_idle();

UsartStats usart1_stats();

}  // namespace armfw::board
