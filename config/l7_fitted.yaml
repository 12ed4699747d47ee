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
        c2: 553.6240633492416
      head_pitch:
        enabled: true
        S1: 27.680917220444297
        S2: 1854.54
        S3: 0.0
        S4: 0.7
        S5: 0.436332
        V1: 7.4397586817813
        V2: 0.0004945668479304226
        V3: 0.1
        theta0: 0.0
      active_muscle:
        enabled: true
        t_delay: 0.05422626538080784
        tau: 0.030720687783176243
        K_m: 43654.226159492966
        C_m: 314.2781990563528
      seat_coupling:
        enabled: true
        omega: 91.82204134110214
        zeta: 0.40145509102827553
