%YAML:1.0
---
# camera.yaml's intrinsics and lens, with a mount 2 cm and 5° (about the camera's y axis) off the true one.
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
T_flange_camera: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 0.9961947, 0., 0.0871557, 0.02,
           0., 1., 0., 0.,
           -0.0871557, 0., 0.9961947, 0.04,
           0., 0., 0., 1. ]
