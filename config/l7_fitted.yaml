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
        c2: 553.7263402429523
      head_pitch:
        enabled: true
        S1: 27.684471913435157
        S2: 1854.54
        S3: 0.0
        S4: 0.7
        S5: 0.436332
        V1: 7.438591114680961
        V2: 0.0019029642323334817
        V3: 0.1
      active_muscle:
        enabled: true
        t_delay: 0.054225849910762666
        tau: 0.03070555844907236
        K_m: 43647.151631907574
        C_m: 314.3042816048665
      seat_coupling:
        enabled: true
        omega: 91.81763971030053
        zeta: 0.4013504448327491
