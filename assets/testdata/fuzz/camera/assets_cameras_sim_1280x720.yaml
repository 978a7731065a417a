%YAML:1.0
---
# The default simulated camera: a 1280x720 desk webcam (about 70 deg horizontal field of view,
# in the range of Logitech C920-class webcams at 720p) with mild barrel distortion and a
# principal point slightly off centre, as real calibrations report. OpenCV FileStorage format
# (the same keys OpenCV's calibration sample writes); docs/vision_render.md describes it.
camera_name: sim_1280x720
image_width: 1280
image_height: 720
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 920., 0., 636.2, 0., 920., 362.8, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.08, 0.12, 0.0005, -0.0003, -0.05 ]
