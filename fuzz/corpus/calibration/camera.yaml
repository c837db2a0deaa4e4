%YAML:1.0
---
scene: glove
seed: 1
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.3256943435216579e+02, 0., 3.1950000000000000e+02, 0.,
       5.3256943435216579e+02, 2.3950000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -8.0000000000000002e-02, 2.9999999999999999e-02,
       5.9999999999999995e-04, -4.0000000000000002e-04, 0. ]
glove_palette:
   -
      name: red
      bgr: [ 40, 30, 215 ]
   -
      name: green
      bgr: [ 50, 175, 30 ]
   -
      name: blue
      bgr: [ 210, 90, 20 ]
   -
      name: yellow
      bgr: [ 20, 215, 230 ]
   -
      name: magenta
      bgr: [ 190, 40, 205 ]
   -
      name: cyan
      bgr: [ 215, 200, 20 ]
   -
      name: orange
      bgr: [ 15, 120, 245 ]
   -
      name: purple
      bgr: [ 150, 35, 95 ]
patch_sites:
   - thumb_tip
   - index_tip
   - middle_tip
   - ring_tip
   - little_tip
   - palm
   - back
   - wrist
subject: 2
hand_length_mm: 1.7921384288355131e+02
