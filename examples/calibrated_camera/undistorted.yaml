# camera.toml's intrinsics without its distortion.
image_width: 640
image_height: 480
camera_matrix:
  rows: 3
  cols: 3
  data: [530.0, 0.0, 304.5, 0.0, 500.0, 254.5, 0.0, 0.0, 1.0]
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.0, 0.0, 0.0, 0.0, 0.0]
