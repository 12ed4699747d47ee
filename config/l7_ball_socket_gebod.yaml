# Thesis model (i), the original ATB ball-and-socket neck with GEBOD joint coefficients
# (thesis §5.2, Table 5.2): S1 = 0, S2 = 5.0 in·lb/deg² = 1854.54 N·m/rad², S3 = 0, S4 = 0.7,
# S5 = 25° = 0.436332 rad, V1 = 0.1 in·lb·s/deg = 0.647362 N·m·s/rad, V2 = 0 (no Coulomb);
# slip locked. Driven from the chest accelerometer as the thesis did.
atb_neck:
  ros__parameters:
    drive_topic: /chest/imu
    onset_threshold: 19.6133        # m/s² (2 G)
    effects:
      neck_pitch: {enabled: true, S1: 0.0, S2: 1854.54, S3: 0.0, S4: 0.7, S5: 0.436332, V1: 0.647362, V2: 0.0, V3: 0.1}
      head_pitch: {enabled: true, S1: 0.0, S2: 1854.54, S3: 0.0, S4: 0.7, S5: 0.436332, V1: 0.647362, V2: 0.0, V3: 0.1}
