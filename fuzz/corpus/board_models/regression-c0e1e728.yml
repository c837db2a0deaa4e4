%YAML:1.
   cols: 1

   co  rows: 2
   :
1co sl
   cdat00125 ;rows: 2
   col !¤!opencv:
   colsr
iy   r
