%YAML:1.0
---
min_area: 40
haptics: none
camera:
  exposure: 1.5
