# The typical NBDL volunteer (15 G frontal sled tests, seven people: data/nbdl/), a first
# model of real necks, driven by the measured T1 (/chest/imu: specific force in T1's own
# frame and its pitch rate, as config/import/nbdl.yaml imports it; drive_rotation follows it).
#
# How it was made: one parameter set fitted to the seven together (slip, C7-T1 and OC pitch
# joints with their neutral angles and stops, neck length and head CG; least squares on head
# x/z acceleration along the sled axes, head angular acceleration and head rotation, 50-250 ms
# of each record, each over its peak), started from the median of the seven volunteers' own
# fits: `python benchmarks/nbdl_volunteers.py --write-typical FILE` re-derives it and prints
# the ratings (docs/volunteers.md). Head mass 4.5 kg and I_yy 0.022 kg·m² stand for an unhelmeted adult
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
      slip_joint: {enabled: true, k1: 13964.96, c1: 145.6085}
      neck_pitch: {enabled: true, S1: 20.45672, S2: 1341.148, S3: 0.0, S4: 0.7, S5: 0.5732314,
                   V1: 0.7749781, V2: 0.0, V3: 0.1, theta0: -0.1586197}
      head_pitch: {enabled: true, S1: 10.49122, S2: 182.4807, S3: 0.0, S4: 0.7, S5: 0.4059679,
                   V1: 0.2856174, V2: 0.0, V3: 0.1, theta0: 0.1675682}
    segments:
      head_mass: 4.5
      head_inertia: 0.022
      c7t1_to_oc: [0.05345692, 0.1252334]
      c7t1_to_neck_cg: [0.02312462, 0.04895213]
      oc_to_head_cg: [0.01923503, 0.03845669]
      oc_to_head_imu: [0.01923503, 0.03845669]
