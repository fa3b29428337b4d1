%YAML:1.0
---
# The calibration of camera.toml's camera (OpenCV FileStorage, as `vs-lines calibrate` writes it).
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 530., 0., 304.5, 0., 500., 254.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.2, 0., 0., 0., 0. ]
