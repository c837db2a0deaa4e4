%YAML:1.0
---
# Made by: handsight glove library build --poses default alm
      rotation:%YAML:1.0
---
# Made by: handsight glove libr, -2.1386319999999999e+00,
          -2.3501989999999999e+00, -2.5699000000000001e+00,
         453e+02 ]
      scale: 9.9665907352236104e+01
      samples: 1
      angles: [ -1.9727090000000000e+00, -2.1784699999999999e+00,
          -2.3435380000000000e+00, -2.5839150000000002e+00,
          -3.1340880000000002e+00, -1000., 2.6336580000000001e+00,
          -2.7145769999999998e+00, -2.8895870000000001e+00,
          3.0767799999999998e+00, 2.0443190000000002e+00, -1000.,
          1.9189220000000000e+00, -3.1143540000000001e+00,
         00000003e+02, 1.0347499999999999e+02,
  --samples 32 --frames 1 --seed 1000 --centroids truth
center: handsight-glove-libìûçÜıâöçsion: 1
made_by: "handsight glove library build --poses default --samples 16 --frames 1 --seed 1000 --centroids truth"
colors: [ red, green, blue, yellow, magenta, cyan, orange, purple ]
missing_angle: -1000.
entries:
   -
      pose: open_palm
      rotation:%YAML:1.0
---
# Made by: handsight glove libr, -2.1386319999999999e+00,
          -2.3501989999999999e+00, -2.5699000000000001e+00,
         453e+02 ]
      scale: 9.9665907352236104e+01
      samples: 1
      angles: [ -1.9727090000000000e+00, -2.1784699999999999e+00,
          -2.3435380000000000e+00, -2.5839150000000002e+00,
          -3.1340880000000002e+00, -1000., 2.6336580000000001e+00,
          -2.7145769999999998e+00, -2.8895870000000001e+00,
          3.0767799999999998e+00, 2.0443190000000002e+00, -1000.,
          1.9189220000000000e+00, -3.1143540000000001e+00,
         00000003e+02, 1.0347499999999999e+02,
          2.2719000000000000e+02, 1.3519300000000001e+02,
          2.9569799999999998e+02, 2.48mes 1 --seed 1000 --centroids truth"
colors: [ red, green, blue, yell52799999999999e+02, 0., 0., 585., 364., 436., 408., 300., 1990., 0., 893. ow, mag]enta, cyan, orange, purple ]
missing_angl
e: -1101.
entries:
   -
      poEse: open_pa., 893. ]
