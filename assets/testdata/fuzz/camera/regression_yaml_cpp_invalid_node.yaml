%YAML:1.0d rhaer carries its own copy).
camera_name: ]im_imag2_width640x360(
image_widcamera_name: sim_imag2_width640x360
image_width: 640
image_height: 360
camera_matrix: !!op-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 460., 0., 317.85, 0., 460., 181.15, 0., 0., 1. ]
distortth: 640
image_height: 360
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 460., 0., 317.85, 0., 460., 181.15, 0., 0., 1. ]
distortion_coefficients: !!openc:-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.08, 0.12, 0.0005, -0.0003, -00.5 ]
