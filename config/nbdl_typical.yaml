# The typical NBDL volunteer (15 G frontal sled tests, seven people: data/nbdl/), a first
# model of real necks, driven by the measured T1 (/chest/imu: specific force in T1's own
# frame and its pitch rate, as config/import/nbdl.yaml imports it; drive_rotation follows it).
#
# How it was made: each volunteer fitted alone (slip, C7-T1 and OC pitch joints with their
# neutral angles, neck length and head CG; least squares on head x/z acceleration along the
# sled axes, head angular acceleration and head rotation, 50-250 ms), this file the median of
# the seven fits; benchmarks/nbdl_volunteers.py re-derives it and prints the ratings
# (docs/volunteers.md). Head mass 4.5 kg and I_yy 0.022 kg·m² stand for an unhelmeted adult
# male head (the records give neither): unverified, not measured on these volunteers.
# Leave-one-subject-out this model does NOT yet predict a volunteer as well as the mean
# response of the other six does (docs/volunteers.md has both tables).
atb_neck:
  ros__parameters:
    drive_topic: /chest/imu
    measured_topic: /head/imu
    drive_rotation: true
    onset_threshold: 19.6133
    integration:
      max_step: 0.001
    effects:
      slip_joint: {enabled: true, k1: 18512.8, c1: 225.75}
      neck_pitch: {enabled: true, S1: 25.976, S2: 1270.27, S3: 0.0, S4: 0.7, S5: 0.4437,
                   V1: 0.594, V2: 0.0, V3: 0.1, theta0: -0.1017}
      head_pitch: {enabled: true, S1: 8.888, S2: 800.62, S3: 0.0, S4: 0.7, S5: 0.5556,
                   V1: 0.243, V2: 0.0, V3: 0.1, theta0: 0.0652}
    segments:
      head_mass: 4.5
      head_inertia: 0.022
      c7t1_to_oc: [0.053739, 0.125894]
      c7t1_to_neck_cg: [0.023247, 0.04921]
      oc_to_head_cg: [0.0204, 0.0442]
      oc_to_head_imu: [0.0204, 0.0442]
