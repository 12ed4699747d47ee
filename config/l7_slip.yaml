# Thesis model (iii), the viscoelastic slip joint (thesis §5.3, ch. 6, Table 5.3):
#   k1 = 50 lbf/in = 8756.34 N/m, k2 = 100 lbf/in² = 689476 N/m², c = 1.5 lbf·s/in = 262.690 N·s/m;
#   neck and head pitch locked. Driven from the chest accelerometer as the thesis did.
atb_neck:
  ros__parameters:
    drive_topic: /chest/imu
    onset_threshold: 19.6133        # m/s² (2 G)
    effects:
      slip_joint: {enabled: true, k1: 8756.34, c1: 262.690}
      slip_hardening: {enabled: true, k2: 689476.0}
