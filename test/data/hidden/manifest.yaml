# TEST-ONLY truth of the hidden-effect bags. Nothing outside test/ may read this.
hidden_muscle:
  effect: active_muscle
  params:
    t_delay: 0.025
    tau: 0.015
    K_m: 20000.0
    C_m: 150.0
  peak_G: 10.0
  pulse:
    rise_s: 0.07
    fall_s: 0.12
    jerk: 0.2
    hold_s: 0.0
hidden_seat:
  effect: seat_coupling
  params:
    omega: 60.0
    zeta: 0.3
  peak_G: 8.0
  pulse:
    rise_s: 0.05
    fall_s: 0.1
    jerk: 0.5
    hold_s: 0.01
hidden_helmet:
  effect: helmet_mass
  params:
    dm: 1.5
    dx: 0.06
    dz: 0.05
  peak_G: 12.0
  pulse:
    rise_s: 0.06
    fall_s: 0.14
    jerk: 0.0
    hold_s: 0.02
hidden_qdamp:
  effect: slip_quadratic_damping
  params:
    c2: 2500.0
  peak_G: 11.0
  pulse:
    rise_s: 0.04
    fall_s: 0.09
    jerk: 0.6
    hold_s: 0.0
hidden_neck:
  effect: neck_pitch
  params:
    S1: 400.0
    S2: 1854.54
    S3: 0.0
    S4: 0.7
    S5: 0.436332
    V1: 2.0
    V2: 0.0
    V3: 0.1
  peak_G: 9.0
  pulse:
    rise_s: 0.06
    fall_s: 0.12
    jerk: 0.3
    hold_s: 0.01
hidden_head:
  effect: head_pitch
  params:
    S1: 150.0
    S2: 1854.54
    S3: 0.0
    S4: 0.7
    S5: 0.436332
    V1: 1.5
    V2: 0.0
    V3: 0.1
  peak_G: 7.0
  pulse:
    rise_s: 0.05
    fall_s: 0.11
    jerk: 0.4
    hold_s: 0.0
hidden_none:
  effect: null
  params: null
  peak_G: 6.0
  pulse:
    rise_s: 0.08
    fall_s: 0.16
    jerk: 0.1
    hold_s: 0.03
