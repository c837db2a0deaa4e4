%YAML:1.0
---
kind: handsight.board_corners
image_width: 10
image_height: 10
screen_width: 10
screen_height: 10
image_points: !!opencv-matrix
   rows: 30000
   cols: 30000
   dt: d
   data: [ 1., 2. ]
