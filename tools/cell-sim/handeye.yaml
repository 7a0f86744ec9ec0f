%YAML:1.0
---
T_base_cam: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 1., 0., 0., 2.0000000000000001e-01, 0.,
       -9.3075149344034724e-01, 3.6565237242299353e-01,
       -2.2000000000000000e-01, 0., -3.6565237242299353e-01,
       -9.3075149344034724e-01, 5.6000000000000005e-01, 0., 0., 0., 1. ]
rms_mm: 0.
rms_deg: 0.
method: "stereograsp demo: the simulated cell\'s camera placement"
