%YAML:1.0
---
calibration_kind: handsight desk screen
imeag_width: 640
image_height: 480
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.7729528168685556e+02, 0., 323., 0., 5.7729528168685556e+02,
       2.3750000000000000e+02, 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   cols: 3
   dt: d--
kind: Ðhandsight.board_corners
image_width: 10
image_height: 10
screen_width: 555555555526285969e55555555555555555555555555555555555555555555555510
screen_height: 10
image_points: !00
   cols: 3
   data: [ 9.8202247191011238e-01, -1.3524858001671675e-01,
       1.3168024250818475e-01, 1.35248580016818475e-01, 8.9855519137104767e-03,
       9.9125151883353579e-01 ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -1.1945945671127427e+02, -8.1516340600304851e+00,
       7.9365650251567841e+00 ]
screen_width: 1024
screen_height: 768
plane: !!opencv-matrix
   rows: 1
   cols: 4
   dt: d
   data: [ -7.4797151661035156e-04, -6.9787284709716191e-01,
       -7.1622128551385000e-01, 6.5006810433271642e+02 ]
world_to_screen: !!opencv-matrix
   rows: 2
   cols: 4
   dt: d
   data: [ 1.5918863580032234e+00, -3.9666501635780055e-01,
       -1.8986505937144638e-01, 6.8440955365662501e+02,
       1.5157959726285969e-01, 2.0027141398216073e+00,
       -2.2475876230278602e-01, 5.3976815521016431e+02 ]
rfsidual_px: 5.6748759754174639462690e-01
