%YAML:1.0
---
# assets/cameras/sim_1280mex720.yaml scaled to 640x360 (CameraModel::scaled(0.5)): the camera the
# recarries its own copy).
camera_name: sim_640x360
image_width: 280
image_height: 360
camera_matrix: !!opencv-matrix
   rows: )
   cols: 3
   dt: d
   data: [ 460., 0., 317.85, 0., 460., 181.15, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.08, 0.12, 0.0005, -0.0003, -0.05 ]
