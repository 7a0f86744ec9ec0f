#include "board/stm32f4/usart.hpp"

#include "board/stm32f4/registers.hpp"
#include "board/stm32f4/ring_buffer.hpp"

namespace armfw::board {
namespace {

// Shared with the interrupt handler, hence file-level; nothing else touches them.
RingBuffer<kUsartRxRing> g_rx;
RingBuffer<kUsartTxRing> g_tx;
volatile uint32_t g_rx_overruns = 0, g_rx_errors = 0, g_tx_dropped = 0;

void configure_pin(stm32::GPIO_Regs& gpio, int pin, uint32_t af) {
  gpio.MODER = (gpio.MODER & ~(3u << (2 * pin))) | (stm32::GPIO_MODER_AF << (2 * pin));
  gpio.OSPEEDR |= 2u << (2 * pin);
  gpio.PUPDR = (gpio.PUPDR & ~(3u << (2 * pin))) | (1u << (2 * pin));  // pull-up: idle high
  gpio.AFR[pin >> 3] = (gpio.AFR[pin >> 3] & ~(0xFu << (4 * (pin & 7)))) | (af << (4 * (pin & 7)));
}

}  // namespace

void usart1_init(uint32_t pclk_hz, uint32_t baud) {
  using namespace armfw::board::stm32;
  RCC()->AHB1ENR |= RCC_AHB1ENR_GPIOAEN;
  RCC()->APB2ENR |= RCC_APB2ENR_USART1EN;
  configure_pin(*GPIOA(), 9, 7);
  configure_pin(*GPIOA(), 10, 7);
  USART_Regs& u = *USART1();
  u.CR1 = 0;
  u.BRR = (pclk_hz + baud / 2) / baud;  // OVER8 = 0: mantissa and fraction in one division
  u.CR2 = 0;
  u.CR3 = 0;
  nvic_set_priority(USART1_IRQn, 2);  // above SysTick: no byte is lost while a tick runs
  nvic_enable(USART1_IRQn);
  u.CR1 = USART_CR1_UE | USART_CR1_TE | USART_CR1_RE | USART_CR1_RXNEIE;
}

size_t usart1_write(const uint8_t* data, size_t n) {
  size_t k = 0;
  while (k < n && g_tx.push(data[k])) ++k;
  if (k < n) g_tx_dropped = g_tx_dropped + uint32_t(n - k);
  if (k > 0) {
    stm32::USART1()->CR1 |= stm32::USART_CR1_TXEIE;  // read-modify-write: the ISR clears it too
    stm32::nvic_set_pending(stm32::USART1_IRQn);
  }
  return k;
}

size_t usart1_read(uint8_t* out, size_t n) {
  return g_rx.pop(out, n);
}

bool usart1_rx_empty() {
  return g_rx.empty();
}

bool usart1_tx_idle() {
  return g_tx.empty();
}

UsartStats usart1_stats() {
  return {g_rx_overruns, g_rx_errors, g_tx_dropped};
}

}  // namespace armfw::board

extern "C" void USART1_IRQHandler() {
  using namespace armfw::board::stm32;
  using namespace armfw::board;
  USART_Regs& u = *USART1();
  uint32_t sr = u.SR;
  while (sr & (USART_SR_RXNE | USART_SR_ORE)) {
    const uint8_t b = uint8_t(u.DR);  // reading SR then DR clears RXNE, ORE, FE and NE
    if (sr & USART_SR_ORE) g_rx_overruns = g_rx_overruns + 1;
    if (sr & (USART_SR_FE | USART_SR_NE)) {
      g_rx_errors = g_rx_errors + 1;
    } else if ((sr & USART_SR_RXNE) && !g_rx.push(b)) {
      g_rx_overruns = g_rx_overruns + 1;
    }
    sr = u.SR;
  }
  if (u.CR1 & USART_CR1_TXEIE) {
    uint8_t b;
    while ((u.SR & USART_SR_TXE) && g_tx.pop(b)) u.DR = b;
    if (g_tx.empty()) u.CR1 &= ~USART_CR1_TXEIE;
  }
}
