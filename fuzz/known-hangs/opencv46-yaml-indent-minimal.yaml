%YAML:1.
 o:d
!r
-