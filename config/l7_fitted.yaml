# config/l7_slip.yaml + head_pitch + seat_coupling + active_muscle + slip_quadratic_damping: the diagnose -> add ladder of atb-neck on bags/l7_drop_10g
# (the bag is reconstructed from published peak values; not the original recording)
atb_neck:
  ros__parameters:
    drive_topic: /seat/imu
    measured_topic: /head/imu
    onset_threshold: 19.6133
    integration:
      max_step: 0.001
    effects:
      slip_joint:
        enabled: true
        k1: 8756.34
        c1: 262.69
      slip_hardening:
        enabled: true
        k2: 689476.0
      slip_quadratic_damping:
        enabled: true
        c2: 552.5936437943758
      head_pitch:
        enabled: true
        S1: 27.67775690627407
        S2: 1854.54
        S3: 0.0
        S4: 0.7
        S5: 0.436332
        V1: 7.440648732357175
        V2: 0.00015797062871111757
        V3: 0.1
      active_muscle:
        enabled: true
        t_delay: 0.05423497658409445
        tau: 0.030846626030260452
        K_m: 43751.6986001637
        C_m: 315.06406008826593
      seat_coupling:
        enabled: true
        omega: 91.80630027624512
        zeta: 0.4027774723833279
