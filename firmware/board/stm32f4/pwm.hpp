// Servo PWM: seven channels at 1 us resolution, one period of 1/rate (50 Hz by default).
//
//   channel  output     pin   timer        (STM32F4DISCOVERY / "black" STM32F407VET6 board)
//   0  J1    joint 1    PD12  TIM4_CH1 AF2  (green LED on the DISCOVERY: it glows with J1)
//   1  J2    joint 2    PD13  TIM4_CH2 AF2  (orange LED)
//   2  J3    joint 3    PD14  TIM4_CH3 AF2  (red LED)
//   3  J4    joint 4    PD15  TIM4_CH4 AF2  (blue LED)
//   4  J5    joint 5    PC6   TIM3_CH1 AF2
//   5  J6    joint 6    PC7   TIM3_CH2 AF2
//   6  G     gripper    PC8   TIM3_CH3 AF2
//
// Pulse widths are preloaded and take effect together at the next period start, so a servo
// never sees a truncated pulse. 0 us means no pulse at all (the servo goes limp).
//
//   pwm_init(clocks.apb1_timer_hz, 50);   pwm_set_us(pulses);   pwm_freeze();  // in a fault
#pragma once

#include <cstdint>

namespace armfw::board {

constexpr int kPwmChannels = 7;

void pwm_init(uint32_t timer_clock_hz, uint32_t rate_hz);

// Changes the servo frame rate (50..333 Hz); pulse widths stay.
void pwm_set_rate(uint32_t rate_hz);

// Pulse widths in microseconds per channel; clamped to [0, period].
void pwm_set_us(const float pulse_us[kPwmChannels]);

// The last pulse widths as loaded into the compare registers (us).
void pwm_get_us(uint32_t pulse_us[kPwmChannels]);

// Stops every further change: the last complete set of pulses keeps running in hardware.
// Safe to call from a fault handler.
void pwm_freeze();

}  // namespace armfw::board
