# Import map for the NBDL 15 G frontal volunteer sled tests (data/nbdl/15g/*.csv):
#   atb-neck import data/nbdl/15g/nbdl_15g_1635.csv --map config/import/nbdl.yaml -o BAG
# T1 drives the model (/chest/imu); the head is the measured /head/imu. What each channel is,
# as far as the files let one tell (data/nbdl/README.md); the import checks it.
axes: rep103                 # x forward, z up (head z falls as the head flexes)
time_column: time_ms
time_unit: ms
drive_topic: /chest/imu
frame: fixed                 # accelerations along sled-aligned axes that do not rotate
gravity: removed             # every acceleration channel is ≈ 0 before the pulse
channels:
  - {source: t1_x_accel_g, topic: /chest/imu, kind: acceleration, axis: x, unit: g}
  - {source: t1_z_accel_g, topic: /chest/imu, kind: acceleration, axis: z, unit: g}
  - {source: t1_y_rot_deg, topic: /chest/imu, kind: angle, axis: y, unit: deg}
  - {source: t1_x_disp_mm, topic: /chest/imu, kind: displacement, axis: x, unit: mm, relative_to: sled}
  - {source: t1_z_disp_mm, topic: /chest/imu, kind: displacement, axis: z, unit: mm, relative_to: sled}
  - {source: head_x_accel_g, topic: /head/imu, kind: acceleration, axis: x, unit: g}
  - {source: head_z_accel_g, topic: /head/imu, kind: acceleration, axis: z, unit: g}
  - {source: head_y_rot_accel_rad_s2, topic: /head/imu, kind: angular_acceleration, axis: y, unit: rad/s²}
  - {source: head_y_rot_deg, topic: /head/imu, kind: angle, axis: y, unit: deg}
  # the head displacements agree with the double integral of head minus T1 acceleration,
  # not of head minus sled: they are relative to T1 (the import's check says by how much)
  - {source: head_x_disp_mm, topic: /head/imu, kind: displacement, axis: x, unit: mm, relative_to: /chest/imu}
  - {source: head_z_disp_mm, topic: /head/imu, kind: displacement, axis: z, unit: mm, relative_to: /chest/imu}
