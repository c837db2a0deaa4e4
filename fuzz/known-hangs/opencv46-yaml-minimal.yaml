%YAML:1.0
 r:x
---
 -1