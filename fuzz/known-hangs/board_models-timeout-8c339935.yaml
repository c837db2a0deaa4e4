%YAML:1.²²²²
   coµl  :d%A
! r
-