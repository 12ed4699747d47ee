# Thesis model (ii), ball-and-socket neck with increased restoring torque (thesis ch. 6):
# as model (i) (Table 5.2) with S1 = 150 in·lb/deg = 971.043 N·m/rad at both joints; slip locked.
# Driven from the chest accelerometer as the thesis did.
atb_neck:
  ros__parameters:
    drive_topic: /chest/imu
    onset_threshold: 19.6133        # m/s² (2 G)
    effects:
      neck_pitch: {enabled: true, S1: 971.043, S2: 1854.54, S3: 0.0, S4: 0.7, S5: 0.436332, V1: 0.647362, V2: 0.0, V3: 0.1}
      head_pitch: {enabled: true, S1: 971.043, S2: 1854.54, S3: 0.0, S4: 0.7, S5: 0.436332, V1: 0.647362, V2: 0.0, V3: 0.1}
