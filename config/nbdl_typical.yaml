# The typical NBDL volunteer (15 G frontal sled tests, seven people: data/nbdl/), a first
# model of real necks, driven by the measured T1 (/chest/imu: specific force in T1's own
# frame and its pitch rate, as config/import/nbdl.yaml imports it; drive_rotation follows it).
#
# How it was made: one parameter set fitted to the seven together (slip, C7-T1 and OC pitch
# joints with their neutral angles, stops and the stops' unloading factors S4, chin-chest
# contact and flexion hysteresis, neck length and head CG; least squares on head
# x/z acceleration along the sled axes, head angular acceleration and head rotation, 50-250 ms
# of each record, each over its peak), started from the median of the seven volunteers' own
# fits: `python benchmarks/nbdl_volunteers.py --write-typical FILE` re-derives it and prints
# the ratings (docs/volunteers.md). Head mass 4.5 kg and I_yy 0.022 kg·m² stand for an unhelmeted adult
# male head (the records give neither): unverified, not measured on these volunteers.
# Leave-one-subject-out this model does NOT yet predict a volunteer as well as the mean
# response of the other six does (docs/volunteers.md has both tables). Not physical as they
# stand: the "contact" is a soft spring (K_c 6 N·m/rad from 41° of flexion from T1), and the
# hysteresis sits on its bounds (onset phi_h at 0.05 rad, unloading ratio r_u ≈ 0: a
# stiffening that only resists loading, i.e. pure dissipation).
atb_neck:
  ros__parameters:
    drive_topic: /chest/imu
    measured_topic: /head/imu
    drive_rotation: true
    onset_threshold: 19.6133
    integration:
      max_step: 0.001
    effects:
      slip_joint: {enabled: true, k1: 19085.99, c1: 146.5326}
      neck_pitch: {enabled: true, S1: 18.78244, S2: 1296.415, S3: 0.0, S4: 0.8304243,
                   S5: 0.6360424, V1: 0.6636767, V2: 0.0, V3: 0.1, theta0: -0.16324}
      head_pitch: {enabled: true, S1: 3.742767, S2: 510.8037, S3: 0.0, S4: 0.6921435,
                   S5: 0.4341201, V1: 0.1630151, V2: 0.0, V3: 0.1, theta0: -0.07400237}
      chin_chest: {enabled: true, phi_c: 0.7113461, K_c: 6.151584, C_c: 0.8886509}
      flexion_hysteresis: {enabled: true, phi_h: 0.05036602, K_h: 5.271697, r_u: 9.227819e-09}
    segments:
      head_mass: 4.5
      head_inertia: 0.022
      c7t1_to_oc: [0.04792284, 0.1122687]
      c7t1_to_neck_cg: [0.02073067, 0.0438844]
      oc_to_head_cg: [0.01735676, 0.04264095]
      oc_to_head_imu: [0.01735676, 0.04264095]
