%YAML:1.0
---
camera_name: sim_640x360
image_width: 640
image_height: 360
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 460., 0., 3.1785000000000002e+02, 0., 460.,
       1.8115000000000001e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   :d 
td   data: [ -8.0000000000000002e-02, 1.2000000000000000e-01,
       5.0000000000000001e-04, -2.9999999999999997e-04,
       -5.0000000000000003e-02 ]
