# The typical NBDL volunteer (15 G frontal sled tests, seven people: data/nbdl/), a first
# model of real necks, driven by the measured T1 (/chest/imu: specific force in T1's own
# frame and its pitch rate, as config/import/nbdl.yaml imports it; drive_rotation follows it).
#
# How it was made: one parameter set fitted to the seven together (slip, C7-T1 and OC pitch
# joints with their neutral angles, stops and the stops' unloading factors S4, chin-chest
# contact, flexion hysteresis and the extensors' reflex, neck length and head CG; least
# squares on head x/z acceleration along the sled axes, head angular acceleration and head
# rotation, 50-250 ms of each record, each over its peak), started from the median of the
# seven volunteers' own fits: `python benchmarks/nbdl_volunteers.py --write-typical FILE` re-derives it and prints
# the ratings (docs/volunteers.md). Head mass 4.5 kg and I_yy 0.022 kg·m² stand for an unhelmeted adult
# male head (the records give neither): unverified, not measured on these volunteers.
# Leave-one-subject-out this model does NOT yet predict a volunteer as well as the mean
# response of the other six does (docs/volunteers.md has both tables). Fitted, not measured:
# a stiff chin-chest contact from 1.50 rad (86°) of flexion from T1, a weak hysteresis (K_h
# 4.8 N·m/rad² from 0.098 rad, unloading ratio 0.10), the extensors' reflex after 59 ms
# (τ 11 ms) as damping only (C_e 1.23 N·m·s/rad, K_e ≈ 0); none is confirmed on these people.
atb_neck:
  ros__parameters:
    drive_topic: /chest/imu
    measured_topic: /head/imu
    drive_rotation: true
    onset_threshold: 19.6133
    integration:
      max_step: 0.001
    effects:
      slip_joint: {enabled: true, k1: 17371.3, c1: 146.8086}
      neck_pitch: {enabled: true, S1: 21.65524, S2: 1709.609, S3: 0.0, S4: 0.7960311,
                   S5: 0.6520777, V1: 0.659033, V2: 0.0, V3: 0.1, theta0: -0.1040337}
      head_pitch: {enabled: true, S1: 10.05011, S2: 248.5372, S3: 0.0, S4: 0.6316729,
                   S5: 0.3752246, V1: 0.1366545, V2: 0.0, V3: 0.1, theta0: 0.0706904}
      chin_chest: {enabled: true, phi_c: 1.50341, K_c: 5485.872, C_c: 4.549711}
      flexion_hysteresis: {enabled: true, phi_h: 0.09786037, K_h: 4.81215, r_u: 0.09550189}
      extensor_reflex: {enabled: true, t_delay: 0.05933303, tau: 0.01142737, K_e: 0.001472727,
                        C_e: 1.226102}
    segments:
      head_mass: 4.5
      head_inertia: 0.022
      c7t1_to_oc: [0.054091, 0.1267188]
      c7t1_to_neck_cg: [0.02339892, 0.04953277]
      oc_to_head_cg: [0.01670007, 0.03712175]
      oc_to_head_imu: [0.01670007, 0.03712175]
