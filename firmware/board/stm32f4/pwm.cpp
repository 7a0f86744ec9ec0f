#include "board/stm32f4/pwm.hpp"

#include "board/stm32f4/registers.hpp"

namespace armfw::board {
namespace {

constexpr uint32_t kTickHz = 1'000'000;  // timer counts microseconds
constexpr uint32_t TIM_CR1_UDIS = 1u << 1;

struct Channel {
  stm32::TIM_Regs* (*timer)();
  uint8_t ch;  // 0..3
  stm32::GPIO_Regs* (*port)();
  uint8_t pin;
};

constexpr Channel kChannels[kPwmChannels] = {
    {stm32::TIM4, 0, stm32::GPIOD, 12}, {stm32::TIM4, 1, stm32::GPIOD, 13},
    {stm32::TIM4, 2, stm32::GPIOD, 14}, {stm32::TIM4, 3, stm32::GPIOD, 15},
    {stm32::TIM3, 0, stm32::GPIOC, 6},  {stm32::TIM3, 1, stm32::GPIOC, 7},
    {stm32::TIM3, 2, stm32::GPIOC, 8},
};

uint32_t period_us(uint32_t rate_hz) {
  if (rate_hz < 50) rate_hz = 50;
  if (rate_hz > 333) rate_hz = 333;
  return kTickHz / rate_hz;
}

void init_timer(stm32::TIM_Regs& t, uint32_t timer_clock_hz, uint32_t period, int channels) {
  using namespace armfw::board::stm32;
  t.CR1 = 0;
  t.PSC = timer_clock_hz / kTickHz - 1;
  t.ARR = period - 1;
  const uint32_t oc = TIM_CCMR_OCxM_PWM1 | TIM_CCMR_OCxPE;  // PWM mode 1, preloaded compare
  t.CCMR1 = oc | (oc << 8);
  t.CCMR2 = oc | (oc << 8);
  uint32_t ccer = 0;
  for (int c = 0; c < channels; ++c) {
    t.CCR[c] = 0;
    ccer |= TIM_CCER_CCxE << (4 * c);
  }
  t.CCER = ccer;
  t.EGR = TIM_EGR_UG;  // load PSC, ARR and CCR now
  t.CR1 = TIM_CR1_ARPE | TIM_CR1_CEN;
}

}  // namespace

void pwm_init(uint32_t timer_clock_hz, uint32_t rate_hz) {
  using namespace armfw::board::stm32;
  RCC()->AHB1ENR |= RCC_AHB1ENR_GPIOCEN | RCC_AHB1ENR_GPIODEN;
  RCC()->APB1ENR |= RCC_APB1ENR_TIM3EN | RCC_APB1ENR_TIM4EN;
  const uint32_t period = period_us(rate_hz);
  init_timer(*TIM4(), timer_clock_hz, period, 4);
  init_timer(*TIM3(), timer_clock_hz, period, 3);
  for (const Channel& c : kChannels) {
    GPIO_Regs& g = *c.port();
    const int p = c.pin;
    g.AFR[p >> 3] = (g.AFR[p >> 3] & ~(0xFu << (4 * (p & 7)))) | (2u << (4 * (p & 7)));
    g.OSPEEDR |= 1u << (2 * p);
    g.PUPDR &= ~(3u << (2 * p));
    g.MODER = (g.MODER & ~(3u << (2 * p))) | (GPIO_MODER_AF << (2 * p));
  }
}

void pwm_set_rate(uint32_t rate_hz) {
  const uint32_t period = period_us(rate_hz);
  stm32::TIM4()->ARR = period - 1;
  stm32::TIM3()->ARR = period - 1;
}

void pwm_set_us(const float pulse_us[kPwmChannels]) {
  for (int i = 0; i < kPwmChannels; ++i) {
    stm32::TIM_Regs& t = *kChannels[i].timer();
    const float p = pulse_us[i];
    const float max = float(t.ARR + 1);
    uint32_t v = 0;
    if (p >= max) {
      v = uint32_t(max);
    } else if (p > 0.0f) {  // false for NaN: no pulse
      v = uint32_t(p + 0.5f);
    }
    t.CCR[kChannels[i].ch] = v;
  }
}

void pwm_get_us(uint32_t pulse_us[kPwmChannels]) {
  for (int i = 0; i < kPwmChannels; ++i) pulse_us[i] = kChannels[i].timer()->CCR[kChannels[i].ch];
}

void pwm_freeze() {
  stm32::TIM4()->CR1 |= TIM_CR1_UDIS;
  stm32::TIM3()->CR1 |= TIM_CR1_UDIS;
}

}  // namespace armfw::board
