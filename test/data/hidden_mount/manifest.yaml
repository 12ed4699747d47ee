# TEST-ONLY truth of the sensor-mount bags. Nothing outside test/ may read this.
hidden_mount_40:
  effect: sensor_mount
  params:
    omega: 251.32741228718345
    zeta: 0.15
  frequency_hz: 40.0
  peak_G: 10.0
  pulse:
    rise_s: 0.05
    fall_s: 0.1
    jerk: 0.3
    hold_s: 0.0
hidden_mount_25:
  effect: sensor_mount
  params:
    omega: 157.07963267948966
    zeta: 0.3
  frequency_hz: 25.0
  peak_G: 9.0
  pulse:
    rise_s: 0.06
    fall_s: 0.12
    jerk: 0.2
    hold_s: 0.01
hidden_mount_60:
  effect: sensor_mount
  params:
    omega: 376.99111843077515
    zeta: 0.1
  frequency_hz: 60.0
  peak_G: 11.0
  pulse:
    rise_s: 0.045
    fall_s: 0.1
    jerk: 0.4
    hold_s: 0.0
