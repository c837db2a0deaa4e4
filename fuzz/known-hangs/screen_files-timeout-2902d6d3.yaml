%YAML:1.0
---_kind: han0
-la--
image_height: 480
M1:ML:1.0
---_kind: han0
---la
brication_kind: handsight dÿÿÿÿÿÿÿÿÿÿÿÿÿ40
image_height: 48068x729528168685556e+
 