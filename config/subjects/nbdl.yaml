# The seven NBDL 15 G frontal volunteers (data/nbdl/), one record each, as a subjects file
# for `atb-neck population` (docs/volunteers.md). The records give no anthropometry: every
# subject takes the params file's segments (config/nbdl_typical.yaml). The bags are what
# `atb-neck import data/nbdl/15g/nbdl_15g_<test>.csv --map config/import/nbdl.yaml -o
# out/nbdl/<test>` writes (paths relative to this file).
subjects:
  - id: V1635
    segments: &volunteer {head_mass: 4.5, head_inertia: 0.022,
                          c7t1_to_oc: [0.054091, 0.1267188],
                          c7t1_to_neck_cg: [0.02339892, 0.04953277],
                          oc_to_head_cg: [0.01670007, 0.03712175],
                          oc_to_head_imu: [0.01670007, 0.03712175]}
  - {id: V1636, segments: *volunteer}
  - {id: V1637, segments: *volunteer}
  - {id: V1638, segments: *volunteer}
  - {id: V1639, segments: *volunteer}
  - {id: V1641, segments: *volunteer}
  - {id: V1644, segments: *volunteer}
records:
  - {bag: ../../out/nbdl/1635, subject: V1635}
  - {bag: ../../out/nbdl/1636, subject: V1636}
  - {bag: ../../out/nbdl/1637, subject: V1637}
  - {bag: ../../out/nbdl/1638, subject: V1638}
  - {bag: ../../out/nbdl/1639, subject: V1639}
  - {bag: ../../out/nbdl/1641, subject: V1641}
  - {bag: ../../out/nbdl/1644, subject: V1644}
