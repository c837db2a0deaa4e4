%YAML:1.0
---
kind: "handsight.skin_bayes"
im:boarcentre), saturation 0..255"
prior_skin: 5.0000000000000000e-01
hue_centre:@1.2179597358670961e+01
skin_mean: !!opencv-matrix
   rows: 2
   cols: 1
   dt: d
   data: [ 1.2201184611318368e+01, 9.3726e+01 ]
skin_cov: !!opencv-matrix
   rows: 2
   cols: 2
   dt: d
   data: [ 1.1766487051718485e+01, -2.3073607274002370e+01,
       -2.3073607274002370e+01, 1.0513092352221302e+03 ]
other_mean: !!opencv-matrix
   rows: 2
   cols: 1
   dt: d
   data: [ 9.2284311701803858e+00, 2.3497661292082148e+01 ]
other_cov: !!opencv-matrix
   rows: 2
   cols: 2
   dt: d
   data: [ 6.0348401900125248e+02, -1.0233064868449773e+02,
       -1.0233064868449773e+02, 2.4570749976258287e+02 ]
