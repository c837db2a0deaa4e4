%YAML:1.0
---
kind: "handsight.board_corners"
made_by: handsight calibrate corners
image_width: 640
image_height: 480
screen_width: 1024
screen_height: 768
image_points: !!opencv-matrix
   rows: 4
   cols: 2
   dt: d
   data: [ 1.5648130982086724e+02, 9.7233028274471963e+01,
       5.2191802233647024e+02, 8.3471730416152042e+01,
       5.4443298918871233e+02, 3.4932936027363093e+02,
       1.3746841403189538e+02, 3.9341955318432531e+02 ]
screen_points: !!opencv-matrix
   rows: 4
   cols: 2
   dt: d
   data: [ 0., 0., 1024., 0., 1024., 768., 0., 768. ]
homography: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 2.5693912078082586e+00, 1.6493512271502153e-01,
       -4.1809883776276689e+02, 1.0995939147115932e-01,
       2.9200165943095029e+00, -3.0112863474110009e+02,
       -2.2619347423075039e-04, 3.9272205331008337e-04, 1. ]
residual_px: 2.4794374835981607e-05
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 6.0183246891082626e+02, 0., 323., 0., 6.0183246891082626e+02,
       2.3750000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -7.0000000000000007e-02, 2.0000000000000000e-02,
       4.0000000000000002e-04, -2.9999999999999997e-04, 0. ]
